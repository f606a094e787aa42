#include "hofa/process.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hofa/error.h"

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

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input) {
  if (argv.empty()) throw Error({}, "no program to run");
  Pipe in, out, err;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in.fd[0], 0);
  posix_spawn_file_actions_adddup2(&actions, out.fd[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err.fd[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw Error({}, "cannot run '" + argv[0] + "': " + std::strerror(spawned));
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
  while (out.fd[0] >= 0 || err.fd[0] >= 0) {
    pollfd fds[3] = {{out.fd[0], POLLIN, 0}, {err.fd[0], POLLIN, 0}, {in.fd[1], POLLOUT, 0}};
    if (::poll(fds, 3, -1) < 0) {
      if (errno == EINTR) continue;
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
  return result;
}

}  // namespace hofa
