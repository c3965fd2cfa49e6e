#pragma once
// The demand generator's random numbers: std::mt19937_64 (its output sequence is fixed by
// the C++ standard) with our own mappings to distributions, so the same seed gives the
// same demand with any standard library (std::*_distribution is implementation-defined).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace ogm::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Exponential with the given rate [1/unit] (inverse CDF).
  double exponential(double rate) { return -std::log1p(-uniform()) / rate; }
  /// Uniform index in [0, n), n > 0 (multiply-shift on the top 32 bits; bias < n / 2^32).
  std::size_t index(std::size_t n) {
    return static_cast<std::size_t>(((eng_() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

  /// A well-mixed seed for stream `stream` of a run seeded with `seed` (SplitMix64).
  static std::uint64_t derive(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::mt19937_64 eng_;
};

}  // namespace ogm::sim
