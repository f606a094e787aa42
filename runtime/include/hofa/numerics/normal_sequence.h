// The noise of the sampled loop (hofa_loop_effects' noise_sigma and seed): one seeded Gaussian
// sequence, and L of them side by side in SIMD lanes. Embedded in every generated header with
// the sampled loop (law/sampled_loop.h).
#pragma once

#include <cmath>
#include <cstdint>

#include "hofa/numerics/lanes.h"

namespace hofa {
namespace detail {
// hofa:embed begin
// Gaussian deviates from a seed (the noise of hofa_loop_effects): xoshiro256** (Blackman and
// Vigna) seeded by SplitMix64, the same bits on every platform, and normals by the ziggurat of
// Marsaglia and Tsang (2000) over 256 layers: one 64-bit draw gives the layer (8 bits), the sign
// (1) and the abscissa (53), accepted at once 98.5% of the time; the wedges and the tail go
// through std::exp and std::log, and the layers are computed once by them, so the numbers are
// the same wherever the libm is the same.
class NormalSequence {
 public:
  NormalSequence() noexcept : NormalSequence(0) {}
  explicit NormalSequence(std::uint64_t seed) noexcept : layers_(&Layers::shared()) {
    for (std::uint64_t& word : state_) {  // SplitMix64
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      word = z ^ (z >> 31);
    }
  }
  double next() noexcept {
    double x = 0;
    while (!deviate(draw(), x)) {
    }
    return x;
  }
  // The deviate of the 64-bit draw `bits` into x; false where the ziggurat rejects it (draw again).
  bool deviate(std::uint64_t bits, double& x) noexcept {
    const int i = static_cast<int>(bits & 255);
    const double sign = (bits & 256) != 0 ? -1.0 : 1.0, u = static_cast<double>(bits >> 11) * 0x1.0p-53;
    x = u * layers_->x[i];
    if (u < layers_->inner[i]) return x = sign * x, true;  // within the layer's rectangle under the curve
    if (i == 0) {  // the tail beyond r: Marsaglia's exponential method
      double a = 0, b = 0;
      do {
        a = -std::log(1 - uniform()) / layers_->x[1];
        b = -std::log(1 - uniform());
      } while (2 * b < a * a);
      return x = sign * (layers_->x[1] + a), true;
    }
    const double y = layers_->f[i] + uniform() * (layers_->f[i + 1] - layers_->f[i]);  // the wedge
    if (y < std::exp(-0.5 * x * x)) return x = sign * x, true;
    return false;
  }
  double uniform() noexcept { return static_cast<double>(draw() >> 11) * 0x1.0p-53; }  // [0, 1) by 2^-53

 private:
  // Layer i >= 1 is the rectangle [0, x_i] x [f(x_i), f(x_(i+1))] under f(x) = exp(-x^2 / 2),
  // layer 0 the base [0, r] x [0, f(r)] with the tail beyond r = x_1; all of area v (r and v
  // for 256 layers, from Marsaglia and Tsang), x_0 = v / f(r), x_256 = 0; inner_i = x_(i+1) / x_i.
  struct Layers {
    double x[257], f[257], inner[256];
    Layers() noexcept {
      const double r = 3.6541528853610088, v = 4.92867323399e-3;
      x[0] = v / std::exp(-0.5 * r * r);
      x[1] = r;
      for (int i = 1; i < 255; ++i) x[i + 1] = std::sqrt(-2 * std::log(v / x[i] + std::exp(-0.5 * x[i] * x[i])));
      x[256] = 0;
      for (int i = 0; i <= 256; ++i) f[i] = std::exp(-0.5 * x[i] * x[i]);
      for (int i = 0; i < 256; ++i) inner[i] = x[i + 1] / x[i];
    }
    static const Layers& shared() noexcept {
      static const Layers layers;
      return layers;
    }
  };
  std::uint64_t draw() noexcept {  // xoshiro256**
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9, t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  template <int L>
  friend class NormalLanes;
  const Layers* layers_;
  std::uint64_t state_[4];
};

// L sequences side by side: lane l's numbers are those of NormalSequence(its seed). The draws and
// the ziggurat's rectangles (98.5% of the deviates) are computed in the lanes, a lane's rejected
// draw lane by lane through NormalSequence.
template <int L>
class NormalLanes {
 public:
  void seed(int l, std::uint64_t seed) noexcept {
    const NormalSequence one(seed);
    for (int word = 0; word < 4; ++word) state_[word][l] = one.state_[word];
  }
  template <class Real>
  void next(Real& deviates) noexcept {
    std::uint64_t bits[L];
    std::int64_t rejected[L], any_rejected = 0;  // (not bool: bool keeps GCC from vectorizing)
    for (int l = 0; l < L; ++l) {  // xoshiro256** in each lane
      std::uint64_t* s = &state_[0][0];
      const std::uint64_t s1 = s[L + l], t = s1 << 17;
      bits[l] = NormalSequence::rotl(s1 * 5, 7) * 9;
      s[2 * L + l] ^= s[l];
      s[3 * L + l] ^= s1;
      s[L + l] = s1 ^ s[2 * L + l];
      s[l] ^= s[3 * L + l];
      s[2 * L + l] ^= t;
      s[3 * L + l] = NormalSequence::rotl(s[3 * L + l], 45);
    }
    const double *abscissa = layers_->x, *inner = layers_->inner;
    double deviate[L];
    for (int l = 0; l < L; ++l) {  // the rectangles, in the lanes (64-bit indices: one gather)
      const std::uint64_t i = bits[l] & 255;
      const double u = static_cast<double>(static_cast<std::int64_t>(bits[l] >> 11)) * 0x1.0p-53;  // < 2^53: exact
      const double x = u * abscissa[i];
      rejected[l] = u < inner[i] ? 0 : 1;
      any_rejected |= rejected[l];
      deviate[l] = (bits[l] & 256) != 0 ? -x : x;
    }
    for (int l = 0; l < L; ++l) lane(deviates, l) = deviate[l];
    if (!any_rejected) return;
    for (int l = 0; l < L; ++l) {
      if (!rejected[l]) continue;
      NormalSequence one;
      for (int word = 0; word < 4; ++word) one.state_[word] = state_[word][l];
      double x = 0;
      if (!one.deviate(bits[l], x)) x = one.next();
      for (int word = 0; word < 4; ++word) state_[word][l] = one.state_[word];
      lane(deviates, l) = x;
    }
  }

 private:
  std::uint64_t state_[4][L] = {};
  const NormalSequence::Layers* layers_ = &NormalSequence::Layers::shared();
};

// hofa:embed end
}  // namespace detail
}  // namespace hofa
