#include "mujoco_load.h"

#include <fcntl.h>
#include <mujoco/mujoco.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csetjmp>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <sstream>

#include "hofa/base/error.h"
#include "mjcf_bundle.h"
#include "mujoco_calls.h"

namespace hofa {
namespace {

using mujoco_calls::guarded;
using mujoco_calls::install_handlers;
using mujoco_calls::one_line;
using mujoco_calls::guard_message;
using mujoco_calls::seconds_text;

#if defined(__SANITIZE_ADDRESS__)
#define HOFA_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HOFA_ADDRESS_SANITIZER 1
#endif
#endif

// What the child sends on the pipe: this header, the text (MuJoCo's warnings, or its error),
// then the compiled model as mj_saveModel writes it.
struct ChildReport {
  enum Kind : std::uint32_t { kLoaded = 1, kRefused, kOutOfMemory, kTooLarge };
  std::uint32_t kind, text_size;
  std::uint64_t model_size;
};

std::size_t megabytes(std::size_t count) { return count << 20; }

// A field of /proc/<pid>/statm in bytes: 0 the address space, 1 the resident memory (0 where
// it cannot be read). By read(2), not a stream: the child reads it too, right after the fork.
std::size_t statm(const std::string& pid, int field) {
  char text[128] = "";
  const int fd = ::open(("/proc/" + pid + "/statm").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    const ssize_t n = ::read(fd, text, sizeof text - 1);
    text[n > 0 ? n : 0] = '\0';
    ::close(fd);
  }
  char* at = text;
  unsigned long long pages = 0;
  for (int k = 0; k <= field; ++k) pages = std::strtoull(at, &at, 10);
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

bool write_all(int fd, const void* data, std::size_t size) {
  for (const char* p = static_cast<const char*>(data); size > 0;) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n, size -= static_cast<std::size_t>(n);
  }
  return true;
}

[[noreturn]] void report(int fd, ChildReport::Kind kind, const std::string& text, const void* model = nullptr,
                         std::size_t model_size = 0) {
  const ChildReport header{kind, static_cast<std::uint32_t>(text.size()), model_size};
  const bool sent = write_all(fd, &header, sizeof header) && write_all(fd, text.data(), text.size()) &&
                    write_all(fd, model, model_size);
  ::_exit(sent ? 0 : 1);
}

// The child's bounds: no core file and no file written, its CPU time and (but under
// AddressSanitizer, whose shadow is address space) its address space beyond the parent's; the
// signals of a crash at their default action, so that the parent sees which; no terminal; gone
// with the parent.
void bound_child(const MjcfLimits& limits) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  for (const int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGXCPU, SIGPIPE}) std::signal(s, SIG_DFL);
  std::signal(SIGXFSZ, SIG_IGN);  // a write to a file fails instead
  const auto limit = [](int resource, double value) {
    rlimit r{};
    ::getrlimit(resource, &r);
    r.rlim_cur = r.rlim_max = std::min<rlim_t>(r.rlim_max, static_cast<rlim_t>(value));
    ::setrlimit(resource, &r);
  };
  limit(RLIMIT_CORE, 0);
  limit(RLIMIT_FSIZE, 0);
  limit(RLIMIT_CPU, std::ceil(limits.seconds) + 1);
#ifndef HOFA_ADDRESS_SANITIZER
  limit(RLIMIT_AS, static_cast<double>(statm("self", 0) + megabytes(limits.megabytes)));
#endif
  const int null = ::open("/dev/null", O_RDWR);
  for (const int fd : {0, 1, 2}) ::dup2(null, fd);
}

bool is_out_of_memory(const char* message) { return std::strstr(message, "allocate") != nullptr; }

