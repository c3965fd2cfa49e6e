#pragma once
// Per-point quantities every grid-builder stage needs, computed once per sweep:
// finiteness, horizontal range and azimuth from the sensor (2-D, ego frame).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/labeled_cloud.hpp"

namespace ogm::grid {

// The per-point kernels are compiled three times, for the x86-64 baseline (SSE2), for
// AVX2 and for x86-64-v4 (AVX-512), and the loader picks the widest one the CPU has
// (GCC target_clones, an ifunc). The same IEEE operations on 4, 8 or 16 lanes: no
// contraction into fused multiply-adds (-ffp-contract=off on ogm_grid, as x86-64-v4
// includes FMA) and no reassociation, so every clone gives bit-identical results.
// Define OGM_GRID_NO_SIMD_CLONES to build the baseline only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && \
    !defined(OGM_GRID_NO_SIMD_CLONES)
#define OGM_GRID_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define OGM_GRID_SIMD_CLONES
#endif

inline constexpr float kTwoPi = 6.28318530717958647692f;

/// atan2 in [0, 2 pi) with a 7th-order odd polynomial for atan on [0, 1], a few times
/// faster than std::atan2. Max error 2.03e-4 rad (0.012 deg, at the diagonals; measured in
/// tests/grid/test_sweep_geometry.cpp): 1/20 of the default 0.25 deg ray bin
/// (azimuth_bins = 1440) and 1/85 of ground removal's 1 deg sectors.
inline float fastAzimuth(float y, float x) {
  // Branch-free: every arithmetic operation runs unconditionally and `?:` only selects
  // between finished values, so GCC if-converts and vectorises the per-point loop.
  // max/min stand for the selects on `ay > ax` (equal values when they tie).
  const float ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  const float a = mn / (mx > 0.f ? mx : 1.f);
  const float s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  const float r_steep = 1.57079632679489662f - r;
  r = steep ? r_steep : r;
  const float r_left = 3.14159265358979324f - r;
  r = x < 0.f ? r_left : r;
  const float r_low = kTwoPi - r;
  r = y < 0.f ? r_low : r;
  return r >= kTwoPi ? 0.f : r;
}

struct SweepGeometry {
  std::vector<std::uint8_t> valid;  ///< 1 = all of x, y, z finite
  std::vector<float> range;         ///< horizontal distance from the sensor [m]
  std::vector<float> azimuth;       ///< [0, 2 pi) counter-clockwise from the ego's x axis [rad]
  std::size_t non_finite = 0;       ///< points skipped for NaN / infinite coordinates

  /// Fill for `cloud`, rays starting at the sensor position (sx, sy) in the ego frame.
  void compute(const core::LabeledCloud& cloud, float sx, float sy);
};

}  // namespace ogm::grid
