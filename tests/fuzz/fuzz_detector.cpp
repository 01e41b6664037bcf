// libFuzzer target: the detector on arbitrary images. Bytes 0-3 give width,
// height, depth and a gamma choice; the rest are pixels (repeated to fill).
// Images are up to 160x120; POSCOM_FUZZ_MAX_SIDE=N caps both sides at N
// (the long runs use 64, so that 10^6 inputs take an hour, not a day).
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/detect/detector.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 5)
    return 0;
  static const int cap = [] {
    const char *v = std::getenv("POSCOM_FUZZ_MAX_SIDE");
    const int n = v ? std::atoi(v) : 0;
    return n > 0 ? n : 1 << 20;
  }();
  const int width = 1 + data[0] % std::min(160, cap);
  const int height = 1 + data[1] % std::min(120, cap);
  const bool sixteen = data[2] & 1;
  // Built once: a Detector makes its linearisation table (65536 entries
  // for 16-bit) when constructed, which would cost more than the detection.
  static const poscom::Detector linear(poscom::Catalog::thesis_default());
  static const poscom::Detector gamma = [] {
    poscom::DetectorOptions opts;
    opts.response.gamma = 0.45;
    return poscom::Detector(poscom::Catalog::thesis_default(), opts);
  }();
  const poscom::Detector &detector = (data[3] & 1) ? gamma : linear;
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
    if (&detector != &linear)
      linear.detect(img);
  } catch (const poscom::Error &) {
  }
  return 0;
}
