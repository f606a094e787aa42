#include "symbolic/budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <csignal>
#include <cstring>
#include <sys/time.h>
#include <unistd.h>

namespace hofa {

thread_local Budget* Budget::active_ = nullptr;

namespace {

// What the watchdog's signal handler may read: plain storage, written before it is armed.
char watchdog_spec[1024];
char watchdog_seconds[32];
const char* volatile watchdog_stage = "reading the model";
void (*previous_alarm_handler)(int) = SIG_DFL;  // restored when the watchdog is disarmed,
itimerval previous_timer{};                     // with the timer it replaced
long long watchdog_armed_micros = 0;

void append(char*& at, const char* end, const char* text) {
  while (*text && at < end) *at++ = *text++;
}

extern "C" void watchdog_expired(int) {
  char message[1600];
  char* at = message;
  const char* end = message + sizeof message - 1;
  append(at, end, watchdog_spec);
  append(at, end, ": error: the derivation took more than ");
  append(at, end, watchdog_seconds);
  append(at, end, " s in stage '");
  append(at, end, watchdog_stage);
  append(at, end, "' (raise it with --time-limit)\n");
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, message, static_cast<std::size_t>(at - message));
  ::_exit(1);
}

}  // namespace

void Budget::arm_watchdog(const std::string& spec, const BudgetLimits& limits, double grace) {
  std::snprintf(watchdog_spec, sizeof watchdog_spec, "%s", spec.c_str());
  std::snprintf(watchdog_seconds, sizeof watchdog_seconds, "%g", limits.seconds);
  watchdog_stage = "reading the model";
  previous_alarm_handler = std::signal(SIGALRM, watchdog_expired);
  itimerval timer{};
  const double total = limits.seconds + grace;
  timer.it_value.tv_sec = static_cast<time_t>(total);
  timer.it_value.tv_usec = static_cast<suseconds_t>((total - static_cast<double>(timer.it_value.tv_sec)) * 1e6);
  watchdog_armed_micros = static_cast<long long>(timer.it_value.tv_sec) * 1000000 + timer.it_value.tv_usec;
  ::setitimer(ITIMER_REAL, &timer, &previous_timer);
}

// The host's (Python's) handler and timer back, the time the derivation took off the timer.
void Budget::disarm_watchdog() {
  const itimerval off{};
  itimerval left{};
  ::setitimer(ITIMER_REAL, &off, &left);  // off, reading what the watchdog had left
  std::signal(SIGALRM, previous_alarm_handler == SIG_ERR ? SIG_DFL : previous_alarm_handler);
  if (previous_timer.it_value.tv_sec == 0 && previous_timer.it_value.tv_usec == 0) return;  // none was set
  const auto micros = [](const timeval& t) { return static_cast<long long>(t.tv_sec) * 1000000 + t.tv_usec; };
  // The watchdog ran (armed - left); the host's timer is that much nearer, at least 1 us.
  const long long armed = watchdog_armed_micros, used = armed - micros(left.it_value);
  long long remaining = micros(previous_timer.it_value) - used;
  if (remaining < 1) remaining = 1;
  previous_timer.it_value.tv_sec = static_cast<time_t>(remaining / 1000000);
  previous_timer.it_value.tv_usec = static_cast<suseconds_t>(remaining % 1000000);
  ::setitimer(ITIMER_REAL, &previous_timer, nullptr);
  previous_timer = itimerval{};
}

BudgetLimits checked_limits(double seconds, double nodes) {
  char text[160];
  if (!(seconds > 0 && seconds <= BudgetLimits::kMaxSeconds)) {  // NaN fails both
    std::snprintf(text, sizeof text, "--time-limit must be a positive finite number of seconds, at most %g, got %g",
                  BudgetLimits::kMaxSeconds, seconds);
    throw Error({}, text);
  }
  if (!(nodes >= 1 && nodes <= BudgetLimits::kMaxNodes && nodes == std::floor(nodes))) {
    std::snprintf(text, sizeof text, "--size-limit must be a whole number from 1 to %.0f, got %g", BudgetLimits::kMaxNodes,
                  nodes);
    throw Error({}, text);
  }
  BudgetLimits limits;
  limits.seconds = seconds;
  limits.nodes = static_cast<std::size_t>(nodes);
  return limits;
}

Budget::Budget(const BudgetLimits& limits) : limits_(limits), start_(std::chrono::steady_clock::now()), outer_(active_) {
  active_ = this;
}

Budget::~Budget() { active_ = outer_; }

double Budget::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Budget::stage(const char* name) {
  if (!active_) return;
  active_->stage_ = name;
  watchdog_stage = name;
}

const char* Budget::current_stage() { return active_ ? active_->stage_ : "the derivation"; }

void Budget::check() {
  if (!active_) return;
  if (active_->elapsed() > active_->limits_.seconds) {
    char text[160];
    std::snprintf(text, sizeof text, "the derivation took more than %g s in stage '%s' (raise it with --time-limit)",
                  active_->limits_.seconds, active_->stage_);
    throw BudgetExceeded({}, text);
  }
}

const GiNaC::ex& Budget::check(const GiNaC::ex& e) {
  check();
  if (!active_) return e;
  const std::size_t size = expression_size(e, active_->limits_.nodes);
  active_->peak_nodes_ = std::max(active_->peak_nodes_, size);
  if (size > active_->limits_.nodes) {
    throw BudgetExceeded({}, "an expression of stage '" + std::string(active_->stage_) + "' grew past " +
                        std::to_string(active_->limits_.nodes) + " nodes (raise it with --size-limit)");
  }
  return e;
}

namespace {

// An upper estimate of the number of terms of e.expand().
double expanded_terms(const GiNaC::ex& e) {
  if (GiNaC::is_a<GiNaC::add>(e)) {
    double terms = 0;
    for (std::size_t i = 0; i < e.nops(); ++i) terms += expanded_terms(e.op(i));
    return terms;
  }
  if (GiNaC::is_a<GiNaC::mul>(e)) {
    double terms = 1;
    for (std::size_t i = 0; i < e.nops(); ++i) terms *= expanded_terms(e.op(i));
    return terms;
  }
  if (GiNaC::is_a<GiNaC::power>(e) && GiNaC::is_a<GiNaC::numeric>(e.op(1)) &&
      GiNaC::ex_to<GiNaC::numeric>(e.op(1)).is_pos_integer()) {
    const double t = expanded_terms(e.op(0)), n = GiNaC::ex_to<GiNaC::numeric>(e.op(1)).to_double();
    return t <= 1 ? 1 : std::exp(std::lgamma(t + n) - std::lgamma(n + 1) - std::lgamma(t));
  }
  return 1;
}

}  // namespace

void Budget::check_expansion(const GiNaC::ex& e) {
  check();
  if (!active_) return;
  const double terms = expanded_terms(e);
  if (terms > static_cast<double>(active_->limits_.nodes)) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "an expression of stage '%s' would expand to about %.2g terms, past %zu nodes (raise it with "
                  "--size-limit)",
                  active_->stage_, terms, active_->limits_.nodes);
    throw BudgetExceeded({}, text);
  }
}

std::size_t expression_size(const GiNaC::ex& e, std::size_t cap) {
  std::size_t count = 0;
  std::vector<GiNaC::ex> pending{e};
  while (!pending.empty() && count <= cap) {
    const GiNaC::ex node = std::move(pending.back());
    pending.pop_back();
    ++count;
    for (std::size_t i = 0; i < node.nops(); ++i) pending.push_back(node.op(i));
  }
  return std::min(count, cap + 1);
}

}  // namespace hofa
