// libFuzzer target: calibration correspondence CSV parser.
#include "poscom/core/error.h"
#include "poscom/stereo/correspondences.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  try {
    const auto c = poscom::parse_correspondences_csv(
        std::string(reinterpret_cast<const char *>(data), size), "fuzz");
    poscom::parse_correspondences_csv(poscom::correspondences_csv(c),
                                      "round-trip");
  } catch (const poscom::Error &) {
  }
  return 0;
}
