#pragma once
// Exceptions for bad input and misuse. Expected algorithmic failures are statuses in result
// structs, never exceptions; these are for input that cannot be used at all.

#include <stdexcept>
#include <string>

namespace tactex {

/// Bad input from a file or a user: malformed YAML, a missing frame, a wrong bit depth...
/// what() is one line naming the file (when there is one) and the problem.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem) {}
};

}  // namespace tactex
