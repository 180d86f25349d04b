#include "core/file.h"

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace swell {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be read (check its permissions)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace swell
