// libFuzzer target: calibration files (OpenCV YAML/JSON, both models, and the
// thesis coefficient text). The loader reads paths, so each input goes to a
// temporary file; the first byte picks the extension.
#include "poscom/core/error.h"
#include "poscom/stereo/stereo_model.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1)
    return 0;
  static const char *const kExt[] = {".yml", ".json", ".txt"};
  const std::string path =
      "/tmp/poscom_fuzz_calib_" + std::to_string(getpid()) + kExt[data[0] % 3];
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f)
    return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  try {
    const auto model = poscom::load_stereo_calibration(path);
    // A model that loads must answer its own questions without crashing.
    const Eigen::Vector2d c(model->image_width() / 2.0,
                            model->image_height() / 2.0);
    model->triangulate(c, c + Eigen::Vector2d(-20, 0));
    model->project(1, Eigen::Vector3d(0, 0, 1000));
  } catch (const poscom::Error &) {
  } catch (const std::exception &e) {
    // OpenCV's FileStorage throws cv::Exception on malformed YAML; the loader
    // must turn that into poscom::Error.
    std::fprintf(stderr, "non-poscom exception escaped: %s\n", e.what());
    std::remove(path.c_str());
    __builtin_trap();
  }
  std::remove(path.c_str());
  return 0;
}
