#include "core/file.h"

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace swell {

void check_input_file(const std::filesystem::path& path, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  std::error_code ec;
  // status() follows links, so a link to a FIFO is a FIFO and a dangling link is not found.
  const fs::file_status s = fs::status(path, ec);
  const fs::file_type type = s.type();
  if (type == fs::file_type::not_found) throw Error(name + ": file not found");
  if (ec) throw Error(name + ": cannot be read (" + ec.message() + ")");
  if (type == fs::file_type::regular) return;
  if (type == fs::file_type::directory) throw Error(name + ": is a folder, not " + what);
  std::string kind = "a special file";
  switch (type) {
    case fs::file_type::fifo:
      kind = "a named pipe (FIFO)";
      break;
    case fs::file_type::character:
      kind = "a character device";
      break;
    case fs::file_type::block:
      kind = "a block device";
      break;
    case fs::file_type::socket:
      kind = "a socket";
      break;
    default:
      break;
  }
  throw Error(name + ": is " + kind + ", not " + what + "; give a regular file");
}

std::string read_file(const std::filesystem::path& path, const std::string& what) {
  check_input_file(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be read (check its permissions)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace swell
