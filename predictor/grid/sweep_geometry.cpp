#include "predictor/grid/sweep_geometry.hpp"

#include <algorithm>

namespace ogm::grid {
namespace {

// One block of points; returns its non-finite count. Every operation is unconditional
// and `?:` only selects between finished values, and the arrays are __restrict
// parameters (distinct vectors), so GCC vectorises the loop (SSE2, AVX2 or AVX-512:
// 4, 8 or 16 points per instruction, OGM_GRID_SIMD_CLONES); -fno-trapping-math (CMakeLists.txt) lets it evaluate the
// arithmetic of non-finite lanes, whose results are then discarded.
OGM_GRID_SIMD_CLONES std::uint32_t geometryBlock(const float* __restrict xs, const float* __restrict ys,
                                                 const float* __restrict zs, std::uint8_t* __restrict vd,
                                                 float* __restrict rg, float* __restrict az, std::uint32_t n, float sx,
                                                 float sy) {
  std::uint32_t bad = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    // Finite iff |v| <= FLT_MAX (NaN compares false).
    const float lim = 3.402823466e38f;
    const bool ok = (std::fabs(xs[i]) <= lim) & (std::fabs(ys[i]) <= lim) & (std::fabs(zs[i]) <= lim);
    vd[i] = ok;
    bad += 1u - static_cast<std::uint32_t>(ok);
    // A non-finite point gets range 0 and azimuth 0 (what (0, 0) gives): its lanes
    // compute garbage that the final selects drop.
    const float dx = xs[i] - sx, dy = ys[i] - sy;
    const float r = std::sqrt(dx * dx + dy * dy), a = fastAzimuth(dy, dx);
    rg[i] = ok ? r : 0.f;
    az[i] = ok ? a : 0.f;
  }
  return bad;
}

}  // namespace

void SweepGeometry::compute(const core::LabeledCloud& cloud, float sx, float sy) {
  const std::size_t n = cloud.size();
  valid.resize(n);
  range.resize(n);
  azimuth.resize(n);
  // Blocks of 2^20 points keep the count's 32-bit lanes from overflowing.
  constexpr std::size_t kBlock = std::size_t{1} << 20;
  std::size_t bad = 0;
  for (std::size_t i0 = 0; i0 < n; i0 += kBlock) {
    const auto m = static_cast<std::uint32_t>(std::min(kBlock, n - i0));
    bad += geometryBlock(cloud.x.data() + i0, cloud.y.data() + i0, cloud.z.data() + i0, valid.data() + i0,
                         range.data() + i0, azimuth.data() + i0, m, sx, sy);
  }
  non_finite = bad;
}

}  // namespace ogm::grid
