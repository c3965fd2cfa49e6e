#include "pipeline/scenario_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <system_error>

#include "core/error.hpp"
#include "eval/frame_renders.hpp"
#include "io/atomic.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/kitti.hpp"
#include "io/scenario_yaml.hpp"
#include "io/sensor_yaml.hpp"
#include "lidar/lidar.hpp"
#include "pipeline/grid_stage.hpp"
#include "pipeline/provenance.hpp"
#include "sim/simulation.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;
using core::Error;

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Per-stage wall times of a run; summary.json reports their medians.
class StageClock {
 public:
  void add(const std::string& stage, double ms) { times_[stage].push_back(ms); }
  nlohmann::json medians() const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [stage, v] : times_) j[stage] = median(v);
    return j;
  }

 private:
  std::map<std::string, std::vector<double>> times_;
};

/// Distinct agents per class over the run, overall and near the ego.
class AgentStats {
 public:
  static constexpr double kNearEgo = 30.0;  ///< [m], about the grid's half-diagonal

  void add(const core::WorldState& ws) {
    const core::Agent* ego = nullptr;
    for (const auto& a : ws.agents) {
      if (a.is_ego) ego = &a;
    }
    for (const auto& a : ws.agents) {
      const int c = static_cast<int>(a.cls);
      seen_[c].insert(a.id);
      types_[a.sumo_type].insert(a.id);
      if (ego && !a.is_ego && std::hypot(a.x - ego->x, a.y - ego->y) <= kNearEgo) near_[c].insert(a.id);
    }
    per_frame_max_ = std::max(per_frame_max_, ws.agents.size());
    per_frame_sum_ += static_cast<double>(ws.agents.size());
    ++frames_;
  }
  nlohmann::json json() const {
    nlohmann::json all = nlohmann::json::object(), near = nlohmann::json::object();
    nlohmann::json types = nlohmann::json::object();
    for (const auto& [t, ids] : types_) types[t] = ids.size();
    for (int c = 0; c < core::kNumAgentClasses; ++c) {
      const auto name = std::string(core::agentClassName(static_cast<core::AgentClass>(c)));
      all[name] = seen_[c].size();
      near[name] = near_[c].size();
    }
    return {{"agents_per_class", all},
            {"agents_near_ego_per_class", near},
            {"agents_per_type", types},
            {"agents_per_frame", {{"mean", frames_ ? per_frame_sum_ / frames_ : 0.0}, {"max", per_frame_max_}}}};
  }

