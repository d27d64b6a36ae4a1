#pragma once
/// \file random.hpp
/// A seeded random number generator whose stream is the same on every platform and standard
/// library: xoshiro256** (Blackman & Vigna 2018) seeded through splitmix64, with uniform doubles
/// built from the top 53 bits. std::uniform_real_distribution is implementation-defined, so a
/// seed would not mean the same particles everywhere; this does.

#include "mrfluid/core/serialization.hpp"

#include <array>
#include <cstdint>

namespace mrfluid {

class Random {
 public:
  explicit Random(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& word : state_) word = splitmix64(x);
  }

  /// A generator with an explicit state (for tests against the published reference stream).
  static Random from_state(const std::array<std::uint64_t, 4>& state) noexcept {
    Random r(0);
    r.state_ = state;
    return r;
  }

  /// The next 64 random bits.
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), with 53 random bits.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

  /// splitmix64 (Steele, Lea & Flood 2014): advances x and returns the next output.
  static std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  void save(OutArchive& out) const { out.write(state_); }
  void load(InArchive& in) { in.read(state_); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> state_{};
};

}  // namespace mrfluid
