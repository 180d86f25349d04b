// A line-by-line check of OBJ text before tinyobjloader parses it.
//
// tinyobjloader accepts malformed input silently (a truncated vertex reads as 0, an index past
// the end is kept and would be dereferenced later) and reports no line numbers. This pass finds
// what would make a wrong image or a crash, and reports it as "file:line: what is wrong".
#pragma once

#include <string>
#include <string_view>

#include "core/error.h"

namespace swell {

// Throws swell::Error "name:line: ..." for: binary data, a vertex without three finite
// coordinates, a texture coordinate without a u or with a u or v that is not a finite number, a
// face with fewer than three vertices, an index that is zero, not an integer, or outside the
// vertices (texture coordinates, normals) defined before the face. Warns once per unknown
// statement. Lines and tokens are split as tinyobjloader splits them.
void validate_obj_text(std::string_view text, const std::string& name, Warnings& warnings);

}  // namespace swell
