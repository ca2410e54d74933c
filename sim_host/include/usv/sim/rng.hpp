#pragma once
// Deterministic random numbers for the simulator. std::normal_distribution is not
// specified bit-for-bit across standard libraries, so the same seed could give a different
// run on another toolchain: this file fixes the algorithms (SplitMix64 for seeding,
// xoshiro256** for the stream, Box-Muller for normals), so a seed means one run everywhere.
#include <cmath>
#include <cstdint>

namespace usv::sim {

class Rng {
 public:
  // Seeds an independent stream: (seed, stream) pairs give unrelated sequences, so adding
  // noise to one sensor never changes the noise of another. O(1), cannot fail.
  Rng(std::uint64_t seed, std::uint64_t stream) noexcept {
    std::uint64_t z = seed ^ (0x9E3779B97F4A7C15ull * (stream + 1u));
    for (auto& s : s_) s = splitmix(z);
  }

  // Uniform in [0, 1) with 53 random bits. O(1).
  [[nodiscard]] double uniform() noexcept {
    return static_cast<double>(next() >> 11u) * (1.0 / 9007199254740992.0);
  }

  // Standard normal (Box-Muller, both values used). O(1).
  [[nodiscard]] double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double mag = std::sqrt(-2.0 * std::log(u1));
    constexpr double kTwoPi = 6.283185307179586476925;
    spare_ = mag * std::sin(kTwoPi * u2);
    has_spare_ = true;
    return mag * std::cos(kTwoPi * u2);
  }

 private:
  static std::uint64_t splitmix(std::uint64_t& z) noexcept {
    z += 0x9E3779B97F4A7C15ull;
    std::uint64_t x = z;
    x = (x ^ (x >> 30u)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27u)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31u);
  }
  static std::uint64_t rotl(std::uint64_t x, unsigned k) noexcept {
    return (x << k) | (x >> (64u - k));
  }
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5u, 7u) * 9u;
    const std::uint64_t t = s_[1] << 17u;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45u);
    return result;
  }

  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace usv::sim
