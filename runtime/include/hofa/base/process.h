// Runs another program without a shell (SECURITY.md): posix_spawnp with an argument vector,
// so no character of an argument, of $CXX or of a path is ever interpreted as shell syntax.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hofa {

struct ProcessResult {
  int exit_status = -1;    // the program's exit status; -1 if a signal ended it
  std::string output;      // what it wrote to stdout
  std::string errors;      // what it wrote to stderr
  bool timed_out = false;  // it ran past ProcessLimits::seconds and was killed
};

// What a program may take: wall time (its process group is killed past it) and memory (the
// data segment of each of its processes, RLIMIT_DATA). 0: no bound.
struct ProcessLimits {
  double seconds = 0;
  double memory_mib = 0;
};

// Runs argv[0] (looked up in PATH when it has no '/') with `input` on its stdin and both
// outputs captured, in a process group of its own: on a terminating signal to hofa
// (cleanup.h), past `limits.seconds`, or should hofa die however it dies (a guardian process
// waits for that), the program and what it started are killed. `environment` holds NAME=value
// entries that replace NAME's in hofa's environment (TMPDIR for the compiler's temporaries).
// Throws hofa::Error when the program cannot be started.
[[nodiscard]] ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input = "",
                                        const ProcessLimits& limits = {},
                                        const std::vector<std::string>& environment = {});

// A program stopped because its host asked (a Ctrl-C in Python): its group was killed.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

// The host's question, asked every tenth of a second while a program runs, on the thread that
// runs it: true stops the program and run_process throws Interrupted. nullptr (the default):
// none. The CLI has none (its signals are cleanup.h's); the Python module asks Python.
void set_interrupt_check(bool (*check)());

// A command variable such as $CXX split into words at white space ("ccache g++ -g").
[[nodiscard]] std::vector<std::string> split_words(const std::string& command);

}  // namespace hofa
