#pragma once
// Counter-based random numbers (SplitMix64 finaliser, Steele et al. 2014): a value is a
// pure function of (seed, keys), so results never depend on thread scheduling.
#include <cmath>
#include <cstdint>
#include <string_view>

namespace ogm::lidar {

inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline std::uint64_t hashKeys(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b)); }
inline std::uint64_t hashKeys(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return hashKeys(hashKeys(a, b), c); }
/// FNV-1a of a string (stable across platforms, unlike std::hash).
inline std::uint64_t hashString(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  return h;
}
/// Uniform in [0, 1) from a 64-bit hash (53 bits).
inline double toUnit(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

/// A small sequential generator over the same mixer, for deterministic procedural placement.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return mix64(state_++); }
  double uniform() { return toUnit(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_;
};

}  // namespace ogm::lidar
