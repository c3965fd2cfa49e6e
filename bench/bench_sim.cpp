// Cost of one 0.1 s simulation step (SUMO step + pulling every agent through subscriptions)
// on the densest bundled scenario, urban_grid (about 120 agents per frame, most of them
// pedestrians). One libsumo simulation per process, shared by the benchmarks.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "io/scenario_yaml.hpp"
#include "sim/simulation.hpp"

namespace {

ogm::sim::Simulation& sim() {
  static std::unique_ptr<ogm::sim::Simulation> s = [] {
    auto cfg = ogm::io::loadScenario(std::filesystem::path(OGM_SOURCE_DIR) / "scenarios" / "urban_grid.yaml");
    cfg.duration = 400.0;  // demand for the whole benchmark, so traffic does not drain
    auto p = std::make_unique<ogm::sim::Simulation>(cfg);
    p->stepUntil(cfg.begin + cfg.warmup);
    return p;
  }();
  return *s;
}

void setAgents(benchmark::State& st) { st.counters["agents"] = static_cast<double>(sim().state().agents.size()); }

/// What a frame costs the harness: step + state().
void BM_StepAndState(benchmark::State& st) {
  auto& s = sim();
  for (auto _ : st) {
    s.step();
    auto ws = s.state();
    benchmark::DoNotOptimize(ws.agents.data());
  }
  setAgents(st);
}
BENCHMARK(BM_StepAndState)->Iterations(200)->Unit(benchmark::kMillisecond);

/// SUMO's own step (with the subscriptions it updates).
void BM_StepOnly(benchmark::State& st) {
  auto& s = sim();
  for (auto _ : st) s.step();
  setAgents(st);
}
BENCHMARK(BM_StepOnly)->Iterations(200)->Unit(benchmark::kMillisecond);

/// Building the WorldState from the subscription results (no step).
void BM_StateOnly(benchmark::State& st) {
  auto& s = sim();
  for (auto _ : st) {
    auto ws = s.state();
    benchmark::DoNotOptimize(ws.agents.data());
  }
  setAgents(st);
}
BENCHMARK(BM_StateOnly)->Iterations(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
