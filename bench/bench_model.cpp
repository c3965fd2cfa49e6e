// Predictor hot paths (docs/PERFORMANCE.md, model section): one sample's inference
// (5 observed -> 15 predicted frames; both modules for ours) at 128 x 128 on 2
// threads for cpu.yaml and paper.yaml, training throughput, and a large SGEMM in the
// same run as the machine's peak. Convolution FLOPs = sum over convs of
// 2 * k^2 * C_in * C_out * h * w * 20 steps (Model::inferenceFlops); training counts
// 3x the forward FLOPs (forward + two backward products).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "io/model_yaml.hpp"
#include "predictor/model/model.hpp"
#include "predictor/model/perf.hpp"
#include "predictor/model/version.hpp"

using namespace ogm;

namespace {
constexpr int kThreads = 2;
constexpr int kSize = 128;

// Wall and process CPU time in ms, at least 1 s of iterations, at 2 threads (and 1).
void twoThreads(benchmark::internal::Benchmark* b) {
  b->ArgName("threads")
      ->Arg(kThreads)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MeasureProcessCPUTime()
      ->MinTime(1.0);
}
void bothThreadCounts(benchmark::internal::Benchmark* b) {
  twoThreads(b);
  b->Arg(1);
}

core::ModelConfig config(const std::string& name) {
  return io::loadModelConfig(std::filesystem::path(OGM_SOURCE_DIR) / "predictor/configs" / (name + ".yaml"));
}

model::Batch randomBatch(int n, int frames) {
  model::Batch b;
  b.n = n;
  b.frames = frames;
  b.rows = b.cols = kSize;
  const std::size_t cells = static_cast<std::size_t>(n) * frames * kSize * kSize;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 0.5f);
  b.eogm.resize(cells * 2);
  for (auto& v : b.eogm) v = u(rng);
  b.smgm.resize(cells);
  for (auto& v : b.smgm) v = static_cast<std::uint8_t>(rng() % 12);
  b.mask.resize(cells);
  for (auto& v : b.mask) v = static_cast<std::uint8_t>(rng() % 8 == 0);
  // the motion models: an ego driving at 10 m/s while turning gently
  b.resolution = 0.33;
  for (int s = 0; s < n; ++s)
    for (int t = 0; t < frames; ++t) b.ego_pose.insert(b.ego_pose.end(), {1.0 * t, 0.02 * t * t, 0.02 * t});
  return b;
}

void BM_Sgemm(benchmark::State& st) {
  model::setThreads(static_cast<int>(st.range(1)));
  const int n = static_cast<int>(st.range(0));
  double secs = 0;
  for (auto _ : st) {
    const double s = model::sgemmSeconds(n);
    secs += s;
    st.SetIterationTime(s);
  }
  st.counters["GFLOPs"] = 2.0 * n * n * static_cast<double>(n) * static_cast<double>(st.iterations()) / secs / 1e9;
}
BENCHMARK(BM_Sgemm)
    ->Args({2048, kThreads})
    ->Args({2048, 1})
    ->UseManualTime()
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);

// The same peak through oneDNN (what the convolutions use): a 1 x 1 convolution of
// 512 channels at 64 x 64 = a 512 x 512 x 4096 SGEMM, 2.1 GFLOP.
void BM_GemmConv1x1(benchmark::State& st) {
  model::setThreads(static_cast<int>(st.range(1)));
  const int c = static_cast<int>(st.range(0)), s = 64;
  double secs = 0;
  for (auto _ : st) {
    const double t = model::conv1x1GemmSeconds(c, s);
    secs += t;
    st.SetIterationTime(t);
  }
  st.counters["GFLOPs"] = 2.0 * c * c * s * s * static_cast<double>(st.iterations()) / secs / 1e9;
}
BENCHMARK(BM_GemmConv1x1)
    ->Args({512, kThreads})
    ->Args({512, 1})
    ->UseManualTime()
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond);

