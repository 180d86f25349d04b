#include "core/error.h"

#include <cctype>
#include <cstdio>
#include <map>

namespace swell {

void print_warning(const std::string& message) {
  std::fprintf(stderr, "swell: warning: %s\n", message.c_str());
}

std::string warning_kind(const std::string& message) {
  std::string kind;
  char quote = 0;
  for (char c : message) {
    if (quote != 0) {
      if (c == quote) {
        kind += c;
        quote = 0;
      }
    } else if (c == '\'' || c == '"') {
      kind += c;
      quote = c;
    } else if (!std::isdigit(static_cast<unsigned char>(c))) {
      kind += c;
    }
  }
  return kind;
}

void print_warnings(const std::vector<std::string>& messages) {
  struct Kind {
    size_t count = 0;
    const std::string* first = nullptr;
  };
  std::map<std::string, Kind> kinds;
  std::vector<const Kind*> cut;  // the kinds cut short, in the order they were first seen
  for (const std::string& m : messages) {
    Kind& k = kinds[warning_kind(m)];
    if (k.first == nullptr) k.first = &m;
    if (++k.count <= kWarningsPerKind) print_warning(m);
    if (k.count == kWarningsPerKind + 1) cut.push_back(&k);
  }
  for (const Kind* k : cut) {
    print_warning("... and " + std::to_string(k->count - kWarningsPerKind) +
                  " more like: " + *k->first);
  }
}

void print_warnings(const Warnings& warnings) {
  print_warnings(warnings.messages);
}

}  // namespace swell
