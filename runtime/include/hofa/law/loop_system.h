// What detail::sampled_loop (law/sampled_loop.h) asks of a System that only some systems have:
// a plant that integrates itself, the plant at a stage in one evaluation, a count per lane. Each
// is an overload pair, the first chosen where the System has the member (the int argument
// prefers it), the second otherwise. Embedded in every generated header with the sampled loop.
#pragma once

namespace hofa {
namespace detail {
// hofa:embed begin
// Whether the system's plant integrates itself (System::advance(u, h, state), true where it did:
// an external plant) rather than by the loop's RK4 on its parts.
template <class System, class Input, class State>
inline auto advanced(System& system, const Input& u, double h, State& state, int) -> decltype(system.advance(u, h, state)) {
  return system.advance(u, h, state);
}
template <class System, class Input, class State>
inline bool advanced(System&, const Input&, double, State&, long) noexcept { return false; }

// ds/dt = plant(s, u) by the system's plant where it has one (System::plant(s, u, ds)): true;
// else false, and the loop takes ds/dt from the plant's parts.
template <class System, class State, class Input>
inline auto planted(System& system, const State& s, const Input& u, State& ds, int)
    -> decltype(system.plant(s, u, ds), true) {
  system.plant(s, u, ds);
  return true;
}
template <class System, class State, class Input>
inline bool planted(System&, const State&, const Input&, State&, long) noexcept { return false; }

// System::retire(lane) where the system counts per lane (lanes), else nothing.
template <class System>
inline auto retired(System& system, int l, int) -> decltype(system.retire(l)) {
  return system.retire(l);
}
template <class System>
inline void retired(System&, int, long) noexcept {}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
