#include "hofa/base/output_file.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <random>
#include <climits>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "hofa/base/cleanup.h"
#include "hofa/base/error.h"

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

// Which file a path names: "-" for standard output; the device and inode of one that exists
// (through links); else its real directory and its name; "" for /dev/null.
std::string identity(const std::string& path) {
  if (path == "-") return "-";
  struct stat s {};
  if (::stat(path.c_str(), &s) == 0) {
    if (S_ISCHR(s.st_mode) && s.st_rdev == makedev(1, 3)) return "";
    return "file " + std::to_string(s.st_dev) + ":" + std::to_string(s.st_ino);
  }
  const std::filesystem::path given(path);
  const std::string parent = given.parent_path().empty() ? "." : given.parent_path().string();
  char real[PATH_MAX];
  if (::realpath(parent.c_str(), real) == nullptr) {
    return "name " + std::filesystem::absolute(given).lexically_normal().string();
  }
  return "name " + std::string(real) + "/" + given.filename().string();
}

}  // namespace

void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::vector<std::pair<std::string, std::string>> seen;  // (identity, what names it)
  for (const auto& [what, path] : inputs) {
    if (const std::string id = path.empty() || path == "-" ? "" : identity(path); !id.empty()) seen.push_back({id, what});
  }
  const std::size_t input_count = seen.size();
  for (const auto& [what, path] : outputs) {
    const std::string id = path.empty() ? "" : identity(path);
    if (id.empty()) continue;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (seen[i].first != id) continue;
      if (id == "-") throw Error({}, seen[i].second + " and " + what + " would both write to standard output ('-')");
      throw Error({path, 0, 0}, i < input_count ? what + " names " + seen[i].second + ", an input of the command"
                                                : seen[i].second + " and " + what + " name the same file");
    }
    seen.push_back({id, what});
  }
}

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

std::ostream& table_stream(const std::vector<std::string>& outputs) {
  return std::find(outputs.begin(), outputs.end(), "-") != outputs.end() ? std::cerr : std::cout;
}

mode_t current_umask() {
  // /proc/self/status says it without changing it: umask(2) can only read it by setting it, and a
  // thread that creates a file meanwhile would get the mask 0.
  std::FILE* status = std::fopen("/proc/self/status", "re");
  unsigned mask = 0;
  bool found = false;
  if (status) {
    char line[256];
    while (!found && std::fgets(line, sizeof line, status)) found = std::sscanf(line, "Umask: %o", &mask) == 1;
    std::fclose(status);
  }
  return found ? static_cast<mode_t>(mask) : static_cast<mode_t>(022);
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
  write_output(path, [&](const ChunkSink& put) { put(bytes); });
}

void write_output(const std::string& path, const ChunkProducer& produce) {
  // Every chunk to `fd` until one fails (errno then says why).
  const auto write_chunks = [&](int fd) {
    bool ok = true;
    produce([&](const std::string& chunk) { return ok = ok && write_all(fd, chunk); });
    return ok;
  };
  check_output_path(path);
  if (path == "-") {
    std::fflush(stdout);
    if (!write_chunks(STDOUT_FILENO)) fail("<stdout>", reason());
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
      const bool written = write_chunks(fd);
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
  const Cleanup::Pending pending(Cleanup::Kind::file, partial);  // removed should a signal end hofa meanwhile
  // Created private (0600), so that nobody reads the rows while they are written; then the file
  // replaced keeps its mode (private results stay private) and, where we may, its owner, and a
  // new one gets the mode the umask gives.
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) fail(path, reason());
  bool ok = write_chunks(fd) && ::fsync(fd) == 0;
  // The owner first: a change of owner clears the set-user-ID and set-group-ID bits.
  if (ok && replacing && ::geteuid() == 0) ok = ::fchown(fd, existing.st_uid, existing.st_gid) == 0;
  if (ok) ok = ::fchmod(fd, replacing ? existing.st_mode & 07777 : 0666 & ~current_umask()) == 0;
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
