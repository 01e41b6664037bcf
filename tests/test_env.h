// Paths the test programs get from meson (tests/meson.build sets them).
#pragma once

#include <cstdlib>
#include <string>

namespace poscom::test {

inline std::string env_or(const char *name, const char *fallback) {
  const char *v = std::getenv(name);
  return v && *v ? v : fallback;
}
/// Folder with thesis-data/ (../shared by default).
inline std::string shared_dir() {
  return env_or("POSCOM_SHARED_DIR", "../shared");
}
/// Real photographs (Debian's opencv-doc examples).
inline std::string photo_dir() {
  return env_or("POSCOM_PHOTO_DIR", "/usr/share/doc/opencv-doc/examples/data");
}
inline std::string source_dir() { return env_or("POSCOM_SOURCE_DIR", "."); }
inline std::string build_dir() { return env_or("POSCOM_BUILD_DIR", "."); }

} // namespace poscom::test
