// The files swell writes: each is checked before the work that fills it, never overwrites an
// input or another output, and is written whole or not at all.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace swell {

// Throws swell::Error naming `option` and the path when the path cannot take an output: it is a
// folder, a device or another kind of file that is not a regular file, or its folder is missing or
// not writable. Meant to run before a long render.
void check_output_file(const std::string& option, const std::filesystem::path& path);

// Writes `bytes` to a temporary file beside `path`, checks every write, the flush to disk and the
// close, then renames it over `path`: a full disk, an I/O error or a signal mid-write leaves the
// old file (or none) there, never a truncated one. Throws swell::Error naming the path and the
// reason.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// The files one command reads and writes, by their canonical paths (so that another spelling of a
// path, or a link to it, is the same file). Refuses an output that is one of the inputs or another
// output, naming both roles.
class FileRoles {
 public:
  void input(const std::string& role, const std::filesystem::path& path);
  void output(const std::string& option, const std::filesystem::path& path);

 private:
  std::map<std::filesystem::path, std::string> inputs_, outputs_;
};

}  // namespace swell
