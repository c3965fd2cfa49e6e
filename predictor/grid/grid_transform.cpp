#include "predictor/grid/grid_transform.hpp"

#include <cmath>

#include "core/error.hpp"

namespace ogm::grid {

void shiftGrid(const core::EvidentialGrid& prev, const core::Pose2& prev_pose, const core::Pose2& cur_pose,
               core::EvidentialGrid& out) {
  if (&prev == &out) throw core::Error("grid::shiftGrid(...) : output aliases input");
  const core::GridSpec& s = prev.spec;
  out.spec = s;
  out.occ.assign(s.cellCount(), 0.f);
  out.free.assign(s.cellCount(), 0.f);
  // Current ego frame expressed in the previous one: p_prev = R p_cur + t.
  const core::Pose2 rel = prev_pose.between(cur_pose);
  const double c = std::cos(rel.yaw), sn = std::sin(rel.yaw), inv = 1.0 / s.resolution;
  const double hr = s.rows * 0.5, hc = s.cols * 0.5;
  for (int r = 0; r < s.rows; ++r) {
    const double y = (hr - r - 0.5) * s.resolution;
    for (int col = 0; col < s.cols; ++col) {
      const double x = (col + 0.5 - hc) * s.resolution;
      const double px = c * x - sn * y + rel.x, py = sn * x + c * y + rel.y;
      const double fr = std::floor(hr - py * inv), fc = std::floor(hc + px * inv);
      if (!(fr >= 0.0 && fr < s.rows && fc >= 0.0 && fc < s.cols)) continue;
      const std::size_t src = s.index(static_cast<int>(fr), static_cast<int>(fc));
      const std::size_t dst = s.index(r, col);
      out.occ[dst] = prev.occ[src];
      out.free[dst] = prev.free[src];
    }
  }
}

}  // namespace ogm::grid
