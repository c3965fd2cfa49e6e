// Evaluation hot paths: metrics per sample (IS's distance transforms vs brute force),
// the constant-velocity baseline, and OSMesa renders at 1024 x 1024.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "eval/baselines.hpp"
#include "eval/metrics.hpp"
#include "eval/render.hpp"

namespace {
constexpr int kN = 128;
constexpr std::size_t kCells = kN * kN, kFrame = 2 * kCells;

// A plausible eOGM sequence: free road band, unknown beyond, occupied walls and moving boxes.
std::vector<float> sequence(int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> s(static_cast<std::size_t>(frames) * kFrame, 0.f);
  for (int t = 0; t < frames; ++t) {
    float* occ = s.data() + t * kFrame;
    float* fre = occ + kCells;
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * kN + c;
        const bool wall = r == 40 || r == 88 || (u(rng) < 0.01f);
        const bool car =
            (r >= 60 && r < 66 && ((c + 2 * t) % 40) < 13) || (r >= 70 && r < 76 && ((c - t) % 50 + 50) % 50 < 13);
        if (wall || car) {
          occ[i] = 0.9f + 0.1f * u(rng);
        } else if (r > 40 && r < 88) {
          fre[i] = 0.8f + 0.15f * u(rng);
        }
      }
  }
  return s;
}
}  // namespace

static void BM_ImageSimilarityFrame(benchmark::State& st) {
  const auto a = sequence(2, 1);
  std::vector<float> pg(kCells), pp(kCells);
  ogm::eval::pignistic(a.data(), kCells, pg.data());
  ogm::eval::pignistic(a.data() + kFrame, kCells, pp.data());
  for (auto _ : st) benchmark::DoNotOptimize(ogm::eval::imageSimilarity(pg.data(), pp.data(), kN, kN).total);
}
BENCHMARK(BM_ImageSimilarityFrame)->Unit(benchmark::kMicrosecond);

// Brute force, the reference: O((H W)^2), one frame.
static void BM_ImageSimilarityBruteForceFrame(benchmark::State& st) {
  const auto a = sequence(2, 1);
  std::vector<float> pg(kCells), pp(kCells);
  ogm::eval::pignistic(a.data(), kCells, pg.data());
  ogm::eval::pignistic(a.data() + kFrame, kCells, pp.data());
  for (auto _ : st) benchmark::DoNotOptimize(ogm::eval::imageSimilarityBruteForce(pg.data(), pp.data(), kN, kN).total);
}
BENCHMARK(BM_ImageSimilarityBruteForceFrame)->Unit(benchmark::kMillisecond)->Iterations(1);

// All metrics of one 15-frame sample (MSE, IS, dynamic MSE, persistence with 20 agents).
static void BM_MetricsSample(benchmark::State& st) {
  const auto gt = sequence(15, 2), pred = sequence(15, 3);
  std::vector<std::uint8_t> mask(15 * kCells, 0);
  for (std::size_t i = 0; i < mask.size(); i += 7) mask[i] = 1;
  std::vector<float> agents(15 * 20 * 8, 0.f);
  for (int k = 0; k < 15 * 20; ++k) {
    float* a = agents.data() + k * 8;
    a[1] = static_cast<float>(k % 4);
    a[2] = -15.f + 1.5f * static_cast<float>(k % 20);
    a[3] = -2.f;
    a[5] = 4.f;
    a[6] = 2.f;
    a[7] = 5.f;
  }
  ogm::core::GridSpec spec;
  ogm::eval::MetricsAccumulator acc(spec, 15);
  ogm::eval::SampleView v;
  v.gt_eogm = gt.data();
  v.pred_eogm = pred.data();
  v.dynamic_mask = mask.data();
  v.agents = agents.data();
  v.max_agents = 20;
  for (auto _ : st) acc.add(v);
  st.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MetricsSample)->Unit(benchmark::kMillisecond);
// The same on 2 threads (one accumulator each, merged), as evaluate runs it.
BENCHMARK(BM_MetricsSample)->Unit(benchmark::kMillisecond)->Threads(2)->UseRealTime();

static void BM_ConstantVelocitySample(benchmark::State& st) {
  const auto obs = sequence(5, 4);
  for (auto _ : st) benchmark::DoNotOptimize(ogm::eval::constantVelocityBaseline(obs.data(), 5, kN, kN, 15));
}
BENCHMARK(BM_ConstantVelocitySample)->Unit(benchmark::kMillisecond);

static void BM_RenderEogm1024(benchmark::State& st) {
  ogm::eval::Renderer r;
  const auto s = sequence(1, 5);
  for (auto _ : st) benchmark::DoNotOptimize(r.eogm(s.data(), s.data() + kCells, kN, kN, 8).rgba.data());
}
BENCHMARK(BM_RenderEogm1024)->Unit(benchmark::kMillisecond);

// 3-D view at 1024 x 1024: a 170k-point cloud, 40 agents, the grid on the ground.
static void BM_RenderScene1024(benchmark::State& st) {
  ogm::eval::Renderer r;
  const auto s = sequence(1, 6);
  ogm::core::EvidentialGrid g;
  g.spec = ogm::core::GridSpec{};
  g.occ.assign(s.begin(), s.begin() + kCells);
  g.free.assign(s.begin() + kCells, s.end());
  ogm::core::LabeledCloud cloud;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int i = 0; i < 170000; ++i) {
    ogm::core::LabeledPoint p;
    const float a = 3.14159f * u(rng), d = 3.f + 40.f * std::abs(u(rng));
    p.x = d * std::cos(a);
    p.y = d * std::sin(a);
    p.z = std::abs(u(rng)) * 2.f;
    p.label = static_cast<std::uint16_t>(i % 24);
    cloud.push_back(p);
  }
  std::vector<ogm::core::AgentRecord> agents(40);
  for (int i = 0; i < 40; ++i) {
    agents[static_cast<std::size_t>(i)].x = -20.f + static_cast<float>(i);
    agents[static_cast<std::size_t>(i)].y = (i % 2 ? 3.f : -3.f);
    agents[static_cast<std::size_t>(i)].length = 4.f;
    agents[static_cast<std::size_t>(i)].width = 1.8f;
  }
  ogm::eval::SceneView v;
  v.cloud = &cloud;
  v.agents = &agents;
  v.eogm = &g;
  for (auto _ : st) benchmark::DoNotOptimize(r.scene(v, 1024, 1024).rgba.data());
}
BENCHMARK(BM_RenderScene1024)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
