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
  // The same arithmetic as age() + combine(), written out so the loop vectorises.
  const float* po = prior.occ.data();
  const float* pf = prior.free.data();
  const float* zo = meas.occ.data();
  const float* zf = meas.free.data();
  float* oo = post.occ.data();
  float* of = post.free.data();
  float* kk = conflict ? conflict->data() : nullptr;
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
    if (kk) kk[i] = k;
  }
}

}  // namespace ogm::grid
