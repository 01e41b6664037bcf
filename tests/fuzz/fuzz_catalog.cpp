// libFuzzer target: catalog JSON parser. Anything may be rejected with
// poscom::Error; nothing may crash, hang or leak.
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  try {
    const poscom::Catalog c = poscom::parse_catalog_json(
        std::string(reinterpret_cast<const char *>(data), size), "fuzz");
    // A catalog that parses must survive its own round trip.
    poscom::parse_catalog_json(poscom::catalog_to_json(c), "round-trip");
  } catch (const poscom::Error &) {
  }
  return 0;
}
