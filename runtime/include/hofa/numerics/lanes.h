// Trials side by side (docs/design.md §2, "The sampled loop"): Lanes<L> holds one double of each
// of L trials and computes lane by lane, in loops the compiler puts into SIMD registers; a
// LaneMask holds a condition per lane, and LaneMatrix a small matrix of lanes. The sampled loop
// is written once over its scalar, double (one trial) or Lanes (L trials), with the helpers
// below, which are the identity for double. Each generated header embeds the text between the
// embed markers into its namespace `detail`, where the fused loop runs kLanes trials at once.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "hofa/numerics/guard.h"
#include "hofa/numerics/sine.h"

namespace hofa {
namespace detail {
// hofa:embed begin
template <int L>
struct LaneMask {
  std::int64_t on[L];  // 0 or 1 (as wide as a lane: bool arrays keep GCC from vectorizing)
};

template <int L>
struct Lanes {
  double v[L];
  Lanes() noexcept = default;  // uninitialized, as a double is
  Lanes(double x) noexcept {  // NOLINT: implicit, a constant is the same in every lane
    for (int l = 0; l < L; ++l) v[l] = x;
  }
};

// Lane-by-lane arithmetic and comparisons, with a double on either side.
#define HOFA_LANE_OPERATOR(op, Result, result)                                                   \
  template <int L>                                                                                \
  inline Result operator op(const Lanes<L>& a, const Lanes<L>& b) noexcept {                      \
    Result r;                                                                                      \
    for (int l = 0; l < L; ++l) r.result[l] = a.v[l] op b.v[l];                                   \
    return r;                                                                                      \
  }                                                                                                \
  template <int L>                                                                                \
  inline Result operator op(double a, const Lanes<L>& b) noexcept { return Lanes<L>(a) op b; }    \
  template <int L>                                                                                \
  inline Result operator op(const Lanes<L>& a, double b) noexcept { return a op Lanes<L>(b); }
HOFA_LANE_OPERATOR(+, Lanes<L>, v)
HOFA_LANE_OPERATOR(-, Lanes<L>, v)
HOFA_LANE_OPERATOR(*, Lanes<L>, v)
HOFA_LANE_OPERATOR(/, Lanes<L>, v)
HOFA_LANE_OPERATOR(<, LaneMask<L>, on)
HOFA_LANE_OPERATOR(<=, LaneMask<L>, on)
HOFA_LANE_OPERATOR(>, LaneMask<L>, on)
HOFA_LANE_OPERATOR(>=, LaneMask<L>, on)
HOFA_LANE_OPERATOR(==, LaneMask<L>, on)
#undef HOFA_LANE_OPERATOR
template <int L>
inline Lanes<L> operator-(const Lanes<L>& a) noexcept {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = -a.v[l];
  return r;
}
template <int L>
inline Lanes<L>& operator+=(Lanes<L>& a, const Lanes<L>& b) noexcept { return a = a + b; }
template <int L>
inline LaneMask<L> operator&&(const LaneMask<L>& a, const LaneMask<L>& b) noexcept {
  LaneMask<L> r;
  for (int l = 0; l < L; ++l) r.on[l] = a.on[l] & b.on[l];
  return r;
}
template <int L>
inline LaneMask<L> operator||(const LaneMask<L>& a, const LaneMask<L>& b) noexcept {
  LaneMask<L> r;
  for (int l = 0; l < L; ++l) r.on[l] = a.on[l] | b.on[l];
  return r;
}
template <int L>
inline LaneMask<L> operator!(const LaneMask<L>& a) noexcept {
  LaneMask<L> r;
  for (int l = 0; l < L; ++l) r.on[l] = a.on[l] ^ 1;
  return r;
}

// The loop's view of its scalar: how many lanes, the mask type, lane l, a condition's choice.
template <class Real>
struct LaneTraits {
  static constexpr int kLanes = 1;
  using Mask = bool;
};
template <int L>
struct LaneTraits<Lanes<L>> {
  static constexpr int kLanes = L;
  using Mask = LaneMask<L>;
};
inline double& lane(double& x, int) noexcept { return x; }
inline double lane(const double& x, int) noexcept { return x; }
template <int L>
inline double& lane(Lanes<L>& x, int l) noexcept { return x.v[l]; }
template <int L>
inline double lane(const Lanes<L>& x, int l) noexcept { return x.v[l]; }
inline bool& lane(bool& c, int) noexcept { return c; }
inline bool lane(const bool& c, int) noexcept { return c; }
template <int L>
inline std::int64_t& lane(LaneMask<L>& c, int l) noexcept { return c.on[l]; }
template <int L>
inline bool lane(const LaneMask<L>& c, int l) noexcept { return c.on[l] != 0; }
// The same condition in every lane.
template <class Real>
inline typename LaneTraits<Real>::Mask every_lane(bool c) noexcept {
  typename LaneTraits<Real>::Mask m;
  for (int l = 0; l < LaneTraits<Real>::kLanes; ++l) lane(m, l) = c;
  return m;
}
inline bool any(bool c) noexcept { return c; }
template <int L>
inline bool any(const LaneMask<L>& c) noexcept {
  std::int64_t r = 0;
  for (int l = 0; l < L; ++l) r |= c.on[l];
  return r != 0;
}
inline bool all(bool c) noexcept { return c; }
template <int L>
inline bool all(const LaneMask<L>& c) noexcept {
  std::int64_t r = 1;
  for (int l = 0; l < L; ++l) r &= c.on[l];
  return r != 0;
}
inline double select(bool c, double a, double b) noexcept { return c ? a : b; }
template <int L>
inline Lanes<L> select(const LaneMask<L>& c, const Lanes<L>& a, const Lanes<L>& b) noexcept {
  Lanes<L> r;
  for (int l = 0; l < L; ++l) r.v[l] = c.on[l] != 0 ? a.v[l] : b.v[l];
  return r;
}
template <int L>
inline LaneMask<L> select(const LaneMask<L>& c, const LaneMask<L>& a, const LaneMask<L>& b) noexcept {
  LaneMask<L> r;
  for (int l = 0; l < L; ++l) r.on[l] = c.on[l] != 0 ? a.on[l] : b.on[l];
  return r;
}

// A column-major matrix of lanes at fixed sizes, as much of Eigen's interface as the loop uses.
template <class Real, int R, int C = 1>
struct LaneMatrix {
  Real entries[R * C > 0 ? R * C : 1];  // (a law without parameters has a matrix of none)
  static LaneMatrix Zero(long = R, long = C) noexcept { return LaneMatrix(); }
  static constexpr long size() { return R * C; }
  Real& operator[](long i) noexcept { return entries[i]; }
  const Real& operator[](long i) const noexcept { return entries[i]; }
  Real& operator()(long i, long j) noexcept { return entries[i + j * R]; }
  const Real& operator()(long i, long j) const noexcept { return entries[i + j * R]; }
  Real* data() noexcept { return entries; }
  const Real* data() const noexcept { return entries; }
};

// The functions a law may call, for double (the standard library's) and lane by lane: in each
// lane the standard library's, but sin and cos (sin_cos below).
#define HOFA_LANE_FUNCTION(name)                                                        \
  inline double name(double x) noexcept { return std::name(x); }                        \
  template <int L>                                                                      \
  inline Lanes<L> name(const Lanes<L>& x) noexcept {                                    \
    Lanes<L> r;                                                                         \
    for (int l = 0; l < L; ++l) r.v[l] = std::name(x.v[l]);                             \
    return r;                                                                           \
  }
HOFA_LANE_FUNCTION(tan)
HOFA_LANE_FUNCTION(asin)
HOFA_LANE_FUNCTION(acos)
HOFA_LANE_FUNCTION(atan)
HOFA_LANE_FUNCTION(sinh)
HOFA_LANE_FUNCTION(cosh)
HOFA_LANE_FUNCTION(tanh)
HOFA_LANE_FUNCTION(exp)
HOFA_LANE_FUNCTION(log)
HOFA_LANE_FUNCTION(abs)
HOFA_LANE_FUNCTION(sqrt)
HOFA_LANE_FUNCTION(expm1)
#undef HOFA_LANE_FUNCTION
#define HOFA_LANE_FUNCTION2(name)                                                                \
  inline double name(double x, double y) noexcept { return std::name(x, y); }                    \
  template <int L>                                                                               \
  inline Lanes<L> name(const Lanes<L>& x, const Lanes<L>& y) noexcept {                          \
    Lanes<L> r;                                                                                  \
    for (int l = 0; l < L; ++l) r.v[l] = std::name(x.v[l], y.v[l]);                              \
    return r;                                                                                    \
  }                                                                                              \
  template <int L>                                                                               \
  inline Lanes<L> name(const Lanes<L>& x, double y) noexcept { return name(x, Lanes<L>(y)); }    \
  template <int L>                                                                               \
  inline Lanes<L> name(double x, const Lanes<L>& y) noexcept { return name(Lanes<L>(x), y); }
HOFA_LANE_FUNCTION2(atan2)
HOFA_LANE_FUNCTION2(pow)
HOFA_LANE_FUNCTION2(fmin)
HOFA_LANE_FUNCTION2(fmax)
#undef HOFA_LANE_FUNCTION2

// sin and cos of one argument, of a double or of every lane at once: hofa_sin_cos_near or
// hofa_sin_cos_reduced (sine.h; the same bits), and where beyond their reach, or not finite, the
// standard library's.
template <class Real>
struct SinCos {
  Real sine, cosine;
};
HOFA_SINE_INLINE SinCos<double> sin_cos(double x) noexcept {  // (inlined: one run waits on it)
  SinCos<double> r;
  if (hofa_sine_reaches(x)) {
    hofa_sin_cos_near(x, &r.sine, &r.cosine);
  } else {
    r.sine = std::sin(x), r.cosine = std::cos(x);
  }
  return r;
}
template <int L>
inline SinCos<Lanes<L>> sin_cos(const Lanes<L>& x) noexcept {
  double a[L], sine[L], cosine[L];
  for (int l = 0; l < L; ++l) a[l] = x.v[l];
  std::int64_t far = 0;
  for (int l = 0; l < L; ++l) {  // one SIMD loop
    hofa_sin_cos_reduced(a[l], &sine[l], &cosine[l]);
    far |= hofa_sine_reaches(a[l]) ? 0 : 1;
  }
  SinCos<Lanes<L>> r;
  for (int l = 0; l < L; ++l) r.sine.v[l] = sine[l], r.cosine.v[l] = cosine[l];
  if (!far) return r;
  for (int l = 0; l < L; ++l) {
    if (hofa_sine_reaches(a[l])) continue;
    r.sine.v[l] = std::sin(a[l]);
    r.cosine.v[l] = std::cos(a[l]);
  }
  return r;
}
template <class Real>
inline Real sin(const Real& x) noexcept {
  return sin_cos(x).sine;
}
template <class Real>
inline Real cos(const Real& x) noexcept {
  return sin_cos(x).cosine;
}

// guard() and finite_or_zero() lane by lane: `activations` counts per lane (L counters).
template <int L>
inline Lanes<L> guard(const Lanes<L>& value, double margin, int* activations) noexcept {
  Lanes<L> r;
  int clipped[L];
  for (int l = 0; l < L; ++l) {  // guard() in each lane, without a branch
    const double v = value.v[l];
    const bool kept = std::abs(v) >= margin;
    r.v[l] = kept ? v : v < 0.0 ? -margin : margin;
    clipped[l] = kept ? 0 : 1;
  }
  if (activations != nullptr) {
    for (int l = 0; l < L; ++l) activations[l] += clipped[l];
  }
  return r;
}
template <int L, int R, int C>
inline void finite_or_zero(LaneMatrix<Lanes<L>, R, C>& m, int* activations) noexcept {
  Lanes<L> sum = 0.0;  // the common case: one sum and one test a lane
  for (int i = 0; i < R * C; ++i) sum += m.entries[i];
  std::int64_t finite = 1;
  for (int l = 0; l < L; ++l) finite &= sum.v[l] - sum.v[l] == 0.0 ? 1 : 0;  // (NaN for NaN and Inf)
  if (finite != 0) return;
  for (int l = 0; l < L; ++l) {
    if (std::isfinite(sum.v[l])) continue;
    for (int i = 0; i < R * C; ++i) {
      if (std::isfinite(m.entries[i].v[l])) continue;
      m.entries[i].v[l] = 0.0;
      if (activations != nullptr) ++activations[l];
    }
  }
}
// hofa:embed end
}  // namespace detail
}  // namespace hofa
