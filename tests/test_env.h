// Paths the test programs get from meson (tests/meson.build sets them).
#pragma once

#include <cstdlib>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#define POSCOM_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define POSCOM_TEST_ASAN 1
#endif
#endif

namespace poscom::test {

/// Statistical tests run this fraction of their frames under the
/// sanitizers (the same code paths, 5-10x slower); the release stage runs
/// them all.
#ifdef POSCOM_TEST_ASAN
constexpr int kInstrumentedDivisor = 10;
#else
constexpr int kInstrumentedDivisor = 1;
#endif

inline std::string env_or(const char *name, const char *fallback) {
  const char *v = std::getenv(name);
  return v && *v ? v : fallback;
}
/// Real photographs (Debian's opencv-doc examples).
inline std::string photo_dir() {
  return env_or("POSCOM_PHOTO_DIR", "/usr/share/doc/opencv-doc/examples/data");
}
inline std::string source_dir() { return env_or("POSCOM_SOURCE_DIR", "."); }
inline std::string build_dir() { return env_or("POSCOM_BUILD_DIR", "."); }
/// The thesis's measured tables (tests/data/thesis, README there).
inline std::string thesis_data(const std::string &name) {
  return source_dir() + "/tests/data/thesis/" + name;
}

} // namespace poscom::test
