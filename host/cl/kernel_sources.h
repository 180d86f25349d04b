// The kernel sources embedded in the binary at build time (cmake/EmbedFiles.cmake).
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace swell {

// {path relative to kernels/ -> contents} of every .cl and .h file in kernels/.
const std::map<std::string_view, std::string_view>& embedded_kernel_files();

using SourceFiles = std::map<std::string_view, std::string_view>;

// The complete source of `root`, with every `#include "name"` replaced by the named file of
// `files` (each file included once, like #pragma once, unless it has the line
// "// swell: expanded at every include") and #line directives so build logs name
// the original file and line. Throws swell::Error naming the including file and line when an
// included file does not exist.
std::string expand_includes(const SourceFiles& files, std::string_view root);

}  // namespace swell
