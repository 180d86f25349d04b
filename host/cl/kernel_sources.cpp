#include "cl/kernel_sources.h"

#include <set>
#include <sstream>

#include "core/error.h"

namespace swell {
namespace {

// The file named by an `#include "name"` line, or empty if the line is not one.
std::string_view included_name(std::string_view line) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string_view::npos || line[i] != '#') return {};
  i = line.find_first_not_of(" \t", i + 1);
  if (i == std::string_view::npos || line.substr(i, 7) != "include") return {};
  size_t open = line.find('"', i + 7);
  if (open == std::string_view::npos) return {};
  size_t close = line.find('"', open + 1);
  if (close == std::string_view::npos) return {};
  return line.substr(open + 1, close - open - 1);
}

// A file with this line (the whole line) is expanded at every #include of it rather than once:
// the shading headers, which are included once per lane width (kernels/lanes.h). The expansion
// is textual, before the preprocessor runs, so a once-only header must not be first included
// inside an #if that turns out false; only repeatable headers are included under #if.
constexpr std::string_view kRepeatableMarker = "// swell: expanded at every include";

bool is_repeatable(std::string_view text) {
  for (size_t at = text.find(kRepeatableMarker); at != std::string_view::npos;
       at = text.find(kRepeatableMarker, at + 1)) {
    size_t end = at + kRepeatableMarker.size();
    bool line_start = at == 0 || text[at - 1] == '\n';
    bool line_end = end == text.size() || text[end] == '\n';
    if (line_start && line_end) return true;
  }
  return false;
}

// `open` holds the files being expanded, so an include cycle of repeatable files stops.
void expand(const SourceFiles& files, std::string_view name, std::set<std::string_view>& done,
            std::set<std::string_view>& open, std::string& out) {
  auto it = files.find(name);
  done.insert(it->first);
  open.insert(it->first);
  std::string_view text = it->second;
  out += "#line 1 \"" + std::string(name) + "\"\n";
  int line_number = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    std::string_view inc = included_name(line);
    if (inc.empty()) {
      out.append(line);
      out += '\n';
      continue;
    }
    auto target = files.find(inc);
    if (target == files.end()) {
      throw Error("kernel source " + std::string(name) + ":" + std::to_string(line_number) +
                  ": included file \"" + std::string(inc) + "\" is not among the embedded kernels");
    }
    // A file is expanded the first time, and again only if it asks to be (and is not open).
    bool expand_it =
        !done.count(target->first) || (!open.count(target->first) && is_repeatable(target->second));
    if (expand_it) expand(files, target->first, done, open, out);
    out += "#line " + std::to_string(line_number + 1) + " \"" + std::string(name) + "\"\n";
  }
  open.erase(it->first);
}

}  // namespace

std::string expand_includes(const SourceFiles& files, std::string_view root) {
  if (!files.count(root)) {
    throw Error("kernel source \"" + std::string(root) + "\" is not among the embedded kernels");
  }
  std::set<std::string_view> done, open;
  std::string out;
  expand(files, root, done, open, out);
  return out;
}

}  // namespace swell
