// libFuzzer target: world-map JSON parser.
#include "poscom/core/error.h"
#include "poscom/stereo/world_map.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  try {
    const poscom::WorldMap m = poscom::parse_world_map_json(
        std::string(reinterpret_cast<const char *>(data), size), "fuzz");
    poscom::parse_world_map_json(poscom::world_map_to_json(m), "round-trip");
  } catch (const poscom::Error &) {
  }
  return 0;
}
