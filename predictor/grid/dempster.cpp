#include "predictor/grid/dempster.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace ogm::grid {

Mass age(Mass prior, float alpha) {
  return {std::min(alpha * prior.occ, 1.f - prior.free), std::min(alpha * prior.free, 1.f - prior.occ)};
}

Mass combine(Mass a, Mass b, float* conflict) {
  const float au = a.unknown(), bu = b.unknown();
  const float k = a.free * b.occ + a.occ * b.free;
  if (conflict) *conflict = k;
  const float norm = 1.f - k;
  if (norm <= 1e-6f) return b;  // total conflict: no Dempster combination; trust the new evidence
  const float inv = 1.f / norm;
  Mass m{(a.occ * bu + au * b.occ + a.occ * b.occ) * inv, (a.free * bu + au * b.free + a.free * b.free) * inv};
  // Guard rounding: masses stay in [0, 1] with occ + free <= 1.
  m.occ = std::clamp(m.occ, 0.f, 1.f);
  m.free = std::clamp(m.free, 0.f, 1.f - m.occ);
  return m;
}

void fuseGrid(const core::EvidentialGrid& prior, const core::EvidentialGrid& meas, float alpha,
              core::EvidentialGrid& post, std::vector<float>* conflict) {
  if (prior.spec != meas.spec || prior.occ.size() != meas.occ.size()) {
    throw core::Error("grid::fuseGrid(...) : prior grid " + prior.spec.str() + " and measurement grid " +
                      meas.spec.str() + " differ");
  }
  const std::size_t n = meas.occ.size();
  post.spec = meas.spec;
  post.occ.resize(n);
  post.free.resize(n);
  if (conflict) conflict->assign(n, 0.f);
  for (std::size_t i = 0; i < n; ++i) {
    float k = 0.f;
    const Mass m = combine(age({prior.occ[i], prior.free[i]}, alpha), {meas.occ[i], meas.free[i]}, &k);
    post.occ[i] = m.occ;
    post.free[i] = m.free;
    if (conflict) (*conflict)[i] = k;
  }
}

}  // namespace ogm::grid
