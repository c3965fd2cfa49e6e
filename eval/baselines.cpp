#include "eval/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <string>

#include "core/error.hpp"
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

}  // namespace ogm::eval
