// libFuzzer target: the detector on arbitrary images. Bytes 0-3 give width,
// height, depth and a gamma choice; the rest are pixels (repeated to fill).
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 5)
    return 0;
  const int width = 1 + data[0] % 160, height = 1 + data[1] % 120;
  const bool sixteen = data[2] & 1;
  poscom::DetectorOptions opts;
  if (data[3] & 1)
    opts.response.gamma = 0.45;
  static const poscom::Detector detector8(poscom::Catalog::thesis_default());
  const poscom::Detector detector(poscom::Catalog::thesis_default(), opts);
  cv::Mat img(height, width, sixteen ? CV_16UC1 : CV_8UC1);
  const uint8_t *px = data + 4;
  const size_t n = size - 4, bytes = img.total() * img.elemSize();
  for (size_t i = 0; i < bytes; ++i)
    img.data[i] = px[i % n];
  try {
    const poscom::ViewDetections d = detector.detect(img);
    for (const auto &t : d.targets)
      for (const auto &v : t.vertices_px)
        if (!v.allFinite())
          __builtin_trap(); // a reported vertex must be a number
    detector8.detect(img);
  } catch (const poscom::Error &) {
  }
  return 0;
}
