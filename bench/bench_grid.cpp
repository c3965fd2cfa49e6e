// Grid builder hot path: one waymo-top sweep (64 x 2650 rays, analytic dense street)
// through ground removal + measurement grid + Dempster fusion + SMGM, on one core;
// and each stage alone for the split. docs/PERFORMANCE.md records the figures.
#include <benchmark/benchmark.h>

#include "predictor/grid/dempster.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "predictor/grid/grid_transform.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

namespace {

using namespace ogm;

const core::LabeledCloud& sweep() {
  static const core::LabeledCloud c = grid::syntheticSweep(grid::syntheticStreet());
  return c;
}

// The whole builder: temporal fusion on, the ego moving 1 m per sweep.
void BM_GridBuilderSweep(benchmark::State& st) {
  const core::LabeledCloud& c = sweep();
  grid::GridBuilder b(core::GridBuilderConfig{});
  double x = 0;
  for (auto _ : st) {
    b.addSweep(c, {x, 0, 0});
    x += 1.0;
    benchmark::DoNotOptimize(b.eogm().occ.data());
  }
  st.counters["points"] = static_cast<double>(c.size());
  st.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(c.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GridBuilderSweep)->Unit(benchmark::kMillisecond);

void BM_GroundRemoval(benchmark::State& st) {
  const core::LabeledCloud& c = sweep();
  auto remover = grid::makeGroundRemover(core::GroundRemovalConfig{});
  grid::SweepGeometry geo;
  geo.compute(c, 0, 0);
  std::vector<std::uint8_t> g;
  for (auto _ : st) {
    remover->classify(c, geo, g);
    benchmark::DoNotOptimize(g.data());
  }
}
BENCHMARK(BM_GroundRemoval)->Unit(benchmark::kMillisecond);

void BM_SweepGeometry(benchmark::State& st) {
  const core::LabeledCloud& c = sweep();
  grid::SweepGeometry geo;
  for (auto _ : st) {
    geo.compute(c, 0, 0);
    benchmark::DoNotOptimize(geo.azimuth.data());
  }
}
BENCHMARK(BM_SweepGeometry)->Unit(benchmark::kMillisecond);

void BM_ShiftAndFuse(benchmark::State& st) {
  grid::GridBuilder b(core::GridBuilderConfig{});
  b.addSweep(sweep(), {});
  const core::EvidentialGrid prev = b.eogm(), meas = b.measurement();
  core::EvidentialGrid shifted, post;
  for (auto _ : st) {
    grid::shiftGrid(prev, {0, 0, 0}, {1.0, 0.2, 0.05}, shifted);
    grid::fuseGrid(shifted, meas, 0.9f, post);
    benchmark::DoNotOptimize(post.occ.data());
  }
}
BENCHMARK(BM_ShiftAndFuse)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
