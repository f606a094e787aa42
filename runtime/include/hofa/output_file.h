// Writing what a user asked for (--csv, --json, --plot, generated files) without losing
// anything (SECURITY.md): a regular file is written under a private temporary name beside it,
// checked on close and renamed into place, so the old file stays whole until the new one is;
// a device or a FIFO is written directly; "-" is stdout; a symbolic link is never followed.
#pragma once

#include <string>

namespace hofa {

// Throws hofa::Error naming the path and the reason (a full disk, a symlink, no directory).
void write_output(const std::string& path, const std::string& bytes);

// The checks of write_output that need no bytes, so that a bad path is refused before the work.
void check_output_path(const std::string& path);

// Writes all of `bytes` to an open descriptor; false (errno set) on any short write.
[[nodiscard]] bool write_all(int fd, const std::string& bytes);

}  // namespace hofa
