#include "hofa/base/process.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hofa/base/cleanup.h"
#include "hofa/base/error.h"

extern char** environ;

namespace hofa {
namespace {

// Both ends of a pipe, closed on scope exit; close-on-exec so that no child inherits them.
struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (::pipe2(fd, O_CLOEXEC) != 0) throw Error({}, std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  ~Pipe() {
    for (int& f : fd) close(f);
  }
  static void close(int& f) {
    if (f >= 0) ::close(f);
    f = -1;
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
};

}  // namespace

std::vector<std::string> split_words(const std::string& command) {
  std::vector<std::string> words;
  std::string word;
  for (char c : command) {
    if (c == ' ' || c == '\t' || c == '\n') {
      if (!word.empty()) words.push_back(word), word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

namespace {

// The file posix_spawnp would run for `name`: itself when it has a '/', else the first
// executable of that name in PATH (default /usr/bin:/bin); "" if none.
std::string program_file(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  const std::string directories = path && *path ? path : "/usr/bin:/bin";
  for (std::size_t from = 0; from <= directories.size();) {
    const std::size_t to = std::min(directories.find(':', from), directories.size());
    const std::string directory = directories.substr(from, to - from);
    const std::string candidate = (directory.empty() ? "." : directory) + "/" + name;
    struct stat s {};
    if (::stat(candidate.c_str(), &s) == 0 && S_ISREG(s.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    from = to + 1;
  }
  return "";
}

std::atomic<bool (*)()> interrupt_check{nullptr};

// The guardian of a program's process group: a process of hofa's own (forked, not executed) that
// waits on a pipe for hofa's word that the program is done. Should hofa die first, however (a
// SIGKILL included), the pipe closes without it and the guardian kills the whole group: the
// PR_SET_PDEATHSIG of the driver does not reach what the driver started (cc1plus, as, ld).
class Guardian {
 public:
  explicit Guardian(pid_t group) {
    Pipe word;
    pid_ = ::fork();
    if (pid_ == 0) {  // async-signal-safe calls only
      struct sigaction ignore {};
      ignore.sa_handler = SIG_IGN;
      for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(s, &ignore, nullptr);
      for (int fd = 0; fd < 4096; ++fd) {
        if (fd != word.fd[0]) ::close(fd);  // hofa's locks and pipes are not the guardian's to hold
      }
      char done = 0;
      ssize_t got = 0;
      while ((got = ::read(word.fd[0], &done, 1)) < 0 && errno == EINTR) {
      }
      if (got == 0) ::kill(-group, SIGKILL);
      ::_exit(0);
    }
    if (pid_ > 0) std::swap(write_, word.fd[1]);
  }
  // The word (before the program is reaped: its group's ID cannot have been reused), then the
  // guardian's end.
  ~Guardian() {
    if (pid_ <= 0) return;
    (void)!::write(write_, "x", 1);
    ::close(write_);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  Guardian(const Guardian&) = delete;
  Guardian& operator=(const Guardian&) = delete;

 private:
  pid_t pid_ = -1;
  int write_ = -1;
};

// `environ` with each NAME=value of `overrides` in place of NAME's own.
std::vector<std::string> environment_with(const std::vector<std::string>& overrides) {
  std::vector<std::string> result;
  const auto name_of = [](const std::string& entry) { return entry.substr(0, entry.find('=') + 1); };
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const bool replaced = std::any_of(overrides.begin(), overrides.end(),
                                      [&](const std::string& o) { return name_of(o) == name_of(entry); });
    if (!replaced) result.push_back(entry);
  }
  result.insert(result.end(), overrides.begin(), overrides.end());
  return result;
}

}  // namespace

void set_interrupt_check(bool (*check)()) { interrupt_check = check; }

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input, const ProcessLimits& limits,
                          const std::vector<std::string>& environment) {
  if (argv.empty()) throw Error({}, "no program to run");
  const std::string program = program_file(argv[0]);
  if (program.empty()) throw Error({}, "cannot run '" + argv[0] + "': " + std::strerror(ENOENT));
  Pipe in, out, err, exec_failure;
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::vector<std::string> variables = environment_with(environment);
  std::vector<char*> envp;
  for (const std::string& v : variables) envp.push_back(const_cast<char*>(v.c_str()));
  envp.push_back(nullptr);
  const rlimit memory{static_cast<rlim_t>(limits.memory_mib * 1048576.0), static_cast<rlim_t>(limits.memory_mib * 1048576.0)};
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error({}, "cannot run '" + argv[0] + "': " + std::strerror(errno));
  if (pid == 0) {  // the child: async-signal-safe calls only, until execve
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // hofa died before the line above
    sigset_t none;
    sigemptyset(&none);
    ::pthread_sigmask(SIG_SETMASK, &none, nullptr);  // hofa blocks some (cleanup.h); the program must not
    struct sigaction default_action {};
    default_action.sa_handler = SIG_DFL;
    ::sigaction(SIGPIPE, &default_action, nullptr);
    if (limits.memory_mib > 0) ::setrlimit(RLIMIT_DATA, &memory);
    ::dup2(in.fd[0], 0), ::dup2(out.fd[1], 1), ::dup2(err.fd[1], 2);
    ::execve(program.c_str(), args.data(), envp.data());
    const int failure = errno;
    (void)!::write(exec_failure.fd[1], &failure, sizeof failure);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // (also here: whichever runs first)
  const Cleanup::Pending group(Cleanup::Kind::process_group, "", pid);
  const Guardian guardian(pid);
  Pipe::close(exec_failure.fd[1]);
  int failure = 0;
  ssize_t got_failure = 0;
  while ((got_failure = ::read(exec_failure.fd[0], &failure, sizeof failure)) < 0 && errno == EINTR) {
  }
  if (got_failure == sizeof failure) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw Error({}, "cannot run '" + argv[0] + "': " + std::strerror(failure));
  }
  Pipe::close(in.fd[0]);
  Pipe::close(out.fd[1]);
  Pipe::close(err.fd[1]);

  // Feed stdin and drain both outputs together, so that no pipe fills up and stalls the child.
  ProcessResult result;
  std::size_t written = 0;
  if (input.empty()) Pipe::close(in.fd[1]);
  const struct sigaction ignore_pipe = [] {
    struct sigaction a {};
    a.sa_handler = SIG_IGN;
    return a;
  }();
  // A child that exits early must not kill us with SIGPIPE; only a write to its stdin can raise
  // it, so a run with no input leaves the disposition alone (hofa compiles two units at once, and
  // two threads saving and restoring it could leave it changed).
  struct sigaction previous {};
  if (!input.empty()) sigaction(SIGPIPE, &ignore_pipe, &previous);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limits.seconds);
  bool (*const interrupted)() = interrupt_check.load();
  bool stopped = false;
  while (out.fd[0] >= 0 || err.fd[0] >= 0) {
    pollfd fds[3] = {{out.fd[0], POLLIN, 0}, {err.fd[0], POLLIN, 0}, {in.fd[1], POLLOUT, 0}};
    int wait_ms = -1;
    if (limits.seconds > 0) {
      const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) {  // the program and everything it started, at once
        ::kill(-pid, SIGKILL);
        result.timed_out = true;
        break;
      }
      wait_ms = static_cast<int>(std::min(left * 1000 + 1, 60000.0));
    }
    if (interrupted) wait_ms = wait_ms < 0 ? 100 : std::min(wait_ms, 100);
    if (::poll(fds, 3, wait_ms) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (interrupted && interrupted()) {
      ::kill(-pid, SIGKILL);
      stopped = true;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[65536];
      const ssize_t got = ::read(fds[i].fd, buffer, sizeof buffer);
      if (got > 0) {
        (i == 0 ? result.output : result.errors).append(buffer, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        Pipe::close(i == 0 ? out.fd[0] : err.fd[0]);
      }
    }
    if (fds[2].fd >= 0 && fds[2].revents != 0) {
      const ssize_t put = ::write(in.fd[1], input.data() + written, input.size() - written);
      if (put > 0) written += static_cast<std::size_t>(put);
      if ((put < 0 && errno != EINTR) || written == input.size()) Pipe::close(in.fd[1]);
    }
  }
  Pipe::close(in.fd[1]);
  if (!input.empty()) sigaction(SIGPIPE, &previous, nullptr);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (stopped) throw Interrupted();
  return result;
}

}  // namespace hofa
