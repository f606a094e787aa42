// MuJoCo's C calls from hofa (mujoco_plant.cc, mujoco_load.cc): its errors as hofa::Error and
// its text on one line. Internal to the runtime.
#pragma once

#include <mujoco/mujoco.h>

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <string>

#include "hofa/base/error.h"

namespace hofa::mujoco_calls {

// MuJoCo's errors (mju_error: a stack overflow in mj_forward, an allocation that fails) as
// hofa::Error: its default handler asks for Enter on stdout and exits. The handler jumps back to
// the guarded call of this thread, which throws; MuJoCo's warnings are read from its counters.
inline thread_local std::jmp_buf* guard_point = nullptr;
inline thread_local char guard_message[1000];

inline void on_error(const char* message) {
  std::snprintf(guard_message, sizeof guard_message, "%s", message);
  if (guard_point != nullptr) std::longjmp(*guard_point, 1);
  std::fprintf(stderr, "hofa: MuJoCo error outside hofa's calls: %s\n", printable(message).c_str());
  std::abort();
}

inline void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_error;
    mju_user_warning = [](const char*) {};
  });
}

// MuJoCo's text (on lines, with a trailing newline) on one line.
inline std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (std::size_t at; (at = text.find('\n')) != std::string::npos;) text.replace(at, 1, "; ");
  return text;
}

// Runs `call` (MuJoCo's C functions only: no C++ object lives across the jump), or throws
// hofa::Error with MuJoCo's message, at `path`.
template <class Call>
void guarded(const std::string& path, const char* what, Call call) {
  std::jmp_buf here;
  std::jmp_buf* const outer = guard_point;
  if (setjmp(here) != 0) {
    guard_point = outer;
    throw Error({path, 0, 0}, std::string("MuJoCo failed ") + what + ": " + one_line(guard_message));
  }
  guard_point = &here;
  call();
  guard_point = outer;
}

// Seconds for a message: "60", "0.5".
inline std::string seconds_text(double seconds) {
  std::ostringstream text;
  text << seconds;
  return text.str();
}

}  // namespace hofa::mujoco_calls
