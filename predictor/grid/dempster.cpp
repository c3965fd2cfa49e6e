#include "predictor/grid/dempster.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "predictor/grid/sweep_geometry.hpp"  // OGM_GRID_SIMD_CLONES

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

namespace {

// The same arithmetic as age() + combine() per cell, over __restrict arrays with only
// selects of finished values, so GCC vectorises it (SSE2). `kk` (conflict) only when
// kKeep.
template <bool kKeep>
OGM_GRID_SIMD_CLONES void fuseKernel(const float* __restrict po, const float* __restrict pf, const float* __restrict zo,
                                     const float* __restrict zf, float* __restrict oo, float* __restrict of,
                                     float* __restrict kk, std::size_t n, float alpha) {
  for (std::size_t i = 0; i < n; ++i) {
    const float ao = std::min(alpha * po[i], 1.f - pf[i]), af = std::min(alpha * pf[i], 1.f - po[i]);
    const float au = 1.f - ao - af, bu = 1.f - zo[i] - zf[i];
    const float k = af * zo[i] + ao * zf[i];
    const float norm = 1.f - k;
    const bool total = norm <= 1e-6f;
    const float inv = 1.f / (total ? 1.f : norm);
    float mo = (ao * bu + au * zo[i] + ao * zo[i]) * inv, mf = (af * bu + au * zf[i] + af * zf[i]) * inv;
    mo = std::clamp(mo, 0.f, 1.f);
    mf = std::clamp(mf, 0.f, 1.f - mo);
    oo[i] = total ? zo[i] : mo;
    of[i] = total ? zf[i] : mf;
    if constexpr (kKeep) kk[i] = k;
  }
}

}  // namespace

void fuseGrid(const core::EvidentialGrid& prior, const core::EvidentialGrid& meas, float alpha,
              core::EvidentialGrid& post, std::vector<float>* conflict) {
  if (prior.spec != meas.spec || prior.occ.size() != meas.occ.size()) {
    throw core::Error("grid::fuseGrid(...) : prior grid " + prior.spec.str() + " and measurement grid " +
                      meas.spec.str() + " differ");
  }
  const std::size_t n = meas.occ.size();
  post.spec = meas.spec;
  if (&post == &prior || &post == &meas) {  // in place: the kernel needs distinct arrays
    core::EvidentialGrid tmp;
    fuseGrid(prior, meas, alpha, tmp, conflict);
    post = std::move(tmp);
    return;
  }
  post.occ.resize(n);
  post.free.resize(n);
  if (conflict) {
    conflict->resize(n);
    fuseKernel<true>(prior.occ.data(), prior.free.data(), meas.occ.data(), meas.free.data(), post.occ.data(),
                     post.free.data(), conflict->data(), n, alpha);
  } else {
    fuseKernel<false>(prior.occ.data(), prior.free.data(), meas.occ.data(), meas.free.data(), post.occ.data(),
                      post.free.data(), nullptr, n, alpha);
  }
}

}  // namespace ogm::grid
