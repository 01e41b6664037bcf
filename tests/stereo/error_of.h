// The message of the poscom::Error a loader throws, for tests of refusals.
#pragma once

#include "poscom/core/error.h"

#include <functional>
#include <gtest/gtest.h>
#include <string>

namespace poscom::test {

/// Runs f and returns the poscom::Error message; fails the test on any
/// other outcome (another exception, or f accepting the input).
inline std::string error_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const Error &e) {
    return e.what();
  } catch (const std::exception &e) {
    ADD_FAILURE() << "non-poscom exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "accepted";
  return "";
}

} // namespace poscom::test
