// xoshiro256** (D. Blackman, S. Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS
// 2021; reference code prng.di.unimi.it): 256-bit state, period 2^256 - 1, passes BigCrush. A few
// instructions per 64-bit draw (std::mt19937_64: a 2.5 KB state regenerated in blocks), which
// matters for the sensor noise drawn on every axis at every control sample. Satisfies
// UniformRandomBitGenerator. Seeded locally (never a global generator).
#pragma once

#include <cstdint>
#include <limits>
#include <random>

namespace scantwin::twin {

class Xoshiro256ss {
 public:
  using result_type = std::uint64_t;
  // The state is four draws of `seeder` (re-drawn in the astronomically unlikely all-zero case).
  explicit Xoshiro256ss(std::mt19937_64& seeder) {
    do {
      for (auto& w : s_) w = seeder();
    } while ((s_[0] | s_[1] | s_[2] | s_[3]) == 0);
  }
  // Explicit state (tests against the reference sequence); must not be all zero.
  Xoshiro256ss(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) : s_{a, b, c, d} {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type operator()() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace scantwin::twin
