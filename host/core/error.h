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

// Prints the warnings in order, but only the first kWarningsPerKind of each kind, then one line
// per kind cut short: "... and N more like: <the first of them>". A file can hold any number of
// the same mistake (100,000 unused materials), and screens of one message hide the others.
constexpr size_t kWarningsPerKind = 5;
void print_warnings(const Warnings& warnings);
void print_warnings(const std::vector<std::string>& messages);

// The kind of a warning: its text without what is quoted ('...' or "...") and without digits, so
// that "a.obj:3: unknown OBJ statement 'foo'" and "a.obj:9: unknown OBJ statement 'bar'" are one
// kind, and "\"materials.m1\" is unused" and "\"materials.m2\" is unused" another.
std::string warning_kind(const std::string& message);

}  // namespace swell