void BM_Infer(benchmark::State& st, const std::string& cfg_name, model::ModelType type) {
  model::setThreads(static_cast<int>(st.range(0)));
  model::Model m(type, config(cfg_name), 12);
  const auto b = randomBatch(1, 5);
  m.predict(b);  // warm-up (allocator, oneDNN primitives)
  for (auto _ : st) benchmark::DoNotOptimize(m.predict(b));
  const double flops = m.inferenceFlops(kSize, kSize);
  st.counters["GFLOP"] = flops / 1e9;
  st.counters["GFLOPs"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Infer, cpu_prednet, "cpu", model::ModelType::kPrednet)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, cpu_semantic, "cpu", model::ModelType::kSemantic)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, cpu_ours, "cpu", model::ModelType::kOurs)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, cpu_double_prong, "cpu", model::ModelType::kDoubleProng)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, paper_prednet, "paper", model::ModelType::kPrednet)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, paper_ours, "paper", model::ModelType::kOurs)->Apply(bothThreadCounts);

// The motion-aware models (motion.yaml): both modules of ours-motion are one U-Net pass.
BENCHMARK_CAPTURE(BM_Infer, motion_ours, "motion", model::ModelType::kOursMotion)->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Infer, motion_prednet, "motion", model::ModelType::kPrednetMotion)->Apply(bothThreadCounts);

// Where ours-motion's time goes: the same model with one part changed (same run, ratios in
// docs/PERFORMANCE.md): channels-last off, the flow head off, the ego-motion step off.
void BM_InferMotionVariant(benchmark::State& st, bool channels_last, bool flow, bool ego) {
  model::setThreads(static_cast<int>(st.range(0)));
  auto cfg = config("motion");
  cfg.motion.channels_last = channels_last;
  cfg.motion.flow = flow;
  cfg.motion.ego_motion = ego;
  model::Model m(model::ModelType::kOursMotion, cfg, 12);
  const auto b = randomBatch(1, 5);
  m.predict(b);
  for (auto _ : st) benchmark::DoNotOptimize(m.predict(b));
  st.counters["GFLOP"] = m.inferenceFlops(kSize, kSize) / 1e9;
}
BENCHMARK_CAPTURE(BM_InferMotionVariant, nchw, false, true, true)->Apply(twoThreads);
BENCHMARK_CAPTURE(BM_InferMotionVariant, no_flow, true, false, true)->Apply(twoThreads);
BENCHMARK_CAPTURE(BM_InferMotionVariant, no_ego, true, true, false)->Apply(twoThreads);

void BM_Train(benchmark::State& st, const std::string& cfg_name, model::ModelType type, model::Stage stage) {
  model::setThreads(static_cast<int>(st.range(0)));
  const auto cfg = config(cfg_name);
  model::Model m(type, cfg, 12);
  const auto b = randomBatch(cfg.train.batch_size, cfg.frames);
  m.trainStep(b, stage);  // warm-up
  for (auto _ : st) benchmark::DoNotOptimize(m.trainStep(b, stage));
  st.counters["seq_per_s"] =
      benchmark::Counter(static_cast<double>(cfg.train.batch_size), benchmark::Counter::kIsIterationInvariantRate);
  // Training FLOPs ~ 3x forward (ours: the frozen semantic module runs forward only).
  double f = 3.0 * m.inferenceFlops(kSize, kSize) * cfg.train.batch_size;
  if (type == model::ModelType::kOurs) {
    model::Model s(model::ModelType::kSemantic, cfg, 12);
    f -= 2.0 * s.inferenceFlops(kSize, kSize) * cfg.train.batch_size;
  }
  st.counters["GFLOPs"] = benchmark::Counter(f / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Train, cpu_prednet_stage1, "cpu", model::ModelType::kPrednet, model::Stage::kNextFrame)
    ->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Train, cpu_prednet_stage2, "cpu", model::ModelType::kPrednet, model::Stage::kRecursive)
    ->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Train, cpu_semantic_stage1, "cpu", model::ModelType::kSemantic, model::Stage::kNextFrame)
    ->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Train, cpu_ours_stage1, "cpu", model::ModelType::kOurs, model::Stage::kNextFrame)
    ->Apply(bothThreadCounts);
BENCHMARK_CAPTURE(BM_Train, cpu_double_prong_stage1, "cpu", model::ModelType::kDoubleProng, model::Stage::kNextFrame)
    ->Apply(bothThreadCounts);

BENCHMARK_CAPTURE(BM_Train, motion_ours, "motion", model::ModelType::kOursMotion, model::Stage::kNextFrame)
    ->Apply(bothThreadCounts);

}  // namespace

BENCHMARK_MAIN();
