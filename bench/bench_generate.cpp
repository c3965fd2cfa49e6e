// Hot paths of `ogmsim generate` / `merge` and the training reader (docs/PERFORMANCE.md,
// "Datasets"): compressing a 20-frame window, the writer's append of a pre-compressed
// window, the join's raw chunk copy, and reading a shuffled training batch.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "io/dataset.hpp"

namespace {
namespace fs = std::filesystem;
using namespace ogm;

const core::GridSpec kGrid{128, 128, 0.33};
constexpr int kM = 64;

// A window that compresses like real data: smooth masses with unknown regions, few
// classes, mostly-empty masks (random noise would be the incompressible worst case).
core::Sequence window(std::uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  core::Sequence s;
  s.scenario = "bench";
  s.run_seed = seed;
  for (int t = 0; t < core::kSequenceLength; ++t) {
    core::Frame f;
    f.eogm = core::EvidentialGrid(kGrid);
    f.smgm = core::SemanticGrid(kGrid);
    f.dynamic_mask.assign(kGrid.cellCount(), 0);
    for (int r = 0; r < kGrid.rows; ++r) {
      for (int c = 0; c < kGrid.cols; ++c) {
        const std::size_t i = kGrid.index(r, c);
        const double d = std::hypot(r - 64.0, c - 64.0);
        if (d < 55) {
          const bool occ = (rng() % 23) == 0;
          f.eogm.occ[i] = occ ? 0.95f - 0.05f * (rng() % 3) : 0.f;
          f.eogm.free[i] = occ ? 0.f : static_cast<float>(std::min(0.99, 0.95 * (1.0 + 0.05 * t) / (1 + 0.01 * d)));
          f.smgm.ids[i] = occ ? static_cast<std::uint8_t>(1 + rng() % 9) : 8;
          f.dynamic_mask[i] = occ && (rng() % 4 == 0);
        }
      }
    }
    for (int a = 0; a < 20; ++a) {
      core::AgentRecord rec;
      rec.id = static_cast<std::uint32_t>(a + 2);
      rec.x = static_cast<float>(a) - 10.f;
      rec.y = 0.5f * t;
      rec.speed = 5.f;
      f.agents.push_back(rec);
    }
    s.frames.push_back(std::move(f));
  }
  return s;
}

io::DatasetAttributes attrs() {
  io::DatasetAttributes a;
  a.grid = kGrid;
  a.max_agents = kM;
  return a;
}

void BM_EncodeWindow(benchmark::State& st) {
  const auto s = window(1);
  const int level = static_cast<int>(st.range(0));
  std::size_t bytes = 0;
  for (auto _ : st) {
    const auto e = io::encodeSequence(s, kGrid, kM, level);
    bytes = 0;
    for (const auto& c : e.chunks) bytes += c.size();
    benchmark::DoNotOptimize(bytes);
  }
  st.counters["KiB"] = static_cast<double>(bytes) / 1024.0;
}
BENCHMARK(BM_EncodeWindow)->Arg(1)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond);

void BM_WriterAppendEncoded(benchmark::State& st) {
  const auto e = io::encodeSequence(window(2), kGrid, kM, 4);
  const fs::path p = fs::temp_directory_path() / "ogm_bench_append.h5";
  io::DatasetWriter w(p, attrs(), 4, st.range(0) != 0);
  for (auto _ : st) w.appendEncoded(io::Split::kTrain, e);
  w.close();
  fs::remove(p);
}
BENCHMARK(BM_WriterAppendEncoded)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_WriterAppendPlain(benchmark::State& st) {
  const auto s = window(3);
  const fs::path p = fs::temp_directory_path() / "ogm_bench_plain.h5";
  io::DatasetWriter w(p, attrs(), 4);
  for (auto _ : st) w.append(io::Split::kTrain, s);
  w.close();
  fs::remove(p);
}
BENCHMARK(BM_WriterAppendPlain)->Unit(benchmark::kMillisecond);

fs::path sourceFile(std::size_t n) {
  const fs::path p = fs::temp_directory_path() / ("ogm_bench_src_" + std::to_string(n) + ".h5");
  if (fs::exists(p)) return p;
  io::DatasetWriter w(p, attrs(), 4);
  for (std::size_t i = 0; i < n; ++i) w.appendEncoded(io::Split::kTrain, io::encodeSequence(window(i), kGrid, kM, 4));
  w.close();
  return p;
}

void BM_JoinCopyRawChunks(benchmark::State& st) {
  const io::DatasetReader r(sourceFile(16));
  const fs::path p = fs::temp_directory_path() / "ogm_bench_join.h5";
  io::DatasetWriter w(p, attrs(), 4);
  for (auto _ : st) w.copyFrom(r, io::Split::kTrain, 0, 16, io::Split::kTrain);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) * 16);
  w.close();
  fs::remove(p);
}
BENCHMARK(BM_JoinCopyRawChunks)->Unit(benchmark::kMillisecond);

void BM_ReadShuffledBatch(benchmark::State& st) {
  const io::DatasetReader r(sourceFile(16));
  std::mt19937 rng(1);
  const auto batch = static_cast<std::size_t>(st.range(0));
  for (auto _ : st) {
    std::vector<std::size_t> idx(batch);
    for (auto& i : idx) i = rng() % 16;
    auto b = r.readIndices(io::Split::kTrain, idx, io::kFieldEogm | io::kFieldSmgm);
    benchmark::DoNotOptimize(b.eogm.data());
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * batch));
}
BENCHMARK(BM_ReadShuffledBatch)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
