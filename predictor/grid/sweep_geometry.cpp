#include "predictor/grid/sweep_geometry.hpp"

namespace ogm::grid {

void SweepGeometry::compute(const core::LabeledCloud& cloud, float sx, float sy) {
  const std::size_t n = cloud.size();
  valid.resize(n);
  range.resize(n);
  azimuth.resize(n);
  non_finite = 0;
  const float* xs = cloud.x.data();
  const float* ys = cloud.y.data();
  const float* zs = cloud.z.data();
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = std::isfinite(xs[i]) && std::isfinite(ys[i]) && std::isfinite(zs[i]);
    valid[i] = ok;
    non_finite += !ok;
    const float dx = ok ? xs[i] - sx : 0.f, dy = ok ? ys[i] - sy : 0.f;
    range[i] = std::sqrt(dx * dx + dy * dy);
    azimuth[i] = fastAzimuth(dy, dx);
  }
}

}  // namespace ogm::grid
