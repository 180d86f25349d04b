#include "scene/obj_validate.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <vector>

#include "scene/scene.h"

namespace swell {
namespace {

// Statements of the OBJ format (Wavefront's specification); swell uses v and f (and o, g,
// usemtl, mtllib) and ignores the rest silently.
const std::set<std::string_view> kKnown = {
    "v",         "vt",    "vn",     "vp",     "f",        "l",        "p",    "o",
    "g",         "s",     "usemtl", "mtllib", "cstype",   "deg",      "bmat", "step",
    "curv",      "curv2", "surf",   "parm",   "trim",     "hole",     "scrv", "sp",
    "end",       "con",   "mg",     "bevel",  "c_interp", "d_interp", "lod",  "shadow_obj",
    "trace_obj", "ctech", "stech",  "maplib", "usemap"};

// Whitespace and line ends as tinyobjloader reads them (its IS_SPACE and safeGetline): only space
// and tab separate tokens, and a line ends at "\n", "\r\n" or a lone "\r". This pass must split
// the text exactly as the parser behind it does, or the two count different vertices and an
// index that passes here points past tinyobjloader's arrays (an ASan crash, with
// "v\v0 1 0": a vertex here, an unknown statement there).
bool is_space(char c) {
  return c == ' ' || c == '\t';
}

// The line that starts at `pos`, and where the next one starts.
std::string_view next_line(std::string_view text, size_t& pos) {
  size_t end = text.find_first_of("\r\n", pos);
  if (end == std::string_view::npos) end = text.size();
  std::string_view line = text.substr(pos, end - pos);
  pos = end + 1;
  if (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n') ++pos;
  return line;
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> t;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    size_t b = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > b) t.push_back(line.substr(b, i - b));
  }
  return t;
}

bool parse_float(std::string_view token, float& out) {
  std::string s(token);
  char* end = nullptr;
  out = std::strtof(s.c_str(), &end);
  return end == s.c_str() + s.size() && !s.empty();
}

bool parse_int(std::string_view token, long& out) {
  std::string s(token);
  char* end = nullptr;
  errno = 0;
  out = std::strtol(s.c_str(), &end, 10);
  return end == s.c_str() + s.size() && !s.empty() && errno == 0;
}

struct Counts {
  long v = 0, vt = 0, vn = 0;
};

[[noreturn]] void fail(const std::string& name, int line, const std::string& what) {
  throw Error(name + ":" + std::to_string(line) + ": " + what);
}

// One index of a face vertex: non-zero, and within the `so_far` elements of its kind defined
// before this line, counted from the first (positive) or back from the last (negative). A face
// may not refer to a vertex defined after it: tinyobjloader triangulates a polygon when its group
// ends, using only the vertices it has read by then.
void check_index(std::string_view token, const char* kind, long so_far, const std::string& name,
                 int line) {
  long i;
  if (!parse_int(token, i)) {
    fail(name, line,
         std::string("face ") + kind + " index '" + std::string(token) + "' is not an integer");
  }
  if (i == 0) fail(name, line, std::string("face ") + kind + " index 0 (OBJ indices start at 1)");
  if (std::labs(i) > so_far) {
    fail(name, line,
         std::string("face ") + kind + " index " + std::to_string(i) + " is out of range: only " +
             std::to_string(so_far) + " are defined before this line");
  }
}

// Pass 1 of validate_obj_text, over the raw lines: binary data (a NUL or another control
// character no text file has) and an empty file.
void check_text(std::string_view text, const std::string& name) {
  bool blank = true;
  int line_number = 0;
  for (size_t pos = 0; pos < text.size();) {
    size_t start = pos;
    std::string_view line = next_line(text, pos);
    ++line_number;
    for (size_t k = 0; k < line.size(); ++k) {
      unsigned char c = static_cast<unsigned char>(line[k]);
      if (is_space(line[k])) continue;
      if (c < 0x20) {
        fail(name, line_number,
             "binary data (byte " + std::to_string(c) + " at offset " + std::to_string(start + k) +
                 "): this is not a text OBJ file");
      }
      blank = false;
    }
  }
  if (blank) throw Error(name + ": the file is empty");
}

// A "v" statement (tokens `t`): three coordinates, each a finite number within the coordinate
// limit.
void check_vertex(const std::vector<std::string_view>& t, const std::string& name,
                  int line_number) {
  if (t.size() < 4) {
    fail(name, line_number,
         "vertex needs three coordinates (x y z), got " + std::to_string(t.size() - 1) +
             " (a truncated line?)");
  }
  for (size_t k = 1; k < 4; ++k) {
    float x;
    if (!parse_float(t[k], x)) {
      fail(name, line_number, "vertex coordinate '" + std::string(t[k]) + "' is not a number");
    }
    if (!std::isfinite(x)) {
      fail(name, line_number, "vertex coordinate '" + std::string(t[k]) + "' is not finite");
    }
    if (std::fabs(x) > kMaxCoordinate) {
      fail(name, line_number,
           "vertex coordinate '" + std::string(t[k]) + "' is " + kBeyondCoordinateLimit);
    }
  }
}

// A "vt" statement (tokens `t`): u, and v when given (tinyobjloader reads two; a third, w, is
// unused), must be numbers and finite: they become the uvs of the faces that use them.
void check_texture_coordinate(const std::vector<std::string_view>& t, const std::string& name,
                              int line_number) {
  if (t.size() < 2) fail(name, line_number, "texture coordinate needs u (and v), got none");
  for (size_t k = 1; k < std::min<size_t>(t.size(), 3); ++k) {
    float x;
    if (!parse_float(t[k], x)) {
      fail(name, line_number, "texture coordinate '" + std::string(t[k]) + "' is not a number");
    }
    if (!std::isfinite(x)) {
      fail(name, line_number, "texture coordinate '" + std::string(t[k]) + "' is not finite");
    }
  }
}

// An "f" statement (tokens `t`): three vertices or more, each of whose indices (v, and vt and vn
// where given) refers to one defined before this line.
void check_face(const std::vector<std::string_view>& t, const Counts& so_far,
                const std::string& name, int line_number) {
  if (t.size() < 4) {
    fail(name, line_number,
         "face needs at least three vertices, got " + std::to_string(t.size() - 1) +
             " (a truncated line?)");
  }
  for (size_t k = 1; k < t.size(); ++k) {
    std::string_view ref = t[k];
    size_t s1 = ref.find('/');
    check_index(ref.substr(0, s1), "vertex", so_far.v, name, line_number);
    if (s1 == std::string_view::npos) continue;
    std::string_view rest = ref.substr(s1 + 1);
    size_t s2 = rest.find('/');
    std::string_view vt = rest.substr(0, s2);
    if (!vt.empty()) check_index(vt, "texture", so_far.vt, name, line_number);
    if (s2 != std::string_view::npos) {
      std::string_view vn = rest.substr(s2 + 1);
      if (!vn.empty()) check_index(vn, "normal", so_far.vn, name, line_number);
    }
  }
}

// Pass 2 of validate_obj_text, one statement (`line`, its comment cut off): checks it, counts
// its v, vt or vn in `so_far`, and warns of an unknown statement once (`warned`).
void check_statement(std::string_view line, int line_number, Counts& so_far,
                     std::set<std::string>& warned, const std::string& name, Warnings& warnings) {
  std::vector<std::string_view> t = tokens(line);
  if (t.empty()) return;
  std::string_view key = t[0];
  if (key == "v") {
    check_vertex(t, name, line_number);
    ++so_far.v;
  } else if (key == "vt" || key == "vn") {
    // tinyobjloader takes "vt" and "vn" only with a blank after them: a bare "vn" at the end of
    // the line, or "vn#...", is no normal there, and counting it here would let a face pass with
    // an index past the parser's normals.
    const bool followed_by_blank = key.data() + key.size() < line.data() + line.size();
    if (!followed_by_blank) return;
    if (key == "vt") check_texture_coordinate(t, name, line_number);
    ++(key == "vt" ? so_far.vt : so_far.vn);
  } else if (key == "f") {
    check_face(t, so_far, name, line_number);
  } else if (!kKnown.count(key)) {
    std::string k(key);
    if (warned.insert(k).second) {
      warnings.add(name + ":" + std::to_string(line_number) + ": unknown OBJ statement '" + k +
                   "' ignored");
    }
  }
}

}  // namespace

void validate_obj_text(std::string_view text, const std::string& name, Warnings& warnings) {
  check_text(text, name);
  // Pass 2: each statement.
  Counts so_far;
  std::set<std::string> warned;
  int line_number = 0;
  for (size_t pos = 0; pos < text.size();) {
    std::string_view line = next_line(text, pos);
    ++line_number;
    size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    check_statement(line, line_number, so_far, warned, name, warnings);
  }
}

}  // namespace swell
