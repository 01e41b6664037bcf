// libFuzzer target: detection JSON lines (poscom-collect's input), the
// measured-position reader that shares its JSON-lines splitter, and the
// join of both into correspondences, so numbers that pass the readers also
// go through the half-turn DLT.
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/stereo/collect.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string text(reinterpret_cast<const char *>(data), size);
  static const poscom::Catalog catalog = poscom::Catalog::thesis_default();
  poscom::DetectionSequence seq;
  try {
    poscom::read_detection_lines(text, "fuzz", -1, seq);
  } catch (const poscom::Error &) {
  }
  try { // one file per view: "view" is not read
    poscom::read_detection_lines(text, "fuzz-left", 0, seq);
  } catch (const poscom::Error &) {
  }
  try {
    const poscom::MeasuredSequence m =
        poscom::read_measured_positions(text, "fuzz", catalog);
    for (int vertices : {4, 8}) {
      poscom::CollectOptions o;
      o.vertices = vertices;
      const auto c = poscom::collect_correspondences(seq, m, o);
      for (const auto &p : c)
        if (!p.world_mm.allFinite())
          __builtin_trap(); // a correspondence must hold numbers
    }
  } catch (const poscom::Error &) {
  }
  return 0;
}
