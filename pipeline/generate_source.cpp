// The real frame source of `ogmsim generate`: ScenarioRunner (SUMO) -> lidar::Lidar
// (Embree) -> grid::GridBuilder, one run at a time, in a worker process.
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <fstream>
#include <optional>

#include "core/error.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/kitti.hpp"
#include "io/sensor_yaml.hpp"
#include "lidar/lidar.hpp"
#include "pipeline/generate.hpp"
#include "pipeline/provenance.hpp"
#include "pipeline/scenario_run.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "sim/simulation.hpp"

namespace ogm::pipeline {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

nlohmann::json yamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = yamlToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : n) j.push_back(yamlToJson(e));
    return j;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string s = n.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  try {
    std::size_t pos = 0;
    const long long v = std::stoll(s, &pos);
    if (pos == s.size()) return v;
  } catch (...) {
  }
  try {
    std::size_t pos = 0;
    const double v = std::stod(s, &pos);
    if (pos == s.size()) return v;
  } catch (...) {
  }
  return s;
}

class SimulatorSource : public FrameSource {
 public:
  io::DatasetAttributes describe(const core::ScenarioConfig& sc) override {
    const core::SensorConfig sensor = io::resolveSensorConfig(sc.sensor);
    const core::GridBuilderConfig grid = io::resolveGridBuilderConfig(sc.grid);
    io::DatasetAttributes a;
    a.grid = grid.grid;
    a.sensor_preset = sensor.preset;
    a.sensor_config = yamlToJson(io::sensorConfigToYaml(sensor)).dump();
    a.grid_config = io::gridBuilderToJson(grid).dump();
    return a;
  }

  RunOutcome run(const RunRequest& req, const std::function<void(core::Frame&&)>& on_frame,
                 StageTimes& times) override {
    const core::ScenarioConfig& sc = *req.scenario;
    const core::SensorConfig sensor = io::resolveSensorConfig(sc.sensor);
    const core::GridBuilderConfig grid_cfg = io::resolveGridBuilderConfig(sc.grid);

    auto t0 = Clock::now();
    RunnerOptions ro;
    ro.frames = req.frames;
    ro.seed = req.seed;
    ScenarioRunner runner(sc, ro);
    times.sim_setup_ms += msSince(t0);
    times.sim_ms += msSince(t0);

    t0 = Clock::now();
    lidar::LidarOptions lo;
    lo.threads = req.threads;
    lidar::Lidar lidar(runner.roadGeometry(), sensor, req.seed, lo);
    grid::GridBuilder builder(grid_cfg);
    times.lidar_setup_ms += msSince(t0);
    times.lidar_ms += msSince(t0);

    std::optional<io::KittiWriter> kitti;
    if (!req.kitti_dir.empty()) kitti.emplace(req.kitti_dir, sensor, provenance());
    std::ofstream tracks;
    if (!req.tracks_csv.empty()) {
      tracks.open(req.tracks_csv, std::ios::binary);
      if (!tracks) throw core::Error(req.tracks_csv.string() + ": cannot write the tracks CSV");
      tracks << tracksCsvHeader();
    }

    core::WorldState prev;
    core::LabeledCloud cloud;
    bool first = true;
    while (!runner.done()) {
      t0 = Clock::now();
      try {
        runner.next();
      } catch (const core::Error&) {
        // The ego left the network early: another seed replaces this run.
        if (!runner.simulation().hasVehicle(runner.egoId())) return RunOutcome::kEgoLost;
        throw;
      }
      const core::WorldState& ws = runner.state();
      times.sim_ms += msSince(t0);

      t0 = Clock::now();
      lidar.sweep(first ? ws : prev, ws, cloud);  // into the same buffers every frame
      times.lidar_ms += msSince(t0);

      t0 = Clock::now();
      core::Frame frame = grid::buildFrame(builder, cloud, ws);
      times.grid_ms += msSince(t0);

      if (kitti || tracks.is_open()) {
        t0 = Clock::now();
        if (kitti) kitti->write(cloud, ws.ego, ws.ego_z, ws.time - runner.startTime());
        if (tracks.is_open()) tracks << tracksCsvRows(ws, ws.step);
        times.export_ms += msSince(t0);
      }
      prev = ws;
      first = false;
      on_frame(std::move(frame));
    }
    if (kitti) kitti->finish();
    if (tracks.is_open()) {
      tracks.close();
      if (!tracks) throw core::Error(req.tracks_csv.string() + ": writing the tracks CSV failed (disk full?)");
    }
    return RunOutcome::kComplete;
  }
};

}  // namespace

FrameSourceFactory simulatorFrameSource() {
  return [] { return std::make_unique<SimulatorSource>(); };
}

}  // namespace ogm::pipeline
