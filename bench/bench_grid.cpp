// Grid builder hot path: one waymo-top sweep (64 x 2650 rays, analytic dense street)
// through ground removal + measurement grid + Dempster fusion + SMGM, on one core;
// and each stage alone for the split. docs/PERFORMANCE.md records the figures.
#include <benchmark/benchmark.h>
#include <time.h>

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

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void barePass(const core::LabeledCloud& c, std::vector<std::uint32_t>& hits);

// The builder and the bare pass (below) alternating in one loop, each timed in thread
// CPU time, so the ratio builder / bare comes from the same moments of the VM.
void BM_BuilderVsBare(benchmark::State& st) {
  const core::LabeledCloud& c = sweep();
  grid::GridBuilder b(core::GridBuilderConfig{});
  std::vector<std::uint32_t> hits(core::GridSpec{}.cellCount());
  double x = 0, t_builder = 0, t_bare = 0;
  for (auto _ : st) {
    const double t0 = threadCpuSeconds();
    barePass(c, hits);
    benchmark::DoNotOptimize(hits.data());
    const double t1 = threadCpuSeconds();
    b.addSweep(c, {x, 0, 0});
    x += 1.0;
    benchmark::DoNotOptimize(b.eogm().occ.data());
    const double t2 = threadCpuSeconds();
    t_bare += t1 - t0;
    t_builder += t2 - t1;
  }
  const double n = static_cast<double>(st.iterations());
  st.counters["builder_ms"] = 1e3 * t_builder / n;
  st.counters["bare_ms"] = 1e3 * t_bare / n;
  st.counters["ratio"] = t_builder / t_bare;
}
BENCHMARK(BM_BuilderVsBare)->Unit(benchmark::kMillisecond);

// Floor: one pass over the points computing each one's grid cell (what any grid
// builder must at least do); the builder's figure is reported as a multiple of it.
void barePass(const core::LabeledCloud& c, std::vector<std::uint32_t>& hits) {
  const core::GridSpec s;
  const float inv = static_cast<float>(1.0 / s.resolution), h = 64.f;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float r = h - c.y[i] * inv, col = h + c.x[i] * inv;
    if (r >= 0.f && r < 128.f && col >= 0.f && col < 128.f && c.z[i] < 3.f)
      ++hits[static_cast<std::size_t>(r) * 128 + static_cast<std::size_t>(col)];
  }
}

void BM_BarePointPass(benchmark::State& st) {
  const core::LabeledCloud& c = sweep();
  std::vector<std::uint32_t> hits(core::GridSpec{}.cellCount());
  for (auto _ : st) {
    barePass(c, hits);
    benchmark::DoNotOptimize(hits.data());
  }
}
BENCHMARK(BM_BarePointPass)->Unit(benchmark::kMillisecond);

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