// The child: MuJoCo parses and compiles the model, makes its data once (so that it fits), and
// reports on `fd`.
[[noreturn]] void load_in_child(const std::string& path, const MjcfLimits& limits, int fd) {
  bound_child(limits);
  char error[1000] = "";
  mjModel* model = nullptr;
  try {
    guarded(path, "to load the model", [&] { model = mj_loadXML(path.c_str(), nullptr, error, sizeof error); });
    if (model == nullptr) report(fd, ChildReport::kRefused, one_line(error));
    guarded(path, "to allocate its data", [&] { mj_deleteData(mj_makeData(model)); });
  } catch (const std::bad_alloc&) {
    report(fd, ChildReport::kOutOfMemory, "");
  } catch (const Error&) {  // guarded's: MuJoCo's mju_error
    report(fd, is_out_of_memory(guard_message) ? ChildReport::kOutOfMemory : ChildReport::kRefused, one_line(guard_message));
  } catch (...) {
    report(fd, ChildReport::kRefused, "an exception in MuJoCo's loader");
  }
  const int size = mj_sizeModel(model);
  if (size <= 0 || static_cast<std::size_t>(size) > megabytes(limits.megabytes)) report(fd, ChildReport::kTooLarge, "");
  void* bytes = std::malloc(static_cast<std::size_t>(size));
  if (bytes == nullptr) report(fd, ChildReport::kOutOfMemory, "");
  mj_saveModel(model, nullptr, bytes, size);
  report(fd, ChildReport::kLoaded, one_line(error), bytes, static_cast<std::size_t>(size));
}

// What the parent saw of the child: what it sent, how it ended, and why the parent ended it.
struct ChildOutcome {
  enum class Stop { kNone, kTime, kMemory, kSize } stop = Stop::kNone;
  std::string received;
  int status = 0;
  bool reaped = false;
};

