// splitmix64 (Steele, Lea and Flood 2014, as in Vigna's reference code): doe's one pseudo-random
// generator. Unlike <random>'s distributions, its outputs are the same with every standard library,
// so seeded datasets are byte-identical everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/error.h"

namespace doe {

// The increment of splitmix64's state (the golden ratio in 64-bit fixed point).
inline constexpr uint64_t kSplitMix64Gamma = 0x9E3779B97F4A7C15ULL;

// splitmix64's finaliser: a bijective 64-bit mix with good avalanche.
constexpr uint64_t Mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A hash of one 64-bit value: the first number a SplitMix64 seeded with `x` draws.
constexpr uint64_t Hash64(uint64_t x) { return Mix64(x + kSplitMix64Gamma); }

// The generator and the samplers doe's users need.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(uint64_t seed) : state_(seed) {}

  // The next 64 random bits.
  constexpr uint64_t Next() { return Mix64(state_ += kSplitMix64Gamma); }
  // Uniform in [0, 1) (53 bits).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // Uniform in (0, 1).
  double OpenUniform() { return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi] (inclusive).
  int Int(int lo, int hi) {
    DOE_CHECK(hi >= lo, "SplitMix64::Int needs lo <= hi");
    const uint64_t span = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo) + 1;
    return static_cast<int>(lo + static_cast<int64_t>(Next() % span));
  }
  // True with probability p.
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller, one of the pair).
  double Normal() {
    const double r = std::sqrt(-2.0 * std::log(OpenUniform()));
    return r * std::cos(2.0 * std::numbers::pi * Uniform());
  }
  // Poisson by multiplying uniforms (Knuth); fine for small rates.
  int Poisson(double rate) {
    if (rate <= 0) return 0;
    const double limit = std::exp(-rate);
    int k = 0;
    for (double p = OpenUniform(); p > limit; p *= OpenUniform()) ++k;
    return k;
  }

 private:
  uint64_t state_;
};

}  // namespace doe
