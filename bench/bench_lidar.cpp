// LiDAR hot path: the full waymo-top sweep (agent update + rays + labels + output) in the
// densest bundled scenario, against a bare Embree loop over the same rays and scene in
// the same program (plain 16-ray packets, no labels, no noise, no output). 2 threads.
//
//   build/bin/bench_lidar --benchmark_format=json [--world=synthetic] [--no-simd]
//   build/bin/bench_lidar --dump=FILE   (every frame's sweep bytes, for A/B checks)
//
// The scenario comes from pipeline::ScenarioRunner (scenarios/urban_grid.yaml); if SUMO
// cannot run it, or with --world=synthetic, a dense hand-built grid is used instead and
// the JSON context says so ("world"). "Time" is wall time per sweep; "CPU" is the CPU
// time of the whole process (both threads) per sweep, the robust figure on a shared box.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/config/sensor.hpp"
#include "lidar/lidar.hpp"
#include "pipeline/scenario_run.hpp"

namespace {

using namespace ogm;
constexpr int kThreads = 2;
constexpr int kFrames = 6;  // consecutive states cycled through (real agent updates)

struct Scene {
  std::string world;
  core::RoadGeometry road;
  std::vector<core::WorldState> states;
};

/// A dense hand-built town: a 5 x 5 grid of two-lane streets with sidewalks, 100 m
/// blocks, 250 cars and pedestrians near the ego.
Scene synthetic() {
  Scene s;
  s.world = "synthetic 5x5 grid (hand-built), 250 agents";
  auto lane = [&](const std::string& id, const std::string& edge, core::LaneKind k, Eigen::Vector3d a,
                  Eigen::Vector3d b, double w) {
    core::Lane l;
    l.id = id;
    l.edge_id = edge;
    l.kind = k;
    l.width = w;
    l.centre = {a, b};
    s.road.lanes.push_back(l);
  };
  for (int i = -2; i <= 2; ++i) {
    const double c = 100.0 * i;
    for (int d = 0; d < 2; ++d) {  // d = 0: street along x at y = c; 1: along y at x = c
      auto P = [&](double along, double off) {
        return d == 0 ? Eigen::Vector3d(along, c + off, 0) : Eigen::Vector3d(c + off, along, 0);
      };
      const std::string e = (d ? "v" : "h") + std::to_string(i + 2);
      lane(e + "_0", e, core::LaneKind::kSidewalk, P(-250, -4.2), P(250, -4.2), 2.0);
      lane(e + "_1", e, core::LaneKind::kRoad, P(-250, -1.6), P(250, -1.6), 3.2);
      lane("-" + e + "_0", "-" + e, core::LaneKind::kSidewalk, P(250, 4.2), P(-250, 4.2), 2.0);
      lane("-" + e + "_1", "-" + e, core::LaneKind::kRoad, P(250, 1.6), P(-250, 1.6), 3.2);
    }
  }
  s.road.min = {-250, -250};
  s.road.max = {250, 250};
  for (int f = 0; f < kFrames; ++f) {
    core::WorldState w;
    w.step = f;
    w.time = 0.1 * f;
    w.ego_id = "ego";
    w.ego = {1.0 * f, -1.6, 0.0};
    core::Agent ego;
    ego.id = "ego";
    ego.instance = 1;
    ego.is_ego = true;
    ego.x = w.ego.x;
    ego.y = w.ego.y;
    w.agents.push_back(ego);
    for (int k = 0; k < 250; ++k) {
      core::Agent a;
      a.id = "a" + std::to_string(k);
      a.instance = 2 + k;
      const bool ped = k % 3 == 0;
      const double lane_y = (k % 2 ? 1.6 : -1.6) + 100.0 * ((k / 2) % 3 - 1);
      a.x = -70.0 + (k * 37) % 140 + (ped ? 0.15 : 1.0) * f;
      a.y = ped ? lane_y + (k % 2 ? 2.6 : -2.6) : lane_y;
      if (ped) {
        a.shape = core::FineClass::kPedestrian;
        a.cls = core::AgentClass::kPedestrian;
        a.length = 0.25;
        a.width = 0.6;
        a.height = 1.75;
      }
      if (std::hypot(a.x - w.ego.x, a.y - w.ego.y) < 6.0) continue;
      w.agents.push_back(a);
    }
    s.states.push_back(w);
  }
  return s;
}

Scene fromScenario(const std::string& file) {
  Scene s;
  pipeline::ScenarioRunner runner(file, pipeline::RunnerOptions{kFrames + 1, "", std::nullopt});
  s.road = runner.roadGeometry();
  while (!runner.done()) s.states.push_back(runner.next());
  std::size_t agents = 0;
  for (const auto& w : s.states) agents = std::max(agents, w.agents.size());
  s.world =
      "scenario " + runner.config().name + " (ego " + runner.egoId() + ", up to " + std::to_string(agents) + " agents)";
  return s;
}

bool g_synthetic = false;
bool g_simd = true;  // --no-simd: the portable path (LidarOptions::simd = false)

Scene& scene() {
  static Scene s = [] {
    if (!g_synthetic) {
      try {
        return fromScenario(std::string(OGM_SOURCE_DIR) + "/scenarios/urban_grid.yaml");
      } catch (const std::exception& e) {
        std::cerr << "bench_lidar: scenario unavailable (" << e.what() << "); using the synthetic world\n";
      }
    }
    return synthetic();
  }();
  return s;
}

lidar::Lidar& lidarFor(bool motion) {
  static std::unique_ptr<lidar::Lidar> l[2];
  auto& p = l[motion ? 1 : 0];
  if (!p) {
    core::SensorConfig c = core::sensorPreset("waymo-top");
    c.motion_distortion = motion;
    lidar::LidarOptions o;
    o.threads = kThreads;
    o.simd = g_simd;
    p = std::make_unique<lidar::Lidar>(scene().road, c, 7, o);
  }
  return *p;
}

void report(benchmark::State& st, lidar::Lidar& l, std::size_t points) {
  st.counters["rays"] = static_cast<double>(l.sensor().rays());
  st.counters["points"] = static_cast<double>(points);
  st.counters["static_triangles"] = static_cast<double>(l.world().staticTriangles());
  st.counters["agent_triangles"] = static_cast<double>(l.world().agentTriangles());
  st.counters["Mrays_per_s"] =
      benchmark::Counter(static_cast<double>(l.sensor().rays()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

void sweep(benchmark::State& st, bool motion) {
  auto& l = lidarFor(motion);
  const auto& states = scene().states;
  std::size_t f = 1, points = 0;
  double update = 0;
  core::LabeledCloud cloud;  // reused, as a pipeline does
  for (auto _ : st) {
    l.sweep(states[f - 1], states[f], cloud);
    points = cloud.size();
    update += l.lastStats().update_ms;
    benchmark::DoNotOptimize(cloud.x.data());
    f = f + 1 < states.size() ? f + 1 : 1;
  }
  report(st, l, points);
  st.counters["update_ms"] = update / static_cast<double>(st.iterations());
}

}  // namespace

// The full sweep, motion distortion off (the target: <= 1.3 x bare, < 8 ms on 2 threads).
static void BM_SweepWaymoTop(benchmark::State& st) { sweep(st, false); }
BENCHMARK(BM_SweepWaymoTop)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

// The bare Embree loop over the same rays (origins, directions, packets) and scene.
static void BM_BareEmbreeWaymoTop(benchmark::State& st) {
  auto& l = lidarFor(false);
  const auto& states = scene().states;
  l.sweep(states[states.size() - 2], states.back());  // scene and rays of one frame
  std::size_t hits = 0;
  for (auto _ : st) hits = l.traceBare();
  report(st, l, hits);
}
BENCHMARK(BM_BareEmbreeWaymoTop)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->MinTime(2.0);

// The full sweep with motion distortion on (motion-blurred agents, per-column ego pose).
static void BM_SweepWaymoTopMotionDistortion(benchmark::State& st) { sweep(st, true); }
BENCHMARK(BM_SweepWaymoTopMotionDistortion)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->MinTime(2.0);

// The bare loop over the motion-distorted rays and motion-blurred scene.
static void BM_BareEmbreeWaymoTopMotionDistortion(benchmark::State& st) {
  auto& l = lidarFor(true);
  const auto& states = scene().states;
  l.sweep(states[states.size() - 2], states.back());
  std::size_t hits = 0;
  for (auto _ : st) hits = l.traceBare();
  report(st, l, hits);
}
BENCHMARK(BM_BareEmbreeWaymoTopMotionDistortion)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->MinTime(2.0);

// Paired: each iteration runs the full sweep of a frame, then the bare loop over that
// frame's rays and scene, so both see the same machine state; "ratio" = total sweep
// time / total bare time (wall), the figure the 1.3x target is about on a shared box.
static void paired(benchmark::State& st, bool motion) {
  using clock = std::chrono::steady_clock;
  auto& l = lidarFor(motion);
  const auto& states = scene().states;
  std::size_t f = 1, points = 0;
  double full_s = 0, bare_s = 0, update_ms = 0;
  core::LabeledCloud cloud;
  for (auto _ : st) {
    const auto t0 = clock::now();
    l.sweep(states[f - 1], states[f], cloud);
    const auto t1 = clock::now();
    benchmark::DoNotOptimize(l.traceBare());
    const auto t2 = clock::now();
    full_s += std::chrono::duration<double>(t1 - t0).count();
    bare_s += std::chrono::duration<double>(t2 - t1).count();
    update_ms += l.lastStats().update_ms;
    points = cloud.size();
    f = f + 1 < states.size() ? f + 1 : 1;
  }
  report(st, l, points);
  const double n = static_cast<double>(st.iterations());
  st.counters["sweep_ms"] = 1e3 * full_s / n;
  st.counters["bare_ms"] = 1e3 * bare_s / n;
  st.counters["update_ms"] = update_ms / n;  // agent update, part of sweep_ms
  st.counters["ratio"] = full_s / bare_s;
}
static void BM_PairedSweepOverBare(benchmark::State& st) { paired(st, false); }
BENCHMARK(BM_PairedSweepOverBare)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
static void BM_PairedSweepOverBareMotionDistortion(benchmark::State& st) { paired(st, true); }
BENCHMARK(BM_PairedSweepOverBareMotionDistortion)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

/// --dump=FILE: the raw bytes of every frame's sweep (motion distortion off, on, and
/// with noise, drop-out and grazing drop-out on) for byte-for-byte A/B checks of changes.
int dump(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f) {
    std::cerr << "bench_lidar: cannot write " << file << "\n";
    return 2;
  }
  for (int variant = 0; variant < 3; ++variant) {
    core::SensorConfig c = core::sensorPreset("waymo-top");
    c.motion_distortion = variant == 1;
    c.range_noise = c.dropout = c.grazing_dropout = variant == 2;
    lidar::LidarOptions o;
    o.threads = kThreads;
    o.simd = g_simd;
    lidar::Lidar l(scene().road, c, 7, o);
    const auto& states = scene().states;
    core::LabeledCloud cloud;
    for (std::size_t k = 1; k < states.size(); ++k) {
      l.sweep(states[k - 1], states[k], cloud);
      auto put = [&](const auto& v) { std::fwrite(v.data(), sizeof(v[0]), v.size(), f); };
      const std::uint64_t n = cloud.size();
      std::fwrite(&n, sizeof(n), 1, f);
      put(cloud.x), put(cloud.y), put(cloud.z), put(cloud.intensity), put(cloud.range), put(cloud.time_offset);
      put(cloud.label), put(cloud.ring), put(cloud.column), put(cloud.instance);
    }
  }
  std::fclose(f);
  return 0;
}

int main(int argc, char** argv) {
  std::vector<char*> args;
  std::string dump_file;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--world=synthetic") == 0) {
      g_synthetic = true;
    } else if (std::strcmp(argv[i], "--no-simd") == 0) {
      g_simd = false;
    } else if (std::strncmp(argv[i], "--dump=", 7) == 0) {
      dump_file = argv[i] + 7;
    } else {
      args.push_back(argv[i]);
    }
  }
  if (!dump_file.empty()) return dump(dump_file);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;
  benchmark::AddCustomContext("world", scene().world);
  benchmark::AddCustomContext("threads", std::to_string(kThreads));
  benchmark::AddCustomContext("simd", g_simd ? "AVX-512 kernels where the CPU has them" : "portable path");
  benchmark::AddCustomContext("sensor", "waymo-top (64 x 2650 rays)");
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
