// The derivation budget (SECURITY.md): a spec is untrusted, and a few hundred bytes of it
// (`(1+x+z+theta)^16`, 100 nested `sin(`) can ask GiNaC for hours and gigabytes. Each stage
// of the derivation runs under a limit on the time since the derivation began and on the size
// of the expressions it makes; past either, it stops with an error naming the stage and the
// size reached. The defaults are far above what the shipped and realistic models need (the
// 6-DOF quadrotor: 0.1 s, largest expression about 6,000 nodes); `--time-limit` and
// `--size-limit` raise them.
#pragma once

#include <ginac/ginac.h>

#include <hofa/error.h>

#include <chrono>
#include <cstddef>
#include <string>

namespace hofa {

// What the budget throws: an Error that no search may take for a failed candidate.
class BudgetExceeded : public Error {
 public:
  using Error::Error;
};

struct BudgetLimits {
  double seconds = 60;        // wall time of the whole derivation
  std::size_t nodes = 200000;  // nodes of one expression (its tree, shared parts counted each time)

  // The most either may be raised to: about 11.6 days (the watchdog's timer holds it), and a
  // billion nodes.
  static constexpr double kMaxSeconds = 1e6;
  static constexpr double kMaxNodes = 1e9;
};

// The limits as `--time-limit` and `--size-limit` give them (or the Python module's time_limit
// and size_limit), or hofa::Error naming the option: seconds a positive finite number of at most
// kMaxSeconds (NaN and inf would disable the budget and its watchdog), nodes a whole number from
// 1 to kMaxNodes.
[[nodiscard]] BudgetLimits checked_limits(double seconds, double nodes);

// The budget of the derivation in progress on this thread, from construction to destruction.
class Budget {
 public:
  explicit Budget(const BudgetLimits& limits);
  ~Budget();
  Budget(const Budget&) = delete;
  Budget& operator=(const Budget&) = delete;

  // Names the stage now running, for the message.
  static void stage(const char* name);
  [[nodiscard]] static const char* current_stage();
  // Throws BudgetExceeded when the time is up.
  static void check();
  // The same, and when e has more nodes than allowed. Returns e.
  static const GiNaC::ex& check(const GiNaC::ex& e);
  // Before e.expand(): refuses when the expansion would pass the size limit, estimated from e's
  // shape (a power of a sum of t terms to n has C(t + n - 1, n) terms), so that one GiNaC call
  // never starts what no check inside it could stop.
  static void check_expansion(const GiNaC::ex& e);
  // check() every few thousand calls: for loops over every node of an expression.
  static void tick() {
    if (active_ && ++active_->ticks_ % 4096 == 0) check();
  }

  // What the derivation used so far: seconds, and the largest expression checked.
  [[nodiscard]] double elapsed() const;
  [[nodiscard]] std::size_t peak_nodes() const { return peak_nodes_; }
  [[nodiscard]] const BudgetLimits& limits() const { return limits_; }

  // For the command line: past the time limit plus `grace` seconds, even inside one GiNaC call
  // that never returns to a check, the process prints the budget message for `spec` and exits
  // with status 1 (a derivation writes nothing before it ends, so nothing is lost).
  static void arm_watchdog(const std::string& spec, const BudgetLimits& limits, double grace = 2);
  static void disarm_watchdog();

 private:
  static thread_local Budget* active_;

  BudgetLimits limits_;
  std::chrono::steady_clock::time_point start_;
  const char* stage_ = "reading the model";
  std::size_t peak_nodes_ = 0;
  unsigned long ticks_ = 0;
  Budget* outer_;
};

// The number of nodes of e's expression tree, counted up to `cap` (then cap + 1).
[[nodiscard]] std::size_t expression_size(const GiNaC::ex& e, std::size_t cap);

}  // namespace hofa
