#include "predictor/grid/dynamic_mask.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"

namespace ogm::grid {

bool isDynamic(core::AgentClass cls, double speed, const core::DynamicMaskConfig& cfg) {
  const bool vehicle = cls == core::AgentClass::kCar || cls == core::AgentClass::kOtherVehicle;
  return std::abs(speed) > (vehicle ? cfg.vehicle_speed : cfg.other_speed);
}

void rasterizeBox(const core::GridSpec& spec, double x, double y, double yaw, double length, double width,
                  std::vector<std::uint8_t>& mask) {
  if (mask.size() != spec.cellCount()) mask.assign(spec.cellCount(), 0);
  const double c = std::cos(yaw), s = std::sin(yaw), hl = 0.5 * length, hw = 0.5 * width;
  // Bounding rows/cols of the rotated box, then test cell centres.
  const double ex = std::abs(c) * hl + std::abs(s) * hw, ey = std::abs(s) * hl + std::abs(c) * hw;
  const double res = spec.resolution, hc = spec.cols * 0.5, hr = spec.rows * 0.5;
  const int c0 = std::max(0, static_cast<int>(std::floor(hc + (x - ex) / res)));
  const int c1 = std::min(spec.cols - 1, static_cast<int>(std::floor(hc + (x + ex) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor(hr - (y + ey) / res)));
  const int r1 = std::min(spec.rows - 1, static_cast<int>(std::floor(hr - (y - ey) / res)));
  for (int r = r0; r <= r1; ++r) {
    const double cy = (hr - r - 0.5) * res - y;
    for (int col = c0; col <= c1; ++col) {
      const double cx = (col + 0.5 - hc) * res - x;
      const double u = c * cx + s * cy, v = -s * cx + c * cy;  // box frame
      if (std::abs(u) <= hl && std::abs(v) <= hw) mask[spec.index(r, col)] = 1;
    }
  }
}

std::vector<std::uint8_t> dynamicMask(const core::GridSpec& spec, const core::Pose2& ego_pose,
                                      const std::vector<core::Agent>& agents, const core::DynamicMaskConfig& cfg) {
  std::vector<std::uint8_t> mask(spec.cellCount(), 0);
  for (const core::Agent& a : agents) {
    if (a.is_ego || !isDynamic(a.cls, a.speed, cfg)) continue;
    const Eigen::Vector2d p = ego_pose.inverseTransform({a.x, a.y});
    rasterizeBox(spec, p.x(), p.y(), core::wrapAngle(a.yaw - ego_pose.yaw), a.length + cfg.length_margin,
                 a.width + cfg.width_margin, mask);
  }
  return mask;
}

std::vector<core::AgentRecord> agentRecords(const core::GridSpec& spec, const core::Pose2& ego_pose,
                                            const std::vector<core::Agent>& agents,
                                            const core::DynamicMaskConfig& cfg) {
  std::vector<core::AgentRecord> out;
  const double hx = 0.5 * spec.extentX() + cfg.agents_margin, hy = 0.5 * spec.extentY() + cfg.agents_margin;
  for (const core::Agent& a : agents) {
    if (a.is_ego) continue;
    const Eigen::Vector2d p = ego_pose.inverseTransform({a.x, a.y});
    if (std::abs(p.x()) > hx || std::abs(p.y()) > hy) continue;
    core::AgentRecord r;
    r.id = a.instance;
    r.cls = a.cls;
    r.x = static_cast<float>(p.x());
    r.y = static_cast<float>(p.y());
    r.yaw = static_cast<float>(core::wrapAngle(a.yaw - ego_pose.yaw));
    r.length = static_cast<float>(a.length);
    r.width = static_cast<float>(a.width);
    r.speed = static_cast<float>(a.speed);
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const core::AgentRecord& a, const core::AgentRecord& b) { return a.id < b.id; });
  return out;
}

std::vector<std::uint8_t> dynamicMaskFromPoints(const core::GridSpec& spec, const core::LabeledCloud& cloud,
                                                const std::vector<std::uint8_t>& moving,
                                                const core::DynamicMaskConfig& cfg) {
  if (moving.size() != cloud.size()) {
    throw core::Error("grid::dynamicMaskFromPoints(...) : " + std::to_string(moving.size()) + " flags for " +
                      std::to_string(cloud.size()) + " points");
  }
  std::vector<std::uint8_t> hit(spec.cellCount(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!moving[i] || !std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i])) continue;
    if (auto c = spec.cell(cloud.x[i], cloud.y[i])) hit[spec.index(c->row, c->col)] = 1;
  }
  const int d = std::max(0, cfg.point_dilation);
  if (d == 0) return hit;
  std::vector<std::uint8_t> mask(spec.cellCount(), 0);
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c) {
      if (!hit[spec.index(r, c)]) continue;
      for (int rr = std::max(0, r - d); rr <= std::min(spec.rows - 1, r + d); ++rr)
        for (int cc = std::max(0, c - d); cc <= std::min(spec.cols - 1, c + d); ++cc) mask[spec.index(rr, cc)] = 1;
    }
  return mask;
}

}  // namespace ogm::grid
