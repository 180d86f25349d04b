// Whole-file reads for the loaders.
#pragma once

#include <filesystem>
#include <string>

namespace swell {

// The bytes of the file at `path`. Throws swell::Error "PATH: cannot be read (check its
// permissions)" when it cannot be opened; callers check for a missing file or a folder first,
// where they want to say so.
std::string read_file(const std::filesystem::path& path);

}  // namespace swell
