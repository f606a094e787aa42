// Directories built privately and published whole (SECURITY.md): `hofa derive` output and
// the law cache. A staging directory is made by mkdtemp beside its target, named after the
// process that owns it, filled with files created new (O_EXCL, no link followed), and moved
// into place by one rename, or by an atomic exchange with the previous version; so a reader,
// a concurrent run or a SIGKILL at any point sees the old directory or the new one. The next
// run removes the staging directories whose process is gone.
#pragma once

#include <string>

namespace hofa {

// A new private directory `root`/.<name>.staging-<pid>-XXXXXX. Throws hofa::Error.
[[nodiscard]] std::string make_staging_directory(const std::string& root, const std::string& name);

// Removes `root`/.<name>.staging-<pid>-* of processes that no longer run, if they are the
// caller's directories (never following a link, never another user's).
void remove_stale_staging(const std::string& root, const std::string& name);

// Creates `path` (which must not exist) with `text`, checked on close. Throws hofa::Error.
void write_new_file(const std::string& path, const std::string& text, unsigned mode = 0666);

// Moves `staging` to `target`: a rename when there is no target, else an atomic exchange, after
// which the previous target (now at `staging`) is removed. Throws hofa::Error; on failure
// `staging` is removed and `target` left as it was.
void publish_directory(const std::string& staging, const std::string& target);

}  // namespace hofa