// Reads the child's report while it runs, and kills it past the time, its resident memory past
// the parent's at the fork plus the limit, or a report past the limit.
ChildOutcome watch(pid_t pid, int fd, const MjcfLimits& limits, std::size_t resident_at_fork) {
  ChildOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  const std::size_t most = sizeof(ChildReport) + 4096 + megabytes(limits.megabytes);
  const std::string proc = std::to_string(pid);
  std::vector<char> chunk(1 << 20);
  pollfd readable{fd, POLLIN, 0};
  const auto read_some = [&](int timeout_ms) {
    readable.revents = 0;
    if (::poll(&readable, 1, timeout_ms) <= 0) return false;
    const ssize_t n = ::read(fd, chunk.data(), chunk.size());
    if (n > 0) outcome.received.append(chunk.data(), static_cast<std::size_t>(n));
    return n > 0 || (n < 0 && errno == EINTR);
  };
  for (bool open = true;;) {
    if (open) {
      open = read_some(10) || (readable.revents & (POLLHUP | POLLERR)) == 0;
    } else {
      ::usleep(10000);
    }
    const pid_t ended = ::waitpid(pid, &outcome.status, WNOHANG);
    if (ended == pid || (ended < 0 && errno == ECHILD)) {
      outcome.reaped = ended == pid;
      break;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (outcome.received.size() > most) {
      outcome.stop = ChildOutcome::Stop::kSize;
    } else if (seconds > limits.seconds) {
      outcome.stop = ChildOutcome::Stop::kTime;
    } else if (statm(proc, 1) > resident_at_fork + megabytes(limits.megabytes)) {
      outcome.stop = ChildOutcome::Stop::kMemory;
    }
    if (outcome.stop != ChildOutcome::Stop::kNone) {
      ::kill(pid, SIGKILL);
      outcome.reaped = ::waitpid(pid, &outcome.status, 0) == pid;
      return outcome;
    }
  }
  while (outcome.received.size() <= most && read_some(0)) {
  }
  return outcome;
}


// The compiled model from mj_saveModel's bytes (mj_loadModel reads them from a virtual file).
mjModel* from_bytes(const std::string& path, const char* bytes, std::size_t size) {
  struct Files {
    mjVFS vfs;
    Files() { mj_defaultVFS(&vfs); }
    ~Files() { mj_deleteVFS(&vfs); }
  };
  const auto files = std::make_unique<Files>();
  const char* const name = "model.mjb";
  if (mj_makeEmptyFileVFS(&files->vfs, name, static_cast<int>(size)) != 0) {
    throw Error({path, 0, 0}, "MuJoCo cannot hold the compiled MJCF model '" + printable(path) + "'");
  }
  std::memcpy(files->vfs.filedata[mj_findFileVFS(&files->vfs, name)], bytes, size);
  mjModel* model = nullptr;
  guarded(path, "to read the compiled model", [&] { model = mj_loadModel(name, &files->vfs); });
  if (model == nullptr) throw Error({path, 0, 0}, "MuJoCo cannot read the compiled MJCF model '" + printable(path) + "'");
  return model;
}

// The model the child compiled, or hofa::Error saying how its load ended.
mjModel* model_of(const std::string& path, const MjcfLimits& limits, const ChildOutcome& outcome, std::string& warnings) {
  const auto failed = [&](const std::string& what) {
    return Error({path, 0, 0}, "loading the MJCF model '" + printable(path) + "' " + what);
  };
  const std::string memory = "needs more than " + std::to_string(limits.megabytes) + " MiB";
  const std::string time = "took more than " + seconds_text(limits.seconds) + " s";
  switch (outcome.stop) {
    case ChildOutcome::Stop::kTime: throw failed(time);
    case ChildOutcome::Stop::kMemory: throw failed(memory);
    case ChildOutcome::Stop::kSize: throw failed("sent more than " + std::to_string(limits.megabytes) + " MiB");
    case ChildOutcome::Stop::kNone: break;
  }
  if (outcome.reaped && WIFSIGNALED(outcome.status)) {
    const int signal = WTERMSIG(outcome.status);
    if (signal == SIGXCPU) throw failed(time);
    const char* name = sigabbrev_np(signal);
    throw failed("crashed (" + (name != nullptr ? "SIG" + std::string(name) : "signal " + std::to_string(signal)) + ")");
  }
  if (outcome.reaped && WEXITSTATUS(outcome.status) != 0) {
    throw failed("ended with status " + std::to_string(WEXITSTATUS(outcome.status)));
  }
  ChildReport header{};
  if (outcome.received.size() < sizeof header) throw failed("ended without a report");
  std::memcpy(&header, outcome.received.data(), sizeof header);
  const std::string text = outcome.received.substr(sizeof header, header.text_size);
  if (text.size() != header.text_size || outcome.received.size() != sizeof header + header.text_size + header.model_size) {
    throw failed("ended with a report cut short");
  }
  switch (header.kind) {
    case ChildReport::kLoaded: break;
    case ChildReport::kRefused:
      throw Error({path, 0, 0}, "MuJoCo cannot load the MJCF model '" + printable(path) + "': " + text);
    case ChildReport::kOutOfMemory: throw failed(memory);
    case ChildReport::kTooLarge: throw failed("compiles to more than " + std::to_string(limits.megabytes) + " MiB");
    default: throw failed("ended with a report of no known kind");
  }
  warnings = text;
  return from_bytes(path, outcome.received.data() + sizeof header + header.text_size, header.model_size);
}

}  // namespace

// Parses and compiles the MJCF model in a child process within `limits` (SECURITY.md).
mjModel* load_isolated(const std::string& path, const MjcfLimits& limits, std::string& warnings) {
  int pipe[2];
  if (::pipe2(pipe, O_CLOEXEC) != 0) {
    throw Error({path, 0, 0}, std::string("cannot start the MJCF model's load (") + std::strerror(errno) + ")");
  }
  const std::size_t resident = statm("self", 1);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipe[0]);
    load_in_child(path, limits, pipe[1]);
  }
  const int fork_error = errno;
  ::close(pipe[1]);
  if (pid < 0) {
    ::close(pipe[0]);
    throw Error({path, 0, 0}, std::string("cannot start the MJCF model's load (") + std::strerror(fork_error) + ")");
  }
  const ChildOutcome outcome = watch(pid, pipe[0], limits, resident);
  ::close(pipe[0]);
  return model_of(path, limits, outcome, warnings);
}

}  // namespace hofa
