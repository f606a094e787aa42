#include "pipeline/staging.h"

#include <hofa/error.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <filesystem>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hofa {
namespace {

constexpr const char* kLockSuffix = ".lock";
constexpr std::size_t kUnique = 6;  // mkstemps' XXXXXX

std::string prefix_of(const std::string& name) { return "." + name + ".staging-"; }

std::string reason() { return std::strerror(errno); }

void remove_tree(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove_all(path, ignored);  // removes a link, never what it points to
}

bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

// A new lock file `stem`.lock, held: created by mkstemps (0600, O_EXCL), locked, and still the
// file at that name once locked (a cleanup that took it first has unlinked it: then again).
int held_lock(const std::string& root, const std::string& name, std::string& stem) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string pattern = root + "/" + prefix_of(name) + std::string(kUnique, 'X') + kLockSuffix;
    // O_CLOEXEC: a compiler hofa starts does not inherit (and so hold) the lock.
    const int fd = ::mkostemps(pattern.data(), static_cast<int>(std::strlen(kLockSuffix)), O_CLOEXEC);
    if (fd < 0) throw Error({root, 0, 0}, "cannot create a staging directory: " + reason());
    struct stat held {}, named {};
    if (::flock(fd, LOCK_EX) == 0 && ::fstat(fd, &held) == 0 && ::lstat(pattern.c_str(), &named) == 0 &&
        same_file(held, named)) {
      stem = pattern.substr(0, pattern.size() - std::strlen(kLockSuffix));
      if (::mkdir(stem.c_str(), 0700) == 0) return fd;
      if (errno != EEXIST) {
        const std::string why = reason();
        ::unlink(pattern.c_str()), ::close(fd);
        throw Error({root, 0, 0}, "cannot create a staging directory: " + why);
      }
      ::unlink(pattern.c_str());  // a directory of that name is not ours: another name
    }
    ::close(fd);
  }
  throw Error({root, 0, 0}, "cannot create a staging directory: no free name");
}

}  // namespace

StagingDirectory::StagingDirectory(const std::string& root, const std::string& name) {
  lock_ = held_lock(root, name, path_);
  pending_lock_ = std::make_unique<Cleanup::Pending>(Cleanup::Kind::file, path_ + kLockSuffix);
  pending_directory_ = std::make_unique<Cleanup::Pending>(Cleanup::Kind::directory, path_);
}

StagingDirectory::~StagingDirectory() {
  if (!published_) remove_tree(path_);
  ::unlink((path_ + kLockSuffix).c_str());  // while still held: no cleanup can take it first
  ::close(lock_);
}

std::string StagingDirectory::publish(const std::string& target, const std::vector<std::string>& previous_files) {
  if (::renameat2(AT_FDCWD, path_.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) {
    published_ = true;
    pending_directory_.reset();  // it is the output now
    return "";
  }
  if (errno != EEXIST || ::renameat2(AT_FDCWD, path_.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0) {
    throw Error({target, 0, 0}, "cannot move the new files into place: " + reason());
  }
  published_ = true;  // path_ now holds the previous target (still removed on a signal: hofa's own files)
  if (previous_files.empty()) {
    remove_tree(path_);
    return "";
  }
  for (const std::string& file : previous_files) ::unlink((path_ + "/" + file).c_str());  // a link itself, if one
  if (::rmdir(path_.c_str()) == 0) return "";
  std::string kept = target + ".kept-XXXXXX";
  if (::mkdtemp(kept.data()) == nullptr || ::rename(path_.c_str(), kept.c_str()) != 0) {
    return path_;  // kept where it is: nothing removes a directory without its lock
  }
  return kept;
}

void remove_stale_staging(const std::string& root, const std::string& name) {
  const std::string prefix = prefix_of(name);
  std::vector<std::string> locks;  // the stems of `stem`.lock
  if (DIR* listing = ::opendir(root.c_str())) {
    while (const dirent* e = ::readdir(listing)) {
      const std::string entry = e->d_name;
      if (entry.rfind(prefix, 0) == 0 && entry.size() == prefix.size() + kUnique + std::strlen(kLockSuffix) &&
          entry.compare(prefix.size() + kUnique, std::string::npos, kLockSuffix) == 0) {
        locks.push_back(root + "/" + entry.substr(0, prefix.size() + kUnique));
      }
    }
    ::closedir(listing);
  }
  for (const std::string& stem : locks) {
    const std::string lock = stem + kLockSuffix;
    const int fd = ::open(lock.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    struct stat s {};
    // Only the caller's own: in a directory others can write, one of theirs is not ours to remove.
    if (::fstat(fd, &s) == 0 && S_ISREG(s.st_mode) && s.st_uid == ::geteuid() && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      struct stat d {};
      if (::lstat(stem.c_str(), &d) == 0 && S_ISDIR(d.st_mode) && d.st_uid == ::geteuid()) remove_tree(stem);
      ::unlink(lock.c_str());
    }
    ::close(fd);
  }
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

}  // namespace hofa
