// Input files: the one check every reader runs before opening a path, and whole-file reads for
// the loaders.
#pragma once

#include <filesystem>
#include <string>

namespace swell {

// Throws swell::Error naming the path unless it names a regular file (links followed): "PATH: file
// not found", "PATH: is a folder, not WHAT", or, for a named pipe, a device or a socket, "PATH: is
// a named pipe (FIFO), not WHAT; give a regular file". `what` is the kind of file the caller wants,
// with its article ("an image", "an OBJ file"). Runs before anything opens the path: opening a
// FIFO blocks until a writer comes, and a device such as /dev/zero reads for ever.
void check_input_file(const std::filesystem::path& path, const std::string& what);

// The bytes of the regular file at `path`, after check_input_file(path, what). Throws
// swell::Error "PATH: cannot be read (check its permissions)" when it cannot be opened.
std::string read_file(const std::filesystem::path& path, const std::string& what = "an input file");

}  // namespace swell
