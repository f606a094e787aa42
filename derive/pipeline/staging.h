// Directories built privately and published whole (SECURITY.md): `hofa derive` output and
// the law cache. A staging directory is made by mkdtemp beside its target, filled with files
// created new (O_EXCL, no link followed), and moved into place by one rename, or by an atomic
// exchange with the previous version; so a reader, a concurrent run or a SIGKILL at any point
// sees the old directory or the new one.
//
// Its owner holds a lock beside it (`.<name>.staging-XXXXXX.lock`, flock) for as long as it
// lives; a later run removes the staging directories whose lock it can take, so a process that
// still works (in another PID namespace, on another host sharing the directory) never loses
// its staging to a cleanup.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <hofa/cleanup.h>

namespace hofa {

class StagingDirectory {
 public:
  // A new private directory `root`/.<name>.staging-XXXXXX and its held lock. Throws hofa::Error.
  StagingDirectory(const std::string& root, const std::string& name);
  // Removes the directory (unless published) and then the lock.
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  [[nodiscard]] const std::string& path() const { return path_; }

  // Moves the directory to `target`: a rename when there is no target, else an atomic exchange.
  // The previous target, which lands at path(), is then removed whole when `previous_files` is
  // empty (the law cache: hofa's own entries), else file by file, those names only; should it
  // hold anything else (written there since it was checked), it is kept, renamed
  // `<target>.kept-XXXXXX`, and its name returned. Throws hofa::Error; on failure `target` is
  // left as it was.
  std::string publish(const std::string& target, const std::vector<std::string>& previous_files = {});

 private:
  std::string path_;
  int lock_ = -1;
  bool published_ = false;
  // Removed should a signal end hofa meanwhile (cleanup.h): the directory, then its lock.
  std::unique_ptr<Cleanup::Pending> pending_directory_, pending_lock_;
};

// Removes `root`/.<name>.staging-XXXXXX of runs that are over: the caller's directories whose
// lock nobody holds (and those left without a lock by a crash before it was made, a minute
// on). Never follows a link, never removes another user's.
void remove_stale_staging(const std::string& root, const std::string& name);

// Creates `path` (which must not exist) with `text`, checked on close. Throws hofa::Error.
void write_new_file(const std::string& path, const std::string& text, unsigned mode = 0666);

}  // namespace hofa
