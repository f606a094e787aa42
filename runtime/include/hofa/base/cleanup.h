// What a terminating signal (SIGINT, SIGTERM, SIGHUP) or the end of a run's budget must not
// leave behind (SECURITY.md): the temporary of an output being written, a staging directory and
// its lock, a compiler and the processes it started. Each registers itself for as long as it exists (a Pending); the
// hofa command line waits for those signals in a thread of its own (handle_termination_signals)
// and, on one, kills the compilers' process groups, removes the files and directories, and
// ends with that signal. Header-only, so that every stage can use it.
#pragma once

#include <pthread.h>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <list>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

namespace hofa {

class Cleanup {
 public:
  enum class Kind { file, directory, process_group };

 private:
  struct Entry {
    Kind kind;
    std::string path;
    pid_t group;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::list<Entry>& entries() {
    static std::list<Entry> e;
    return e;
  }

 public:
  // One thing to undo on a signal, registered while it lives.
  class Pending {
   public:
    Pending(Kind kind, std::string path, pid_t group = 0) {
      const std::lock_guard<std::mutex> lock(mutex());
      at_ = entries().insert(entries().end(), {kind, std::move(path), group});
    }
    ~Pending() {
      const std::lock_guard<std::mutex> lock(mutex());
      entries().erase(at_);
    }
    Pending(const Pending&) = delete;
    Pending& operator=(const Pending&) = delete;

   private:
    std::list<Entry>::iterator at_;
  };

  // Undoes everything registered: the process groups killed first (a compiler must not write
  // into a directory being removed), then the files and the directories, whole. Runs once; what
  // registers afterwards is not undone.
  static void run() {
    const std::lock_guard<std::mutex> lock(mutex());
    for (const Entry& e : entries()) {
      if (e.kind == Kind::process_group && e.group > 0) ::kill(-e.group, SIGKILL);
    }
    for (const Entry& e : entries()) {
      std::error_code ignored;
      if (e.kind == Kind::file) std::filesystem::remove(e.path, ignored);
      if (e.kind == Kind::directory) std::filesystem::remove_all(e.path, ignored);  // never through a link
    }
  }
};

// For a program's main(), before it starts any thread: SIGINT, SIGTERM and SIGHUP are blocked in
// every thread and taken by one that runs Cleanup::run() and then ends the process by the same
// signal (so a shell sees it as interrupted).
inline void handle_termination_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int received = 0;
    while (sigwait(&set, &received) != 0) {
    }
    Cleanup::run();
    ::signal(received, SIG_DFL);
    sigset_t only;
    sigemptyset(&only);
    sigaddset(&only, received);
    pthread_sigmask(SIG_UNBLOCK, &only, nullptr);
    ::raise(received);
  }).detach();
}

// For a program's main(): the whole run's wall-time budget. Past `seconds` a thread prints
// "error: <what> took more than N s (<flag> raises it)", runs Cleanup::run() and ends the
// process with status 1, whatever the run was doing (a law's own loop in a compiled object
// cannot be asked to stop).
inline void arm_run_budget(double seconds, const std::string& what, const std::string& flag) {
  std::thread([seconds, what, flag] {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    char seconds_text[32];
    std::snprintf(seconds_text, sizeof seconds_text, "%g", seconds);
    const std::string message = "error: " + what + " took more than " + seconds_text + " s (" + flag + " raises it)\n";
    Cleanup::run();
    (void)!::write(2, message.data(), message.size());
    ::_exit(1);
  }).detach();
}

}  // namespace hofa
