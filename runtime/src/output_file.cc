#include "hofa/output_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <random>
#include <sys/stat.h>
#include <unistd.h>

#include "hofa/error.h"

namespace hofa {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error({path, 0, 0}, "cannot write: " + why);
}

std::string reason() { return std::strerror(errno); }

// A name no one else predicts, beside the target (the same file system, so rename is atomic).
std::string temporary_name(const std::filesystem::path& target) {
  std::random_device random;
  char tag[24];
  std::snprintf(tag, sizeof tag, "%08x%08x", random(), random());
  return (target.parent_path() / ("." + target.filename().string() + ".tmp-" + tag)).string();
}

}  // namespace

bool write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t put = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) return false;
    done += static_cast<std::size_t>(put);
  }
  return true;
}

void check_output_path(const std::string& path) {
  if (path.empty()) fail(path, "empty file name");
  if (path == "-") return;
  struct stat existing {};
  if (::lstat(path.c_str(), &existing) == 0) {
    if (S_ISLNK(existing.st_mode)) fail(path, "it is a symbolic link (hofa does not write through links)");
    if (S_ISDIR(existing.st_mode)) fail(path, "it is a directory");
    return;
  }
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  struct stat directory {};
  if (::stat(parent.empty() ? "." : parent.c_str(), &directory) != 0 || !S_ISDIR(directory.st_mode)) {
    fail(path, "no directory " + parent.string());
  }
}

void write_output(const std::string& path, const std::string& bytes) {
  check_output_path(path);
  if (path == "-") {
    std::fflush(stdout);
    if (!write_all(STDOUT_FILENO, bytes)) fail("<stdout>", reason());
    return;
  }
  struct stat existing {};
  bool replacing = false;
  if (::lstat(path.c_str(), &existing) == 0) {
    replacing = S_ISREG(existing.st_mode);
    if (!S_ISREG(existing.st_mode)) {  // a device, a FIFO, a socket: written as it is
      // O_NONBLOCK: a FIFO without a reader is an error (ENXIO), not a hang; then blocking writes.
      const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
      if (fd < 0) fail(path, errno == ENXIO ? std::string("no process reads this FIFO") : reason());
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
      const bool written = write_all(fd, bytes);
      const std::string why = reason();
      if (!written) ::close(fd), fail(path, why);
      if (::close(fd) != 0) fail(path, reason());
      return;
    }
  } else if (errno != ENOENT) {
    fail(path, reason());
  }
  const std::filesystem::path target(path);
  const std::string partial = temporary_name(target);
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) fail(path, reason());
  // The file replaced keeps its mode (private results stay private) and, where we may, its owner.
  bool ok = write_all(fd, bytes) && ::fsync(fd) == 0;
  if (ok && replacing) {
    ok = ::fchmod(fd, existing.st_mode & 07777) == 0;
    if (ok && ::geteuid() == 0) ok = ::fchown(fd, existing.st_uid, existing.st_gid) == 0;
  }
  int saved = errno;
  if (::close(fd) != 0 && ok) ok = false, saved = errno;
  if (ok && ::rename(partial.c_str(), path.c_str()) != 0) ok = false, saved = errno;
  if (!ok) {
    ::unlink(partial.c_str());
    errno = saved;
    fail(path, reason());
  }
}

}  // namespace hofa