 private:
  std::array<std::set<std::string>, core::kNumAgentClasses> seen_, near_;
  std::map<std::string, std::set<std::string>> types_;  // SUMO vehicle type -> ids
  std::size_t per_frame_max_ = 0;
  double per_frame_sum_ = 0.0;
  int frames_ = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// ScenarioRunner

ScenarioRunner::ScenarioRunner(const fs::path& scenario, const RunnerOptions& opts) : cfg_(io::loadScenario(scenario)) {
  start(opts);
}

ScenarioRunner::ScenarioRunner(core::ScenarioConfig cfg, const RunnerOptions& opts) : cfg_(std::move(cfg)) {
  start(opts);
}

ScenarioRunner::~ScenarioRunner() = default;

void ScenarioRunner::start(const RunnerOptions& opts) {
  if (opts.seed) {
    cfg_.seed = *opts.seed;
    if (!cfg_.sumocfg.empty())
      cfg_.sumo_args.insert(cfg_.sumo_args.end(), {"--seed", std::to_string(*opts.seed % 2147483647ULL)});
  }
  if (opts.ego == "auto") {
    cfg_.ego = core::EgoConfig{};
  } else if (!opts.ego.empty()) {
    cfg_.ego = core::EgoConfig{};
    cfg_.ego.mode = core::EgoMode::kId;
    cfg_.ego.id = opts.ego;
  }
  if (opts.frames > 0) cfg_.duration = opts.frames * sim::Simulation::kStepLength;
  frames_ = opts.frames > 0 ? opts.frames : cfg_.frames();

  sim_ = std::make_unique<sim::Simulation>(cfg_);
  for (const auto& w : sim_->info().warnings) spdlog::warn("{}", w);
  for (const auto& m : sim_->info().sumo_messages) spdlog::debug("SUMO: {}", m);
  cfg_.begin = sim_->config().begin;  // a .sumocfg's own begin time
  sim_->stepUntil(cfg_.begin + cfg_.warmup);
  ego_ = sim_->chooseEgo(cfg_.ego, frames_);
  start_time_ = sim_->time();
  spdlog::debug("scenario '{}': ego '{}' at t={:.1f} s, {} frames", cfg_.name, ego_, start_time_, frames_);
}

const core::WorldState& ScenarioRunner::next() {
  if (done()) throw Error("ScenarioRunner::next() : all " + std::to_string(frames_) + " frames produced");
  const auto t0 = Clock::now();
  sim_->step();
  state_ = sim_->state();
  last_step_ms_ = msSince(t0);
  state_.step = frame_;
  const bool has_ego = std::any_of(state_.agents.begin(), state_.agents.end(), [](const auto& a) { return a.is_ego; });
  if (!has_ego) {
    char t[32];
    std::snprintf(t, sizeof t, "%.1f", state_.time);
    throw Error("ScenarioRunner::next() : ego '" + ego_ + "' left the simulation at t=" + t + " s, after " +
                std::to_string(frame_) + " of " + std::to_string(frames_) +
                " frames; lower --frames or choose another --ego");
  }
  ++frame_;
  return state_;
}

const core::RoadGeometry& ScenarioRunner::roadGeometry() { return sim_->roadGeometry(); }

// ---------------------------------------------------------------------------------------
// tracks.csv

std::string tracksCsvHeader() { return "step,time,id,class,x,y,z,yaw,length,width,height,speed,is_ego\n"; }

std::string tracksCsvRows(const core::WorldState& ws, int step) {
  std::string out;
  out.reserve(ws.agents.size() * 96);
  char buf[256];
  for (const auto& a : ws.agents) {
    const auto cls = core::agentClassName(a.cls);
    std::snprintf(buf, sizeof buf, "%d,%.1f,%s,%.*s,%.3f,%.3f,%.3f,%.5f,%.2f,%.2f,%.2f,%.3f,%d\n", step, ws.time,
                  a.id.c_str(), static_cast<int>(cls.size()), cls.data(), a.x, a.y, a.z, a.yaw, a.length, a.width,
                  a.height, a.speed, a.is_ego ? 1 : 0);
    out += buf;
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// ogmsim simulate: a per-frame loop of stages. Each stage has a setup block, a per-frame
// block and a summary block, marked "Stage: <name>"; later stages (LiDAR, grid, renders)
// slot in beside the tracks stage and report their own timing_ms entry.

SimulateResult runSimulate(const SimulateOptions& o) {
  if (o.out.empty()) throw Error("simulate: --out DIR is required");

  // Output: everything goes to a temporary folder beside DIR, renamed at the very end.
  std::error_code ec;
  const fs::path out = fs::absolute(o.out, ec).lexically_normal();
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path(), ec);
  io::AtomicPath dir(out);
  if (!fs::create_directory(dir.tmp(), ec)) throw Error("simulate: cannot create " + dir.tmp().string());

  // Simulation: load, start SUMO, warm up, choose the ego.
  const auto t_setup = Clock::now();
  ScenarioRunner runner(o.scenario, RunnerOptions{o.frames, o.ego, o.seed});
  StageClock times;
  times.add("setup", msSince(t_setup));
  spdlog::info("simulate: '{}' ego '{}', {} frames from t={:.1f} s", runner.config().name, runner.egoId(),
               runner.frames(), runner.startTime());

  // Stage: tracks (setup)
  std::ofstream tracks(dir.tmp() / "tracks.csv", std::ios::binary);
  if (!tracks) throw Error("simulate: cannot write " + (dir.tmp() / "tracks.csv").string());
  tracks << tracksCsvHeader();
  AgentStats stats;

  // Stage: lidar (setup): the static world is built once; --export-kitti writes
  // DIR/kitti/sequences/00 (committed with DIR).
  const auto t_lidar_setup = Clock::now();
  const core::SensorConfig sensor = io::resolveSensorConfig(runner.config().sensor);
  lidar::Lidar lidar(runner.roadGeometry(), sensor, runner.seed());
  times.add("lidar_setup", msSince(t_lidar_setup));
  std::optional<io::KittiWriter> kitti;
  if (o.export_kitti) kitti.emplace(dir.tmp() / "kitti" / "sequences" / "00", sensor, provenance());
  std::array<std::uint64_t, core::kNumFineClasses> points_per_class{};
  core::WorldState prev_ws;
  core::LabeledCloud cloud;
  // Stage: grid (setup): builder settings from the scenario's grid reference; DIR/grids.h5.
  GridStage grid_stage(io::resolveGridBuilderConfig(runner.config().grid), dir.tmp() / "grids.h5",
                       runner.config().source.string());

  // Stage: render (setup): --render writes DIR/renders/{eogm,smgm,scene}_NNNNNN.png per
  // frame through OSMesa; a missing OSMesa is a clear error before any frame runs.
  std::optional<eval::Renderer> renderer;
  if (o.render) {
    renderer.emplace();
    fs::create_directories(dir.tmp() / "renders", ec);
    if (ec) throw Error("simulate: cannot create " + (dir.tmp() / "renders").string() + ": " + ec.message());
  }

  while (!runner.done()) {
    // Stage: sim_step
    const core::WorldState& ws = runner.next();
    times.add("sim_step", runner.lastStepMs());

    // Stage: tracks
    const auto t_tracks = Clock::now();
    tracks << tracksCsvRows(ws, ws.step);
    stats.add(ws);
    times.add("tracks", msSince(t_tracks));

    // Stage: lidar: one sweep per frame (prev = cur on the first frame), scene update included.
    const auto t_lidar = Clock::now();
    lidar.sweep(ws.step == 0 || prev_ws.agents.empty() ? ws : prev_ws, ws, cloud);
    times.add("lidar", msSince(t_lidar));
    for (auto l : cloud.label) ++points_per_class[l < core::kNumFineClasses ? l : 0];
    if (kitti) {
      const auto t_kitti = Clock::now();
      kitti->write(cloud, ws.ego, ws.ego_z, ws.time - runner.startTime());
      times.add("kitti", msSince(t_kitti));
    }
    prev_ws = ws;
    // Stage: grid: sweep -> fused eOGM, SMGM, dynamic mask, agents (ego frame) -> grids.h5.
    const core::Frame& frame = grid_stage.add(cloud, ws);
    times.add("grid", grid_stage.lastMs());
    times.add("grid_write", grid_stage.lastWriteMs());

    // Stage: render: the frame's eOGM, SMGM and 3-D chase view.
    if (renderer) {
      const auto t_render = Clock::now();
      eval::writeFrameRenders(*renderer, frame, &cloud, dir.tmp() / "renders", ws.step);
      times.add("render", msSince(t_render));
    }

    if (o.progress) o.progress(ws.step, runner.frames());
  }

  // Stage: tracks (finish)
  tracks.close();
  if (!tracks) throw Error("simulate: writing " + (dir.tmp() / "tracks.csv").string() + " failed");

  // Summary.
  const auto& info = runner.simulation().info();
  nlohmann::json summary = stats.json();
  summary["frames"] = runner.frame();
  summary["ego_id"] = runner.egoId();
  summary["scenario"] = runner.config().name;
  summary["seed"] = runner.seed();
  summary["start_time"] = runner.startTime();
  summary["step_length"] = sim::Simulation::kStepLength;
  summary["timing_ms"] = times.medians();
  summary["sumo"] = {{"network", info.network.string()},
                     {"command", info.command},
                     {"generated_vehicles", info.generated_vehicles},
                     {"generated_persons", info.generated_persons},
                     {"generated_per_flow", info.generated_per_flow},
                     {"unrouted_per_flow", info.unrouted_per_flow},
                     {"warnings", info.warnings}};
  // Stage: lidar (finish): SemanticKITTI sequence, instance table, point counts.
  if (kitti) kitti->finish();
  {
    std::ofstream inst(dir.tmp() / "instances.csv", std::ios::binary);
    inst << "instance,id\n";
    for (const auto& [id, sumo] : lidar.instances()) inst << id << "," << sumo << "\n";
    if (!inst) throw Error("simulate: writing instances.csv failed");
  }
  nlohmann::json ppc = nlohmann::json::object();
  for (int c = 0; c < core::kNumFineClasses; ++c)
    ppc[std::string(core::fineClassName(static_cast<core::FineClass>(c)))] =
        points_per_class[static_cast<std::size_t>(c)];
  summary["points_per_class"] = ppc;
  summary["lidar"] = {{"sensor", sensor.preset},
                      {"rays_per_sweep", lidar.sensor().rays()},
                      {"static_triangles", lidar.world().staticTriangles()},
                      {"motion_distortion", sensor.motion_distortion},
                      {"kitti", o.export_kitti ? "kitti/sequences/00" : ""}};
  // Stage: grid (finish): ground-removal precision/recall, skipped points.
  grid_stage.finish();
  {
    nlohmann::json g = grid_stage.summary();
    summary["ground_removal"] = g["ground_removal"];
    g.erase("ground_removal");
    g["file"] = "grids.h5";
    summary["grid"] = g;
  }
  if (renderer) summary["renders"] = {{"dir", "renders"}, {"frames", runner.frame()}, {"gl", renderer->glVersion()}};
  summary["provenance"] = provenance();
  summary["config"] = io::scenarioToJson(runner.config());
  {
    std::ofstream s(dir.tmp() / "summary.json", std::ios::binary);
    s << summary.dump(2) << "\n";
    if (!s) throw Error("simulate: writing summary.json failed");
  }
  dir.commit();
  return {out, runner.frame(), runner.egoId(), summary};
}

}  // namespace ogm::pipeline
