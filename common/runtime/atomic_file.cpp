#include "runtime/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace daisy::runtime {
namespace {

std::string errnoText(const std::string& what, const std::string& path) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

std::string writeFileAtomically(const std::string& path, const std::string& text, const std::string& previous_path) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  const auto fail = [&](const std::string& what, const std::string& on) {
    const std::string error = errnoText(what, on);
    ::unlink(temp.c_str());
    return error;
  };
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errnoText("cannot create", temp);
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string error = fail("write failed", temp);
      ::close(fd);
      return error;
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string error = fail("fsync failed", temp);
    ::close(fd);
    return error;
  }
  // close() can report a write error (on network file systems) that write() and fsync() did not.
  if (::close(fd) != 0) return fail("close failed", temp);
  if (!previous_path.empty() && ::rename(path.c_str(), previous_path.c_str()) != 0 && errno != ENOENT)
    return fail("rename to " + previous_path + " failed", path);
  if (::rename(temp.c_str(), path.c_str()) != 0) return fail("rename failed", path);
  // The renames survive a crash only once the folder is on disk.
  const auto slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dir_fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) return errnoText("cannot open the folder to fsync it", folder);
  const bool synced = ::fsync(dir_fd) == 0;
  const std::string error = synced ? std::string() : errnoText("fsync of the folder failed", folder);
  ::close(dir_fd);
  return error;
}

}  // namespace daisy::runtime
