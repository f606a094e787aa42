// Writing what a user asked for (--csv, --json, --plot, generated files) without losing
// anything (SECURITY.md): a regular file is written under a private temporary name beside it,
// checked on close and renamed into place, so the old file stays whole until the new one is;
// a device or a FIFO is written directly; "-" is stdout; a symbolic link is never followed.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

namespace hofa {

// Throws hofa::Error naming the path and the reason (a full disk, a symlink, no directory).
void write_output(const std::string& path, const std::string& bytes);

// The same for output made piece by piece (a long trajectory's CSV), never held whole: `produce`
// hands each chunk to the sink, which returns false once writing has failed (then stop).
using ChunkSink = std::function<bool(const std::string& chunk)>;
using ChunkProducer = std::function<void(const ChunkSink& put)>;
void write_output(const std::string& path, const ChunkProducer& produce);

// The checks of write_output that need no bytes, so that a bad path is refused before the work.
void check_output_path(const std::string& path);

// Refuses, before any work, outputs that are not distinct files or that name an input of the
// same command: two outputs of one file (through a link, `..` or a second name), an output that
// is one of `inputs` (the spec, an MJCF model, a shard), "-" twice. Each is (what, path): the
// option or role that names it ("--json", "the spec"); empty paths are left out. /dev/null may
// take any number of outputs. Throws hofa::Error naming both.
void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::vector<std::pair<std::string, std::string>>& inputs);

// Where a command's table goes: standard output, unless one of `outputs` is "-" (a JSON or CSV
// stream there, which the table must not enter): then standard error.
[[nodiscard]] std::ostream& table_stream(const std::vector<std::string>& outputs);

// The process's file mode creation mask, read without changing it.
[[nodiscard]] mode_t current_umask();

// Writes all of `bytes` to an open descriptor; false (errno set) on any short write.
[[nodiscard]] bool write_all(int fd, const std::string& bytes);

}  // namespace hofa
