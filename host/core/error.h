// Errors and warnings.
//
// Anything a user can get wrong (a file, an option, a device) is reported by throwing swell::Error
// with a message that names the culprit and says what to do; main() prints it and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace swell {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Warnings collected while loading, so the caller decides where they go (stderr in the CLI, an
// assertion in tests).
struct Warnings {
  std::vector<std::string> messages;
  void add(std::string message) { messages.push_back(std::move(message)); }
};

// Prints "swell: warning: ..." on stderr.
void print_warning(const std::string& message);
void print_warnings(const Warnings& warnings);

}  // namespace swell
