// Runtime errors caused by input: a file, a key, a parameter, an image. The message
// names the input and what was expected, so that a user can fix it.
#pragma once

#include <stdexcept>
#include <string>

namespace zenith {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace zenith
