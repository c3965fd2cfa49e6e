#pragma once
// Test double for generate/merge tests: a deterministic frame source (no SUMO), small
// grids, and scenario files that only carry names and durations.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "pipeline/generate.hpp"

namespace ogm::gentest {

inline const core::GridSpec kTestGrid{10, 12, 0.5};

/// Frames are a pure function of (scenario, seed, frame index). Seeds divisible by
/// `lose_every` lose the ego halfway (to exercise replacement seeds); `fail_on_slot_seed`
/// makes the run with that seed throw (to simulate a crash).
struct SyntheticSource : pipeline::FrameSource {
  std::uint64_t lose_every = 0;
  std::uint64_t fail_seed = 0;
  int delay_ms = 0;

  io::DatasetAttributes describe(const core::ScenarioConfig&) override {
    io::DatasetAttributes a;
    a.grid = kTestGrid;
    a.sensor_preset = "synthetic";
    a.sensor_config = R"({"beams":1})";
    a.grid_config = R"({"alpha":0.9})";
    return a;
  }

  pipeline::RunOutcome run(const pipeline::RunRequest& req, const std::function<void(core::Frame&&)>& on_frame,
                           pipeline::StageTimes& times) override {
    if (fail_seed != 0 && req.seed == fail_seed)
      throw core::Error("synthetic failure for seed " + std::to_string(req.seed));
    std::mt19937_64 rng(req.seed * 7919 + std::hash<std::string>{}(req.scenario->name));
    std::uniform_real_distribution<float> u(0.f, 0.5f);
    std::ofstream tracks;
    if (!req.tracks_csv.empty()) tracks.open(req.tracks_csv), tracks << "step,id,x,y\n";
    const bool lose = lose_every != 0 && req.seed % lose_every == 0;
    for (int i = 0; i < req.frames; ++i) {
      if (lose && i == req.frames / 2) return pipeline::RunOutcome::kEgoLost;
      if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      core::Frame f;
      f.step = i;
      f.ego_pose = {0.5 * i, 0.1 * i, 0.01 * i};
      f.eogm = core::EvidentialGrid(kTestGrid);
      f.smgm = core::SemanticGrid(kTestGrid);
      f.dynamic_mask.assign(kTestGrid.cellCount(), 0);
      for (std::size_t c = 0; c < kTestGrid.cellCount(); ++c) {
        f.eogm.occ[c] = u(rng);
        f.eogm.free[c] = u(rng);
        f.smgm.ids[c] = static_cast<std::uint8_t>(rng() % 12);
        f.dynamic_mask[c] = static_cast<std::uint8_t>(rng() % 2);
      }
      for (int a = 0; a < 3; ++a) {
        core::AgentRecord r;
        r.id = static_cast<std::uint32_t>(2 + a);
        r.x = static_cast<float>(a) - 1.f;
        r.y = 0.1f * static_cast<float>(i);
        r.speed = 1.f;
        f.agents.push_back(r);
        if (tracks.is_open()) tracks << i << "," << r.id << "," << r.x << "," << r.y << "\n";
      }
      if (!req.kitti_dir.empty()) std::ofstream(req.kitti_dir / (std::to_string(i) + ".bin")) << "x";
      times.sim_ms += 0.01;
      on_frame(std::move(f));
    }
    return pipeline::RunOutcome::kComplete;
  }
};

inline pipeline::FrameSourceFactory syntheticFactory(std::uint64_t lose_every = 0, std::uint64_t fail_seed = 0,
                                                     int delay_ms = 0) {
  return [=] {
    auto s = std::make_unique<SyntheticSource>();
    s->lose_every = lose_every;
    s->fail_seed = fail_seed;
    s->delay_ms = delay_ms;
    return s;
  };
}

/// A fresh empty folder under the temp dir.
inline std::filesystem::path freshDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("ogm_test_generate_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Scenario YAML with a name and duration only (the synthetic source ignores the rest).
inline std::filesystem::path writeScenario(const std::filesystem::path& dir, const std::string& name,
                                           double duration_s) {
  const auto p = dir / (name + ".yaml");
  std::ofstream(p) << "name: " << name << "\nduration: " << duration_s
                   << "\nnetwork:\n  type: grid\ndemand:\n  flows:\n    - {class: car, rate: 100}\n";
  return p;
}

}  // namespace ogm::gentest
