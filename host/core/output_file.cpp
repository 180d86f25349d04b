#include "core/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace swell {
namespace {

std::filesystem::path folder_of(const std::filesystem::path& path) {
  return path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
}

std::string reason() {
  return std::strerror(errno);
}

// The same file whatever the spelling: the canonical form of as much of the path as exists.
std::filesystem::path canonical_key(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path key = std::filesystem::weakly_canonical(path, ec);
  return ec ? std::filesystem::absolute(path).lexically_normal() : key;
}

// Writes all of `bytes` to `fd`, then flushes them to disk (where a full disk shows on
// filesystems that allocate late) and closes it; false with errno set on the first failure.
bool write_all(int fd, std::string_view bytes) {
  const char* at = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::write(fd, at, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    at += n;
    left -= static_cast<size_t>(n);
  }
  return ::fsync(fd) == 0;
}

}  // namespace

void check_output_file(const std::string& option, const std::filesystem::path& path) {
  const std::string name = option + " " + path.string();
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st)) throw Error(name + ": is a folder, not a file");
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    throw Error(name + ": is not a regular file (a device, a pipe or a socket); write to a file");
  }
  const std::filesystem::path folder = folder_of(path);
  if (!std::filesystem::is_directory(folder, ec)) {
    throw Error(name + ": folder '" + folder.string() +
                "' does not exist; create it first (mkdir -p " + folder.string() + ")");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw Error(name + ": folder '" + folder.string() + "' is not writable");
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path folder = folder_of(path);
  std::string temp = (folder / ("." + path.filename().string() + ".swell-XXXXXX")).string();
  std::vector<char> pattern(temp.begin(), temp.end());
  pattern.push_back('\0');
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) throw Error(path.string() + ": cannot be written: " + reason());
  temp = pattern.data();
  // mkstemp makes the file readable by its owner only; an output gets the usual permissions.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  const bool written = write_all(fd, bytes);
  const std::string write_error = written ? "" : reason();
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    const std::string why = !written ? write_error : reason();
    ::unlink(temp.c_str());
    throw Error(path.string() + ": writing failed: " + why);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = reason();
    ::unlink(temp.c_str());
    throw Error(path.string() + ": cannot be replaced: " + why);
  }
}

void FileRoles::input(const std::string& role, const std::filesystem::path& path) {
  inputs_.emplace(canonical_key(path), role + " " + path.string());
}

void FileRoles::output(const std::string& option, const std::filesystem::path& path) {
  const std::filesystem::path key = canonical_key(path);
  const std::string name = option + " " + path.string();
  if (auto in = inputs_.find(key); in != inputs_.end()) {
    throw Error(name + ": is an input of this render (" + in->second +
                "); writing it would destroy it. Choose another file");
  }
  if (auto out = outputs_.find(key); out != outputs_.end()) {
    throw Error(name + ": is also " + out->second + "; give each output a file of its own");
  }
  outputs_.emplace(key, name);
}

}  // namespace swell
