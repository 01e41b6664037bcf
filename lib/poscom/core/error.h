// One exception type for input the library cannot use (bad files, bad
// parameters). Its message names the file, the field and the problem, so an
// element can hand it to the user unchanged.
#pragma once

#include <stdexcept>
#include <string>

namespace poscom {

class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace poscom
