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
  std::uint8_t* vd = valid.data();
  float* rg = range.data();
  float* az = azimuth.data();
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Finite iff |v| <= FLT_MAX (NaN compares false), written so the loop vectorises.
    const float lim = 3.402823466e38f;
    const bool ok = (std::fabs(xs[i]) <= lim) & (std::fabs(ys[i]) <= lim) & (std::fabs(zs[i]) <= lim);
    vd[i] = ok;
    bad += !ok;
    const float dx = ok ? xs[i] - sx : 0.f, dy = ok ? ys[i] - sy : 0.f;
    rg[i] = std::sqrt(dx * dx + dy * dy);
    az[i] = fastAzimuth(dy, dx);
  }
  non_finite = bad;
}

}  // namespace ogm::grid
