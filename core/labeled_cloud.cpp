#include "core/labeled_cloud.hpp"

namespace ogm::core {

void LabeledCloud::clear() {
  for (auto* v : {&x, &y, &z, &intensity, &range, &time_offset}) v->clear();
  label.clear();
  ring.clear();
  column.clear();
  instance.clear();
}

void LabeledCloud::reserve(std::size_t n) {
  for (auto* v : {&x, &y, &z, &intensity, &range, &time_offset}) v->reserve(n);
  label.reserve(n);
  ring.reserve(n);
  column.reserve(n);
  instance.reserve(n);
}

void LabeledCloud::push_back(const LabeledPoint& p) {
  x.push_back(p.x);
  y.push_back(p.y);
  z.push_back(p.z);
  intensity.push_back(p.intensity);
  range.push_back(p.range);
  time_offset.push_back(p.time_offset);
  label.push_back(p.label);
  ring.push_back(p.ring);
  column.push_back(p.column);
  instance.push_back(p.instance);
}

LabeledPoint LabeledCloud::at(std::size_t i) const {
  return {x[i], y[i], z[i], intensity[i], label[i], instance[i], ring[i], column[i], range[i], time_offset[i]};
}

}  // namespace ogm::core
