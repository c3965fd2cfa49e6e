#include "eval/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "eval/metrics.hpp"

namespace ogm::eval {

namespace {
void check(const char* who, const float* observed, int observed_frames, int rows, int cols, int steps, int min_obs) {
  if (!observed || observed_frames < min_obs || rows < 1 || cols < 1 || steps < 1)
    throw core::Error(std::string(who) + ": need >= " + std::to_string(min_obs) +
                      " observed frames and positive sizes, got " + std::to_string(observed_frames) + " frames of " +
                      std::to_string(rows) + "x" + std::to_string(cols) + ", " + std::to_string(steps) + " steps");
}
}  // namespace

std::vector<float> persistenceBaseline(const float* observed, int observed_frames, int rows, int cols, int steps) {
  check("persistenceBaseline", observed, observed_frames, rows, cols, steps, 1);
  const std::size_t frame = 2 * static_cast<std::size_t>(rows) * cols;
  const float* last = observed + (observed_frames - 1) * frame;
  std::vector<float> out(frame * steps);
  for (int k = 0; k < steps; ++k) std::copy(last, last + frame, out.begin() + static_cast<std::ptrdiff_t>(k * frame));
  return out;
}

std::vector<float> constantVelocityBaseline(const float* observed, int observed_frames, int rows, int cols, int steps,
                                            const core::OpticalFlowConfig& fc) {
  check("constantVelocityBaseline", observed, observed_frames, rows, cols, steps, 2);
  const std::size_t cells = static_cast<std::size_t>(rows) * cols, frame = 2 * cells;
  const float* prev = observed + (observed_frames - 2) * frame;
  const float* last = observed + (observed_frames - 1) * frame;
  // p(O) of the last two observed frames as 8-bit images.
  auto pImage = [&](const float* eogm) {
    std::vector<float> p(cells);
    pignistic(eogm, cells, p.data());
    cv::Mat m(rows, cols, CV_8U);
    for (std::size_t i = 0; i < cells; ++i)
      m.data[i] = static_cast<std::uint8_t>(std::clamp(p[i], 0.f, 1.f) * 255.f + 0.5f);
    return m;
  };
  const cv::Mat p_prev = pImage(prev), p_last = pImage(last);
  // Backward flow b: p_last(x) ~ p_prev(x + b(x)); at constant velocity frame t+1 at x is
  // frame t at x + b(x).
  // Pyramid levels limited so the coarsest level keeps >= 16 cells a side: on small
  // grids deeper levels smear one object's motion over the whole (static) grid.
  int levels = std::max(1, fc.levels);
  for (double side = std::min(rows, cols) * std::pow(fc.pyr_scale, levels - 1); levels > 1 && side < 16.0;
       side /= fc.pyr_scale)
    --levels;
  cv::Mat flow;
  cv::calcOpticalFlowFarneback(p_last, p_prev, flow, fc.pyr_scale, levels, fc.winsize, fc.iterations, fc.poly_n,
                               fc.poly_sigma, 0);
  cv::Mat map_x(rows, cols, CV_32F), map_y(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const auto& f = flow.at<cv::Vec2f>(r, c);
      map_x.at<float>(r, c) = static_cast<float>(c) + f[0];
      map_y.at<float>(r, c) = static_cast<float>(r) + f[1];
    }
  std::vector<float> out(frame * steps);
  cv::Mat occ(rows, cols, CV_32F), fre(rows, cols, CV_32F);
  std::copy(last, last + cells, occ.ptr<float>());
  std::copy(last + cells, last + frame, fre.ptr<float>());
  for (int k = 0; k < steps; ++k) {
    cv::Mat o2, f2;
    cv::remap(occ, o2, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    cv::remap(fre, f2, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    occ = o2;
    fre = f2;
    float* dst = out.data() + k * frame;
    std::copy(occ.ptr<float>(), occ.ptr<float>() + cells, dst);
    std::copy(fre.ptr<float>(), fre.ptr<float>() + cells, dst + cells);
  }
  return out;
}

namespace {

/// Bilinear sample of both mass planes of `eogm` at metric ego-frame point p; taps
/// outside the grid count as unknown (0, 0), so m(O) + m(E) <= 1 holds.
void sampleMasses(const float* eogm, const core::GridSpec& g, const Eigen::Vector2d& p, float& mo, float& me) {
  const std::size_t cells = g.cellCount();
  // fractional cell coordinates of the point (cell centres at integers)
  const double fc = p.x() / g.resolution + g.cols / 2.0 - 0.5, fr = g.rows / 2.0 - p.y() / g.resolution - 0.5;
  const double c0 = std::floor(fc), r0 = std::floor(fr);
  const double wc = fc - c0, wr = fr - r0;
  mo = me = 0.0f;
  for (int dr = 0; dr <= 1; ++dr)
    for (int dc = 0; dc <= 1; ++dc) {
      const int r = static_cast<int>(r0) + dr, c = static_cast<int>(c0) + dc;
      if (r < 0 || c < 0 || r >= g.rows || c >= g.cols) continue;
      const double w = (dr ? wr : 1 - wr) * (dc ? wc : 1 - wc);
      const std::size_t i =
          static_cast<std::size_t>(r) * static_cast<std::size_t>(g.cols) + static_cast<std::size_t>(c);
      mo += static_cast<float>(w * eogm[i]);
      me += static_cast<float>(w * eogm[cells + i]);
    }
}

Eigen::Vector2d cellCentre(const core::GridSpec& g, int r, int c) {
  return {(c - g.cols / 2.0 + 0.5) * g.resolution, (g.rows / 2.0 - r - 0.5) * g.resolution};
}

void checkPoses(const char* who, const double* poses, int n) {
  if (!poses) throw core::Error(std::string(who) + ": no ego poses");
  for (int i = 0; i < 3 * n; ++i)
    if (!std::isfinite(poses[i]))
      throw core::Error(std::string(who) + ": ego pose of frame " + std::to_string(i / 3) + " is not finite");
}

core::Pose2 poseAt(const double* poses, int i) { return {poses[3 * i], poses[3 * i + 1], poses[3 * i + 2]}; }

/// A box of an agent row (centre, yaw, half extents grown by the margin), with its
/// rotation and bounding radius precomputed: the oracle tests every cell against every box.
struct Box {
  std::uint32_t id;
  core::Pose2 pose;  // box frame in the ego frame
  double hl, hw;
  double c = 1, s = 0, r2 = 0;
  void prepare() {
    c = std::cos(pose.yaw);
    s = std::sin(pose.yaw);
    r2 = hl * hl + hw * hw;
  }
  /// The point q (ego frame) in the box frame.
  Eigen::Vector2d local(const Eigen::Vector2d& q) const {
    const double dx = q.x() - pose.x, dy = q.y() - pose.y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  /// The box-frame point l in the ego frame.
  Eigen::Vector2d world(const Eigen::Vector2d& l) const {
    return {pose.x + c * l.x() - s * l.y(), pose.y + s * l.x() + c * l.y()};
  }
  bool contains(const Eigen::Vector2d& q) const {
    const double dx = q.x() - pose.x, dy = q.y() - pose.y;
    if (dx * dx + dy * dy > r2) return false;
    const Eigen::Vector2d l = local(q);
    return std::abs(l.x()) <= hl && std::abs(l.y()) <= hw;
  }
};

std::vector<Box> boxesOf(const OracleInput& t, int frame, float margin) {
  std::vector<Box> out;
  const int M = t.max_agents;
  for (int a = 0; a < M; ++a) {
    const std::size_t k = static_cast<std::size_t>(frame) * static_cast<std::size_t>(M) + static_cast<std::size_t>(a);
    if (!t.agents_valid[k]) continue;
    const float* row = t.agents + k * 8;
    if (!std::isfinite(row[2]) || !std::isfinite(row[3]) || !std::isfinite(row[4])) continue;
    out.push_back(
        {static_cast<std::uint32_t>(row[0]), {row[2], row[3], row[4]}, 0.5 * row[5] + margin, 0.5 * row[6] + margin});
    out.back().prepare();
  }
  return out;
}

}  // namespace

std::vector<float> egoMotionPersistenceBaseline(const float* observed, const double* ego_pose, int obs,
                                                const core::GridSpec& g, int steps) {
  check("egoMotionPersistenceBaseline", observed, obs, g.rows, g.cols, steps, 2);
  checkPoses("egoMotionPersistenceBaseline", ego_pose, obs);
  const std::size_t cells = g.cellCount(), frame = 2 * cells;
  const float* last = observed + static_cast<std::size_t>(obs - 1) * frame;
  const core::Pose2 p_last = poseAt(ego_pose, obs - 1);
  const core::Pose2 step = poseAt(ego_pose, obs - 2).between(p_last);  // one step, in the frame of its start
  std::vector<float> out(frame * static_cast<std::size_t>(steps));
  core::Pose2 rel;  // future frame k in the last observed frame: step^k
  for (int k = 0; k < steps; ++k) {
    rel = rel.compose(step);
    float* dst = out.data() + static_cast<std::size_t>(k) * frame;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i =
            static_cast<std::size_t>(r) * static_cast<std::size_t>(g.cols) + static_cast<std::size_t>(c);
        sampleMasses(last, g, rel.transform(cellCentre(g, r, c)), dst[i], dst[cells + i]);
      }
  }
  return out;
}

std::vector<float> oracleMotionBaseline(const float* observed, int obs, const OracleInput& t, const core::GridSpec& g,
                                        int steps, float margin) {
  check("oracleMotionBaseline", observed, obs, g.rows, g.cols, steps, 1);
  checkPoses("oracleMotionBaseline", t.ego_pose, obs + steps);
  if (t.max_agents > 0 && (!t.agents || !t.agents_valid))
    throw core::Error("oracleMotionBaseline: " + std::to_string(t.max_agents) + " agent rows but no agent data");
  const std::size_t cells = g.cellCount(), frame = 2 * cells;
  const float* last = observed + static_cast<std::size_t>(obs - 1) * frame;
  const core::Pose2 p_last = poseAt(t.ego_pose, obs - 1);
  const std::vector<Box> before = t.max_agents > 0 ? boxesOf(t, obs - 1, margin) : std::vector<Box>{};
  std::vector<float> out(frame * static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    const core::Pose2 rel = p_last.between(poseAt(t.ego_pose, obs + k));
    // agents seen in the last observed frame and in this one: (box now, box then)
    std::vector<std::pair<Box, Box>> moved;
    if (t.max_agents > 0)
      for (const Box& now : boxesOf(t, obs + k, margin))
        for (const Box& then : before)
          if (then.id == now.id) moved.emplace_back(now, then);
    float* dst = out.data() + static_cast<std::size_t>(k) * frame;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i =
            static_cast<std::size_t>(r) * static_cast<std::size_t>(g.cols) + static_cast<std::size_t>(c);
        const Eigen::Vector2d q = cellCentre(g, r, c);
        const auto hit = std::find_if(moved.begin(), moved.end(), [&](const auto& m) { return m.first.contains(q); });
        if (hit != moved.end()) {  // inside an agent's box now: where that point of the box was
          sampleMasses(last, g, hit->second.world(hit->first.local(q)), dst[i], dst[cells + i]);
          continue;
        }
        const Eigen::Vector2d p = rel.transform(q);
        if (std::any_of(before.begin(), before.end(), [&](const Box& b) { return b.contains(p); })) {
          dst[i] = dst[cells + i] = 0.0f;  // an agent was there and has gone: unseen
          continue;
        }
        sampleMasses(last, g, p, dst[i], dst[cells + i]);
      }
  }
  return out;
}

}  // namespace ogm::eval
