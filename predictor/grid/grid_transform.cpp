#include "predictor/grid/grid_transform.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "predictor/grid/sweep_geometry.hpp"  // OGM_GRID_SIMD_CLONES

namespace ogm::grid {
namespace {

// Source cell of each output cell of one row (`cells` where the source lies outside the
// grid). Branch-free over __restrict arrays so GCC vectorises it (SSE2, two doubles per
// instruction); every value is the same double expression the per-cell code evaluated:
// x, px, py and the row/column coordinates in the same order. floor() is not needed:
// for v = hr - py / res, floor(v) >= 0 iff v >= 0 and floor(v) < rows iff v < rows
// (rows is an integer), and on [0, rows) truncation is floor.
OGM_GRID_SIMD_CLONES void sourceRow(std::int32_t* __restrict src, int cols, double res, double hc, double hr,
                                    double rows_d, double cols_d, double c, double sn, double tx, double ty, double inv,
                                    double y, std::int32_t cells) {
  for (int col = 0; col < cols; ++col) {
    const double x = (col + 0.5 - hc) * res;
    const double px = c * x - sn * y + tx, py = sn * x + c * y + ty;
    const double vr = hr - py * inv, vc = hc + px * inv;
    const bool ok = (vr >= 0.0) & (vr < rows_d) & (vc >= 0.0) & (vc < cols_d);
    const std::int32_t r = static_cast<std::int32_t>(ok ? vr : 0.0), cc = static_cast<std::int32_t>(ok ? vc : 0.0);
    src[col] = ok ? r * cols + cc : cells;
  }
}

}  // namespace

void shiftGrid(const core::EvidentialGrid& prev, const core::Pose2& prev_pose, const core::Pose2& cur_pose,
               core::EvidentialGrid& out) {
  if (&prev == &out) throw core::Error("grid::shiftGrid(...) : output aliases input");
  const core::GridSpec& s = prev.spec;
  const std::size_t cells = s.cellCount();
  out.spec = s;
  out.occ.resize(cells);
  out.free.resize(cells);
  // Current ego frame expressed in the previous one: p_prev = R p_cur + t.
  const core::Pose2 rel = prev_pose.between(cur_pose);
  const double c = std::cos(rel.yaw), sn = std::sin(rel.yaw), inv = 1.0 / s.resolution;
  const double hr = s.rows * 0.5, hc = s.cols * 0.5;
  // One row's source indices at a time; the gather reads (0, 0) for sources outside.
  std::vector<std::int32_t> src(static_cast<std::size_t>(s.cols));
  const float* po = prev.occ.data();
  const float* pf = prev.free.data();
  float* oo = out.occ.data();
  float* of = out.free.data();
  const auto n_cells = static_cast<std::int32_t>(cells);
  for (int r = 0; r < s.rows; ++r) {
    const double y = (hr - r - 0.5) * s.resolution;
    sourceRow(src.data(), s.cols, s.resolution, hc, hr, static_cast<double>(s.rows), static_cast<double>(s.cols), c, sn,
              rel.x, rel.y, inv, y, n_cells);
    const std::size_t row0 = s.index(r, 0);
    for (int col = 0; col < s.cols; ++col) {
      const std::int32_t j = src[static_cast<std::size_t>(col)];
      const bool in = j < n_cells;
      const std::size_t k = in ? static_cast<std::size_t>(j) : 0;
      oo[row0 + static_cast<std::size_t>(col)] = in ? po[k] : 0.f;
      of[row0 + static_cast<std::size_t>(col)] = in ? pf[k] : 0.f;
    }
  }
}

}  // namespace ogm::grid
