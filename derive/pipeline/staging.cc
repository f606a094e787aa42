#include "pipeline/staging.h"

#include <hofa/error.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <filesystem>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace hofa {
namespace {

std::string prefix_of(const std::string& name) { return "." + name + ".staging-"; }

bool process_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

void remove_tree(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove_all(path, ignored);  // removes a link, never what it points to
}

}  // namespace

std::string make_staging_directory(const std::string& root, const std::string& name) {
  std::string pattern = root + "/" + prefix_of(name) + std::to_string(::getpid()) + "-XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw Error({root, 0, 0}, std::string("cannot create a staging directory: ") + std::strerror(errno));
  }
  return pattern;
}

void remove_stale_staging(const std::string& root, const std::string& name) {
  const std::string prefix = prefix_of(name);
  std::vector<std::string> stale;
  if (DIR* listing = ::opendir(root.c_str())) {
    while (const dirent* e = ::readdir(listing)) {
      const std::string entry = e->d_name;
      struct stat s {};
      // Only the caller's own: in a directory others can write, one of theirs is not ours to remove.
      if (entry.rfind(prefix, 0) != 0) continue;
      char* end = nullptr;
      const long pid = std::strtol(entry.c_str() + prefix.size(), &end, 10);
      const bool ours = pid > 0 && *end == '-' && std::strlen(end) == 7;  // what mkdtemp made: -XXXXXX
      if (ours && ::lstat((root + "/" + entry).c_str(), &s) == 0 && S_ISDIR(s.st_mode) && s.st_uid == ::geteuid() &&
          !process_alive(pid)) {
        stale.push_back(entry);
      }
    }
    ::closedir(listing);
  }
  for (const std::string& entry : stale) remove_tree(root + "/" + entry);
}

void write_new_file(const std::string& path, const std::string& text, unsigned mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0) throw Error({path, 0, 0}, std::string("cannot write: ") + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t put = ::write(fd, text.data() + done, text.size() - done);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) break;
    done += static_cast<std::size_t>(put);
  }
  const bool written = done == text.size();
  const int saved = errno;
  if (::close(fd) != 0 || !written) {
    throw Error({path, 0, 0}, std::string("cannot write: ") + std::strerror(written ? errno : saved));
  }
}

void publish_directory(const std::string& staging, const std::string& target) {
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) return;
  if (errno == EEXIST && ::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    remove_tree(staging);  // the previous target
    return;
  }
  const std::string why = std::strerror(errno);
  remove_tree(staging);
  throw Error({target, 0, 0}, "cannot move the new files into place: " + why);
}

}  // namespace hofa
