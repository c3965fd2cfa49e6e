// The regression worker: one case in this process (pipeline/regress.hpp).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "eval/golden.hpp"
#include "eval/render.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/grids_h5.hpp"
#include "io/hash.hpp"
#include "io/scenario_yaml.hpp"
#include "io/sensor_yaml.hpp"
#include "io/suite_yaml.hpp"
#include "lidar/lidar.hpp"
#include "pipeline/generate.hpp"
#include "pipeline/provenance.hpp"
#include "pipeline/regress.hpp"
#include "pipeline/regress_process.hpp"
#include "pipeline/scenario_run.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "predictor/grid/ground_removal.hpp"
#include "predictor/grid/synthetic_sweep.hpp"
#include "predictor/model/persist.hpp"
#include "predictor/model/predict_run.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;
using core::CheckType;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void writeJson(const fs::path& file, const json& j) { io::writeFileAtomic(file, j.dump(2) + "\n"); }

// --------------------------------------------------------------------------------------
// Faults between stages.

void applyCloudFaults(core::LabeledCloud& cloud, const FaultSet& f) {
  if (f.mount_height_offset != 0.0) {
    const auto dz = static_cast<float>(f.mount_height_offset);
    for (auto& z : cloud.z) z += dz;
  }
  if (f.pedestrians_as_others) {
    for (auto& l : cloud.label)
      if (l == static_cast<std::uint16_t>(core::FineClass::kPedestrian))
        l = static_cast<std::uint16_t>(core::FineClass::kUndefined);
  }
}

void mirrorRows(std::vector<float>& v, int rows, int cols) {
  for (int r = 0; r < rows / 2; ++r)
    std::swap_ranges(v.begin() + r * cols, v.begin() + (r + 1) * cols, v.begin() + (rows - 1 - r) * cols);
}

void applyFrameFaults(core::Frame& fr, const FaultSet& f) {
  const int rows = fr.eogm.spec.rows, cols = fr.eogm.spec.cols;
  if (f.grid_mirrored) {
    mirrorRows(fr.eogm.occ, rows, cols);
    mirrorRows(fr.eogm.free, rows, cols);
    for (int r = 0; r < rows / 2; ++r)
      std::swap_ranges(fr.smgm.ids.begin() + r * cols, fr.smgm.ids.begin() + (r + 1) * cols,
                       fr.smgm.ids.begin() + (rows - 1 - r) * cols);
  }
  if (f.semantic_zeroed) std::fill(fr.smgm.ids.begin(), fr.smgm.ids.end(), std::uint8_t{0});
}

core::GridBuilderConfig faultyGridConfig(core::GridBuilderConfig cfg, const FaultSet& f) {
  if (f.temporal_fusion_off) cfg.temporal_fusion = false;
  return cfg;
}

// --------------------------------------------------------------------------------------
// The case simulation and what the pipeline checks measure.

constexpr const char* kEogmStates[] = {"occupied", "free", "unknown", "certain"};
constexpr int kAgentCls = core::kNumAgentClasses;

struct SimStats {
  int frames = 0;
  std::array<double, core::kNumSmgmClasses> points{};  ///< summed counts
  double points_total = 0;
  std::array<double, core::kNumSmgmClasses> cells{};  ///< summed per-frame shares
  std::array<double, 4> states{};                     ///< summed per-frame shares
  std::array<double, kAgentCls + 1> agents{};         ///< summed per-frame counts (last = all)
  std::array<double, kAgentCls + 1> box_known{}, box_occupied{};
  grid::GroundMetrics ground;
  double ground_z_sum = 0, ground_z_count = 0;  ///< z of the points classified ground, inside the grid
  double sim_s = 0, lidar_s = 0, grid_s = 0;
  std::string sim_cache = "off";  ///< off | hit (grids read from --sim-cache) | written

  /// What is measured on the clouds (not on the frames): stored beside cached grids.
  json cloudJson() const {
    return {{"points", points},
            {"points_total", points_total},
            {"ground_tp", ground.tp},
            {"ground_fp", ground.fp},
            {"ground_fn", ground.fn},
            {"ground_tn", ground.tn},
            {"ground_ignored", ground.ignored},
            {"ground_z_sum", ground_z_sum},
            {"ground_z_count", ground_z_count}};
  }
  void cloudFromJson(const json& j) {
    points = j.at("points").get<std::array<double, core::kNumSmgmClasses>>();
    points_total = j.at("points_total").get<double>();
    ground.tp = j.at("ground_tp").get<std::uint64_t>();
    ground.fp = j.at("ground_fp").get<std::uint64_t>();
    ground.fn = j.at("ground_fn").get<std::uint64_t>();
    ground.tn = j.at("ground_tn").get<std::uint64_t>();
    ground.ignored = j.at("ground_ignored").get<std::uint64_t>();
    ground_z_sum = j.at("ground_z_sum").get<double>();
    ground_z_count = j.at("ground_z_count").get<double>();
  }

  json toJson() const {
    json j;
    j["frames"] = frames;
    json p = json::object(), c = json::object(), s = json::object(), a = json::object(), o = json::object();
    for (int k = 0; k < core::kNumSmgmClasses; ++k) {
      const std::string n(core::smgmClassName(static_cast<core::SmgmClass>(k)));
      p[n] = points_total > 0 ? points[k] / points_total : 0.0;
      c[n] = frames ? cells[k] / frames : 0.0;
    }
    for (int k = 0; k < 4; ++k) s[kEogmStates[k]] = frames ? states[k] / frames : 0.0;
    for (int k = 0; k <= kAgentCls; ++k) {
      const std::string n =
          k == kAgentCls ? "all" : std::string(core::agentClassName(static_cast<core::AgentClass>(k)));
      a[n] = frames ? agents[k] / frames : 0.0;
      o[n] = box_known[k] > 0 ? json(box_occupied[k] / box_known[k]) : json(nullptr);
      o[n + "_observed_cells"] = box_known[k];
    }
    j["points_share"] = p;
    j["cells_share"] = c;
    j["eogm_states_share"] = s;
    j["agents_per_frame"] = a;
    j["agent_occupancy"] = o;
    j["ground_removal"] = {{"precision", ground.precision()},
                           {"recall", ground.recall()},
                           {"height", ground_z_count > 0 ? json(ground_z_sum / ground_z_count) : json(nullptr)},
                           {"tp", ground.tp},
                           {"fp", ground.fp},
                           {"fn", ground.fn},
                           {"tn", ground.tn}};
    j["stage_seconds"] = {{"sim", sim_s}, {"lidar", lidar_s}, {"grid", grid_s}};
    j["sim_cache"] = sim_cache;
    return j;
  }
};

/// Box cells of an agent record whose centre lies inside the (un-margined) box.
template <typename F>
void forBoxCells(const core::GridSpec& spec, const core::AgentRecord& a, F&& f) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double hl = 0.5 * a.length, hw = 0.5 * a.width;
  const double r = std::hypot(hl, hw);
  const auto lo = spec.cell(a.x - r, a.y + r), hi = spec.cell(a.x + r, a.y - r);
  const int r0 = lo ? lo->row : 0, c0 = lo ? lo->col : 0;
  const int r1 = hi ? hi->row : spec.rows - 1, c1 = hi ? hi->col : spec.cols - 1;
  for (int row = std::max(0, r0); row <= std::min(spec.rows - 1, r1); ++row)
    for (int col = std::max(0, c0); col <= std::min(spec.cols - 1, c1); ++col) {
      const auto p = spec.cellCentre(row, col);
      const double dx = p.x() - a.x, dy = p.y() - a.y;
      const double u = c * dx + s * dy, v = -s * dx + c * dy;
      if (std::fabs(u) <= hl && std::fabs(v) <= hw) f(spec.index(row, col));
    }
}

void addFrameStats(SimStats& st, const core::Frame& fr) {
  const std::size_t n = fr.eogm.occ.size();
  std::array<std::size_t, core::kNumSmgmClasses> cls{};
  for (auto id : fr.smgm.ids) ++cls[std::min<std::size_t>(id, core::kNumSmgmClasses - 1)];
  for (int k = 0; k < core::kNumSmgmClasses; ++k) st.cells[k] += static_cast<double>(cls[k]) / static_cast<double>(n);
  std::array<std::size_t, 4> states{};
  for (std::size_t i = 0; i < n; ++i) {
    const float p = fr.eogm.pOcc(i);
    if (p >= 0.85f)
      ++states[0];
    else if (p < 0.20f)
      ++states[1];
    else
      ++states[2];
    // Settled by fusion: a single measurement gives at most 0.95, two fused ones more.
    if ((p >= 0.85f || p < 0.20f) && std::max(fr.eogm.occ[i], fr.eogm.free[i]) > 0.96f) ++states[3];
  }
  for (int k = 0; k < 3; ++k) st.states[k] += static_cast<double>(states[k]) / static_cast<double>(n);
  const std::size_t known = states[0] + states[1];
  st.states[3] += known ? static_cast<double>(states[3]) / static_cast<double>(known) : 0.0;
  const auto& spec = fr.eogm.spec;
  for (const auto& a : fr.agents) {
    // The ego's own box holds the ego-frame origin: skip it.
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    if (std::fabs(c * -a.x + s * -a.y) <= 0.5 * a.length && std::fabs(-s * -a.x + c * -a.y) <= 0.5 * a.width) continue;
    if (std::fabs(a.x) > 0.5 * spec.extentX() || std::fabs(a.y) > 0.5 * spec.extentY()) continue;
    const int k = static_cast<int>(a.cls);
    st.agents[k] += 1;
    st.agents[kAgentCls] += 1;
    forBoxCells(spec, a, [&](std::size_t i) {
      const float p = fr.eogm.pOcc(i);
      if (std::fabs(p - 0.5f) <= 0.1f) return;  // unknown: occluded or unseen
      st.box_known[k] += 1;
      st.box_known[kAgentCls] += 1;
      if (p > 0.5f) {
        st.box_occupied[k] += 1;
        st.box_occupied[kAgentCls] += 1;
      }
    });
  }
  ++st.frames;
}

struct SimOutput {
  core::ScenarioConfig scenario;
  std::uint64_t seed = 0;
  std::vector<core::Frame> frames;
  SimStats stats;
  std::string digest;
};

std::string framesDigest(const std::vector<core::Frame>& frames) {
  io::Sha256 h;
  for (const auto& f : frames) {
    h.update(f.eogm.occ.data(), f.eogm.occ.size() * sizeof(float));
    h.update(f.eogm.free.data(), f.eogm.free.size() * sizeof(float));
    h.update(f.smgm.ids.data(), f.smgm.ids.size());
    h.update(f.dynamic_mask.data(), f.dynamic_mask.size());
    h.updateValue(f.ego_pose.x);
    h.updateValue(f.ego_pose.y);
    h.updateValue(f.ego_pose.yaw);
  }
  return h.hex();
}

// --------------------------------------------------------------------------------------
// Simulation cache (`--sim-cache DIR`): the grids of a case's healthy simulation, reused
// by runs whose planted faults act after the grid builder (semantic_zeroed,
// grid_mirrored, untrained_model). Faults on the clouds or in the builder re-simulate.

bool reusesSimulation(const FaultSet& f) {
  return f.mount_height_offset == 0.0 && !f.pedestrians_as_others && !f.temporal_fusion_off;
}

void hashNamedFiles(const json& j, std::vector<fs::path>& files) {
  std::error_code ec;
  if (j.is_string()) {
    const fs::path p = j.get<std::string>();
    if (p.is_absolute() && fs::is_regular_file(p, ec)) files.push_back(p);
  } else if (j.is_structured()) {
    for (const auto& v : j) hashNamedFiles(v, files);
  }
}

/// Everything the healthy simulation output depends on: this binary (the code), the
/// resolved scenario and the bytes of every file it names (a .sumocfg's folder whole),
/// the seed, the frame count, the sensor and the grid-builder settings.
std::string simCacheKey(const core::ScenarioConfig& sc, std::uint64_t seed, int frames,
                        const core::SensorConfig& sensor, const core::GridBuilderConfig& grid) {
  io::Sha256 h;
  h.updateField("ogmsim regress sim-cache v1");
  h.updateField(io::sha256File(detail::selfExe()));
  const json sj = io::scenarioToJson(sc);
  h.updateField(sj.dump());
  std::vector<fs::path> files;
  hashNamedFiles(sj, files);
  std::error_code ec;
  if (!sc.sumocfg.empty())
    for (const auto& e : fs::directory_iterator(sc.sumocfg.parent_path(), ec))
      if (e.is_regular_file(ec)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  for (const auto& f : files) {
    h.updateField(f.string());
    h.updateField(io::sha256File(f));
  }
  h.updateValue(seed);
  h.updateValue(frames);
  h.updateField(YAML::Dump(io::sensorConfigToYaml(sensor)));
  h.updateField(io::gridBuilderToJson(grid).dump());
  return h.hex();
}

/// Reads a cache entry into `out` (frames, cloud statistics); false when it is missing
/// or unusable (then the case simulates and rewrites it).
bool readSimCache(const fs::path& file, const std::string& key, int frames, SimOutput& out) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;
  try {
    io::GridsFile g = io::readGrids(file);
    const json meta = json::parse(g.attributes.provenance);
    if (meta.at("sim_cache_key").get<std::string>() != key || static_cast<int>(g.frames.size()) != frames) return false;
    out.stats.cloudFromJson(meta.at("cloud_stats"));
    out.frames = std::move(g.frames);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void writeSimCache(const fs::path& file, const std::string& key, const SimOutput& sim, const core::GridSpec& spec) {
  io::GridsAttributes a;
  a.grid = spec;
  a.max_agents = 0;
  for (const auto& f : sim.frames) a.max_agents = std::max(a.max_agents, static_cast<int>(f.agents.size()));
  json meta = provenance();
  meta["sim_cache_key"] = key;
  meta["cloud_stats"] = sim.stats.cloudJson();
  a.provenance = meta.dump();
  a.source = sim.scenario.source.string();
  fs::create_directories(file.parent_path());
  io::AtomicPath ap(file);
  {
    io::GridsWriter w(ap.tmp(), a);
    for (const auto& f : sim.frames) w.append(f);
    w.close();
  }
  ap.commit();
}

/// SUMO -> LiDAR -> grid builder for the case's frames, faults applied between stages;
/// with `cache` (a folder), the healthy grids are read from it or written to it when the
/// faults allow (see above).
SimOutput simulate(const core::CaseConfig& c, const CaseRunOptions& o, const FaultSet& faults,
                   const fs::path& cache = {}) {
  SimOutput out;
  out.scenario = io::loadScenario(c.scenario);
  out.seed = (c.seed ? *c.seed : out.scenario.seed) + o.seed_offset.value_or(0);
  const core::SensorConfig sensor = io::resolveSensorConfig(out.scenario.sensor);
  const core::GridBuilderConfig grid_cfg = faultyGridConfig(io::resolveGridBuilderConfig(out.scenario.grid), faults);

  std::string key;
  fs::path cache_file;
  if (!cache.empty() && reusesSimulation(faults)) {
    key = simCacheKey(out.scenario, out.seed, c.frames, sensor, grid_cfg);
    cache_file = cache / (key + ".h5");
    if (readSimCache(cache_file, key, c.frames, out)) out.stats.sim_cache = "hit";
  }

  if (out.stats.sim_cache != "hit") {
    auto t0 = Clock::now();
    RunnerOptions ro;
    ro.frames = c.frames;
    ro.seed = out.seed;
    ScenarioRunner runner(out.scenario, ro);
    out.stats.sim_s += secondsSince(t0);
    t0 = Clock::now();
    lidar::LidarOptions lo;
    lo.threads = std::max(1, o.threads);
    lidar::Lidar lidar(runner.roadGeometry(), sensor, out.seed, lo);
    grid::GridBuilder builder(grid_cfg);
    out.stats.lidar_s += secondsSince(t0);

    core::WorldState prev;
    bool first = true;
    while (!runner.done()) {
      t0 = Clock::now();
      try {
        runner.next();
      } catch (const core::Error& e) {
        throw core::Error("simulation stopped at frame " + std::to_string(runner.frame()) + " of " +
                          std::to_string(c.frames) + " (seed " + std::to_string(out.seed) + "): " + e.what());
      }
      const core::WorldState& ws = runner.state();
      out.stats.sim_s += secondsSince(t0);
      t0 = Clock::now();
      core::LabeledCloud cloud = lidar.sweep(first ? ws : prev, ws);
      applyCloudFaults(cloud, faults);
      out.stats.lidar_s += secondsSince(t0);
      t0 = Clock::now();
      core::Frame frame = grid::buildFrame(builder, cloud, ws);
      const auto gm = grid::groundMetrics(cloud, builder.groundMask(), &builder.spec());
      out.stats.ground += gm;
      {
        // Where the pipeline believes the ground is: about 0 in the ego frame, whatever the
        // mount (a wrong mount height in the calibration shifts it).
        const auto& gmask = builder.groundMask();
        const double hx = 0.5 * builder.spec().extentX(), hy = 0.5 * builder.spec().extentY();
        for (std::size_t i = 0; i < gmask.size() && i < cloud.size(); ++i)
          if (gmask[i] && std::fabs(cloud.x[i]) < hx && std::fabs(cloud.y[i]) < hy) {
            out.stats.ground_z_sum += cloud.z[i];
            out.stats.ground_z_count += 1;
          }
      }
      const auto& ids = builder.pointSmgm();
      for (auto id : ids) out.stats.points[std::min<std::size_t>(id, core::kNumSmgmClasses - 1)] += 1;
      out.stats.points_total += static_cast<double>(ids.size());
      out.stats.grid_s += secondsSince(t0);
      prev = ws;
      first = false;
      out.frames.push_back(std::move(frame));
    }
    if (!cache_file.empty()) {
      writeSimCache(cache_file, key, out, builder.spec());
      out.stats.sim_cache = "written";
    }
  }

  const auto t0 = Clock::now();
  for (auto& frame : out.frames) {
    applyFrameFaults(frame, faults);
    addFrameStats(out.stats, frame);
  }
  out.stats.grid_s += secondsSince(t0);
  out.digest = framesDigest(out.frames);
  return out;
}

// --------------------------------------------------------------------------------------
// Bounds

/// Applies a check's bounds to `value` (ratios against `ref`, NaN when there is none).
void judge(CheckResult& r, const core::CheckConfig& k, double value, double ref, const std::string& unit = "") {
  r.value = value;
  r.reference = ref;
  r.limit = kNaN;
  if (!std::isfinite(value)) {
    r.pass = false;
    r.error = true;
    if (r.message.empty()) r.message = r.name + ": no value could be measured";
    return;
  }
  std::vector<std::string> bounds;
  auto test = [&](const char* what, double limit, bool is_min, const std::string& label) {
    bounds.push_back(label);
    const bool ok = is_min ? value >= limit : value <= limit;
    if (!ok && r.pass) {
      r.pass = false;
      r.bound = label;
      r.limit = limit;
      r.message = r.name + ": value " + fmt(value) + unit + " " + (is_min ? "below" : "above") + " the bound " + label +
                  " (limit " + fmt(limit) + unit + ")";
    }
    (void)what;
  };
  r.pass = true;
  if (k.min) test("min", *k.min, true, "min " + fmt(*k.min));
  if (k.max) test("max", *k.max, false, "max " + fmt(*k.max));
  if (k.min_ratio || k.max_ratio) {
    if (!std::isfinite(ref)) {
      r.pass = false;
      r.error = true;
      r.message = r.name + ": the " + k.ratio_to + " baseline's value is missing, ratio bounds cannot be checked";
      return;
    }
    if (k.min_ratio)
      test("min_ratio", *k.min_ratio * ref, true,
           "min_ratio " + fmt(*k.min_ratio) + " x " + k.ratio_to + " " + fmt(ref));
    if (k.max_ratio)
      test("max_ratio", *k.max_ratio * ref, false,
           "max_ratio " + fmt(*k.max_ratio) + " x " + k.ratio_to + " " + fmt(ref));
  }
  if (r.pass) {
    std::string all;
    for (const auto& b : bounds) all += (all.empty() ? "" : ", ") + b;
    r.bound = all;
    r.message = r.name + ": value " + fmt(value) + unit + " within " + all;
    // The tightest limit for the record: the first bound.
    if (k.min)
      r.limit = *k.min;
    else if (k.max)
      r.limit = *k.max;
    else if (k.min_ratio)
      r.limit = *k.min_ratio * ref;
    else if (k.max_ratio)
      r.limit = *k.max_ratio * ref;
  }
}

CheckResult errorResult(const core::CheckConfig& k, const std::string& message) {
  CheckResult r;
  r.name = k.name;
  r.type = std::string(io::checkTypeName(k.type));
  r.pass = false;
  r.error = true;
  r.value = r.limit = r.reference = kNaN;
  r.message = message;
  return r;
}

double jsonNum(const json& j) { return j.is_number() ? j.get<double>() : kNaN; }

void pipelineCheck(CheckResult& r, const core::CheckConfig& k, const json& st) {
  switch (k.type) {
    case CheckType::kAgentCount:
      judge(r, k, jsonNum(st["agents_per_frame"][k.cls]), kNaN, " agents/frame");
      break;
    case CheckType::kPoints:
      judge(r, k, jsonNum(st["points_share"][k.cls]), kNaN);
      break;
    case CheckType::kCells: {
      const bool state = st["eogm_states_share"].contains(k.cls);
      judge(r, k, jsonNum(state ? st["eogm_states_share"][k.cls] : st["cells_share"][k.cls]), kNaN);
      break;
    }
    case CheckType::kGroundRemoval:
      judge(r, k, jsonNum(st["ground_removal"][k.quantity]), kNaN);
      break;
    case CheckType::kAgentOccupancy: {
      const double v = jsonNum(st["agent_occupancy"][k.cls]);
      if (!std::isfinite(v)) r.message = r.name + ": no observed cell inside a '" + k.cls + "' box in any frame";
      judge(r, k, v, kNaN);
      break;
    }
    default:
      break;
  }
}

// --------------------------------------------------------------------------------------
// Predictor checks: the case's windows -> dataset -> predict -> evaluate.

double metricValue(const json& m, const core::CheckConfig& k) {
  const json& e = m[k.metric];
  if (k.step == 0) return jsonNum(e["mean"]);
  return jsonNum(e["per_step"][static_cast<std::size_t>(k.step - 1)]);
}

void predictorCheck(CheckResult& r, const core::CheckConfig& k, const json& metrics) {
  const std::string model = k.model.empty() ? "model" : k.model;
  if (!metrics["models"].contains(model)) {
    r = errorResult(k, k.name + ": the report has no model '" + model + "'");
    return;
  }
  const json& m = metrics["models"][model];
  const json* ref = metrics["models"].contains(k.ratio_to) ? &metrics["models"][k.ratio_to] : nullptr;
  if (k.type == CheckType::kMetric) {
    judge(r, k, metricValue(m, k), ref ? metricValue(*ref, k) : kNaN);
    return;
  }
  const auto step = static_cast<std::size_t>(std::lround(k.horizon / 0.1)) - 1;
  auto rate = [&](const json& mm, double& seen) {
    double held = 0;
    seen = 0;
    const json& op = mm["object_persistence"];
    for (auto it = op.begin(); it != op.end(); ++it) {
      if (k.cls != "all" && it.key() != k.cls) continue;
      seen += jsonNum(it.value()["seen"][step]);
      held += jsonNum(it.value()["held"][step]);
    }
    return seen > 0 ? held / seen : kNaN;
  };
  double seen = 0, ref_seen = 0;
  const double v = rate(m, seen);
  const double rv = ref ? rate(*ref, ref_seen) : kNaN;
  if (seen < k.min_seen) {
    r = errorResult(k, k.name + ": only " + fmt(seen) + " moving '" + k.cls + "' objects seen at " + fmt(k.horizon) +
                           " s (min_seen " + std::to_string(k.min_seen) + "): the bound cannot be checked");
    return;
  }
  judge(r, k, v, rv);
  r.message += " (" + fmt(seen) + " moving objects seen)";
}

fs::path resolveModel(const core::SuiteConfig& s, const core::CaseConfig& c, const CaseRunOptions& o) {
  if (auto it = o.models.find(c.model); it != o.models.end()) return it->second;
  if (auto it = s.models.find(c.model); it != s.models.end()) return it->second;
  return c.model;
}

/// The case's windows as the test split of a dataset file.
void writeCaseDataset(const fs::path& file, const SimOutput& sim, const core::CaseConfig& c) {
  const auto source = simulatorFrameSource()();
  io::DatasetAttributes attrs = source->describe(sim.scenario);
  attrs.provenance = provenance().dump();
  io::DatasetWriter w(file, attrs, 1);
  for (int s = 0; s < c.sequences; ++s) {
    core::Sequence seq;
    seq.scenario = sim.scenario.name;
    seq.run_seed = sim.seed;
    seq.start_step = s * c.stride;
    seq.frames.assign(sim.frames.begin() + s * c.stride, sim.frames.begin() + s * c.stride + core::kSequenceLength);
    w.append(io::Split::kTest, seq);
  }
  w.close();
}

/// A freshly initialised model of the checkpoint's type and configuration (the
/// untrained_model fault), seeded differently from the original.
fs::path untrainedCheckpoint(const fs::path& ckpt, const fs::path& out) {
  model::LoadedModel lm = model::loadModel(ckpt);
  core::ModelConfig cfg = lm.model.config();
  cfg.train.seed += 7919;
  model::Model fresh(lm.model.type(), cfg, lm.model.numClasses());
  model::CheckpointMeta meta = lm.meta;
  meta.training = {{"untrained", true}, {"fault", "untrained_model"}};
  model::saveModel(out, fresh, meta, false);
  return out;
}

// --------------------------------------------------------------------------------------
// Golden checks

void goldenGridCheck(CheckResult& r, const core::CheckConfig& k, const FaultSet& faults, const CaseRunOptions& o) {
  const NpyArray actual = syntheticGoldenGrids(k.scene, faults);
  std::error_code ec;
  if (o.update_golden) {
    std::string change = "new";
    if (fs::exists(k.file, ec)) {
      const NpyArray old = readNpy(k.file);
      double maxd = 0;
      std::size_t bad = 0;
      if (old.shape == actual.shape) {
        for (std::size_t i = 0; i < old.data.size(); ++i) {
          const double d = std::fabs(old.data[i] - actual.data[i]);
          maxd = std::max(maxd, d);
          bad += d > k.tolerance;
        }
        change = bad ? fmt(static_cast<double>(bad)) + " values change, largest by " + fmt(maxd) : "unchanged";
      } else {
        change = "shape changes";
      }
    }
    if (o.log) o.log("golden " + k.file.string() + ": " + change);
    fs::create_directories(k.file.parent_path());
    if (change != "unchanged") writeNpy(k.file, actual);
    r.pass = true;
    r.value = 0;
    r.limit = k.tolerance;
    r.bound = "updated";
    r.message = r.name + ": golden file rewritten (" + change + ")";
    return;
  }
  if (!fs::exists(k.file, ec)) {
    r = errorResult(k, r.name + ": golden file " + k.file.string() + " is missing (run with --update-golden)");
    return;
  }
  const NpyArray expected = readNpy(k.file);
  if (expected.shape != actual.shape) {
    r = errorResult(k, r.name + ": golden " + k.file.string() + " has another shape than the grids made now");
    return;
  }
  double maxd = 0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < expected.data.size(); ++i) {
    const double d = std::fabs(static_cast<double>(expected.data[i]) - actual.data[i]);
    if (!(d <= k.tolerance)) ++bad;
    if (d > maxd || std::isnan(d)) maxd = std::isnan(d) ? 1.0 : d;
  }
  const double frac = static_cast<double>(bad) / static_cast<double>(std::max<std::size_t>(1, expected.data.size()));
  r.value = frac;
  r.limit = k.max_bad_fraction;
  r.reference = kNaN;
  r.bound = "share of masses off by > " + fmt(k.tolerance) + " at most " + fmt(k.max_bad_fraction);
  r.pass = frac <= k.max_bad_fraction;
  r.message = r.name + ": " + fmt(frac * 100) + " % of masses off by > " + fmt(k.tolerance) + " (largest " + fmt(maxd) +
              "), bound " + fmt(k.max_bad_fraction * 100) + " %";
  if (!r.pass) {
    const fs::path fd = o.out / "failures";
    fs::create_directories(fd);
    writeNpy(fd / (k.file.stem().string() + ".actual.npy"), actual);
    r.artifacts.push_back("failures/" + k.file.stem().string() + ".actual.npy");
    try {
      // Diff image of the last frame: actual | expected, p(O) colours.
      eval::Renderer ren;
      const std::size_t rows = actual.shape[2], cols = actual.shape[3], cells = rows * cols;
      const std::size_t last = (actual.shape[0] - 1) * 2 * cells;
      const eval::Image a = ren.eogm(actual.data.data() + last, actual.data.data() + last + cells,
                                     static_cast<int>(rows), static_cast<int>(cols), 4);
      const eval::Image e = ren.eogm(expected.data.data() + last, expected.data.data() + last + cells,
                                     static_cast<int>(rows), static_cast<int>(cols), 4);
      const std::string stem = k.file.stem().string() + "_grid";
      eval::writePng(e, fd / (stem + ".png"));
      eval::checkGolden(a, fd / (stem + ".png"), fd, false);
      for (const char* sfx : {".actual.png", ".expected.png", ".diff.png"})
        if (fs::exists(fd / (stem + sfx), ec)) r.artifacts.push_back("failures/" + stem + sfx);
    } catch (const std::exception&) {
      // Images are a courtesy; the numbers above are the verdict.
    }
  }
}

void goldenRenderCheck(CheckResult& r, const core::CheckConfig& k, const CaseRunOptions& o) {
  std::error_code ec;
  if (!fs::exists(k.input, ec)) {
    r = errorResult(k, r.name + ": input grid " + k.input.string() + " is missing");
    return;
  }
  const NpyArray in = readNpy(k.input);
  if (in.shape.size() != 4 || in.shape[1] != 2)
    throw core::Error(k.input.string() + ": input grid must be [F, 2, H, W]");
  const std::size_t frames = in.shape[0], rows = in.shape[2], cols = in.shape[3], cells = rows * cols;
  const int f = k.frame < 0 ? static_cast<int>(frames) - 1 : k.frame;
  if (f < 0 || static_cast<std::size_t>(f) >= frames)
    throw core::Error(r.name + ": frame " + std::to_string(k.frame) + " outside the input's " + std::to_string(frames) +
                      " frames");
  eval::Renderer ren;
  const float* base = in.data.data() + static_cast<std::size_t>(f) * 2 * cells;
  const eval::Image img = ren.eogm(base, base + cells, static_cast<int>(rows), static_cast<int>(cols), k.cell_px);
  if (o.update_golden) {
    std::string change = "new";
    if (fs::exists(k.file, ec)) {
      const auto g = eval::compareImages(img, eval::readPng(k.file));
      change = g.bad_fraction == 0 && !g.size_mismatch ? "unchanged" : g.message;
    }
    if (o.log) o.log("golden " + k.file.string() + ": " + change);
    fs::create_directories(k.file.parent_path());
  }
  if (!o.update_golden && !fs::exists(k.file, ec)) {
    r = errorResult(k, r.name + ": golden image " + k.file.string() + " is missing (run with --update-golden)");
    return;
  }
  const fs::path fd = o.out / "failures";
  fs::create_directories(fd);
  const eval::GoldenResult g = eval::checkGolden(img, k.file, fd, o.update_golden);
  r.pass = g.pass;
  r.value = g.bad_fraction;
  r.limit = eval::GoldenTolerance{}.max_bad_fraction;
  r.reference = kNaN;
  r.bound = "at most 0.1 % of pixels off by > 3 levels, PSNR >= 40 dB";
  r.message = r.name + ": " + g.message;
  if (!g.pass) {
    const std::string stem = k.file.stem().string();
    for (const char* s : {".actual.png", ".expected.png", ".diff.png"})
      if (fs::exists(fd / (stem + s), ec)) r.artifacts.push_back("failures/" + stem + s);
  }
}

std::vector<std::string> childArgs(const core::SuiteConfig& s, const core::CaseConfig& c, const CaseRunOptions& o,
                                   const fs::path& out) {
  std::vector<std::string> a = {(o.binary.empty() ? detail::selfExe() : o.binary).string(),
                                "-q",
                                "regress",
                                s.file.string(),
                                "--case",
                                c.name,
                                "--worker",
                                "--digest-only",
                                "--out",
                                out.string(),
                                "--threads",
                                std::to_string(o.threads)};
  if (o.seed_offset) {
    a.push_back("--seed-offset");
    a.push_back(std::to_string(*o.seed_offset));
  }
  for (const auto& f : o.faults) {
    a.push_back("--inject-fault");
    a.push_back(io::faultToString(f));
  }
  return a;
}

}  // namespace

// ---------------------------------------------------------------------------------------

FaultSet FaultSet::from(const std::vector<core::FaultConfig>& faults) {
  FaultSet f;
  for (const auto& x : faults) {
    if (x.name == "semantic_zeroed")
      f.semantic_zeroed = true;
    else if (x.name == "grid_mirrored")
      f.grid_mirrored = true;
    else if (x.name == "mount_height")
      f.mount_height_offset = x.value;
    else if (x.name == "pedestrians_as_others")
      f.pedestrians_as_others = true;
    else if (x.name == "untrained_model")
      f.untrained_model = true;
    else if (x.name == "temporal_fusion_off")
      f.temporal_fusion_off = true;
    else
      throw core::Error("FaultSet::from : unknown fault '" + x.name + "'");
  }
  return f;
}

bool FaultSet::any() const {
  return semantic_zeroed || grid_mirrored || mount_height_offset != 0.0 || pedestrians_as_others || untrained_model ||
         temporal_fusion_off;
}

NpyArray syntheticGoldenGrids(const std::string& scene, const FaultSet& faults) {
  if (scene != "street") throw core::Error("syntheticGoldenGrids : unknown scene '" + scene + "' (known: street)");
  grid::SyntheticScene base = grid::syntheticStreet();
  base.beams = 32;  // a sparser sensor keeps the check fast; the grid still fills
  base.columns = 1024;
  grid::GridBuilder builder(faultyGridConfig(core::GridBuilderConfig{}, faults));
  const core::GridSpec& spec = builder.spec();
  constexpr int kFrames = 5;
  constexpr double kSpeed = 8.0, kDt = 0.1;  // [m/s], [s]
  NpyArray a;
  a.shape = {kFrames, 2, static_cast<std::size_t>(spec.rows), static_cast<std::size_t>(spec.cols)};
  a.data.reserve(kFrames * 2 * spec.cellCount());
  for (int f = 0; f < kFrames; ++f) {
    // The ego drives along +x: the static scene moves backwards in the ego frame.
    grid::SyntheticScene sc = base;
    const double dx = kSpeed * kDt * f;
    for (auto& b : sc.boxes) b.x -= dx;
    core::LabeledCloud cloud = grid::syntheticSweep(sc);
    applyCloudFaults(cloud, faults);
    builder.addSweep(cloud, core::Pose2{dx, 0.0, 0.0}, static_cast<std::uint64_t>(f));
    core::Frame fr;
    fr.eogm = builder.eogm();
    fr.smgm = builder.smgm();
    applyFrameFaults(fr, faults);
    a.data.insert(a.data.end(), fr.eogm.occ.begin(), fr.eogm.occ.end());
    a.data.insert(a.data.end(), fr.eogm.free.begin(), fr.eogm.free.end());
  }
  return a;
}

CaseResult runCase(const core::SuiteConfig& suite, const std::string& case_name, const CaseRunOptions& o) {
  const auto it =
      std::find_if(suite.cases.begin(), suite.cases.end(), [&](const auto& c) { return c.name == case_name; });
  if (it == suite.cases.end()) throw core::Error(suite.file.string() + ": no case named '" + case_name + "'");
  const core::CaseConfig& c = *it;
  fs::create_directories(o.out);
  io::ensureWritableDir(o.out);
  const auto t_case = Clock::now();

  CaseResult res;
  res.name = c.name;
  res.provenance = provenance();

  std::vector<core::FaultConfig> all_faults = c.faults;
  all_faults.insert(all_faults.end(), o.faults.begin(), o.faults.end());

  // Test hook (tests/pipeline/test_regress_runner.cpp): a case process that dies by a
  // signal, as a SUMO abort would; the suite must report it and run the other cases.
  if (const char* crash = std::getenv("OGM_REGRESS_TEST_ABORT"); crash && c.name == crash) std::abort();

  if (o.digest_only) {
    const FaultSet faults = FaultSet::from(all_faults);
    const SimOutput sim = simulate(c, o, faults);
    writeJson(o.out / "digest.json", {{"digest", sim.digest}, {"frames", sim.frames.size()}, {"seed", sim.seed}});
    return res;
  }

  auto finish = [&] {
    res.seconds = secondsSince(t_case);
    json j = res.toJson();
    j["config"] = io::caseToJson(c);
    json faults = json::array();
    for (const auto& f : all_faults) faults.push_back(io::faultToString(f));
    j["faults"] = faults;
    writeJson(o.out / "result.json", j);
    return res;
  };

  if (!c.error.empty()) {
    core::CheckConfig k;
    k.name = "case";
    k.type = CheckType::kDeterminism;
    CheckResult r = errorResult(k, c.error);
    r.type = "case";
    res.checks.push_back(r);
    return finish();
  }

  FaultSet faults;
  try {
    faults = FaultSet::from(all_faults);
  } catch (const core::Error& e) {
    for (const auto& k : c.checks) res.checks.push_back(errorResult(k, e.what()));
    return finish();
  }

  auto needsSim = [](CheckType t) { return t != CheckType::kGoldenGrid && t != CheckType::kGoldenRender; };
  const bool any_sim = std::any_of(c.checks.begin(), c.checks.end(), [&](const auto& k) { return needsSim(k.type); });

  std::optional<SimOutput> sim;
  std::string sim_error;
  double sim_seconds = 0;
  if (any_sim) {
    const auto t0 = Clock::now();
    try {
      if (o.log) o.log(c.name + ": simulating " + std::to_string(c.frames) + " frames of " + c.scenario.string());
      // A determinism case always simulates: its second run must not read the first's grids.
      const bool any_det = std::any_of(c.checks.begin(), c.checks.end(),
                                       [](const auto& k) { return k.type == CheckType::kDeterminism; });
      sim = simulate(c, o, faults, any_det ? fs::path{} : o.sim_cache);
      res.seed = sim->seed;
      res.stats["pipeline"] = sim->stats.toJson();
      res.stats["digest"] = sim->digest;
    } catch (const std::exception& e) {
      sim_error = e.what();
    }
    sim_seconds = secondsSince(t0);
  }

  // Predictor: dataset of the case's windows, predict, evaluate (once for all its checks).
  std::optional<json> metrics;
  std::string pred_error;
  double pred_seconds = 0;
  const bool any_pred = std::any_of(c.checks.begin(), c.checks.end(), [](const auto& k) {
    return k.type == CheckType::kMetric || k.type == CheckType::kObjectPersistence;
  });
  if (any_pred && sim) {
    const auto t0 = Clock::now();
    try {
      fs::path ckpt = resolveModel(suite, c, o);
      std::error_code ec;
      if (!fs::is_regular_file(ckpt, ec))
        throw core::Error("model checkpoint " + ckpt.string() + " (model '" + c.model + "') is missing");
      const fs::path work = o.out / "work";
      fs::create_directories(work);
      if (faults.untrained_model) ckpt = untrainedCheckpoint(ckpt, work / "untrained.h5");
      const fs::path data = work / "windows.h5";
      writeCaseDataset(data, *sim, c);
      model::PredictOptions po;
      po.model = ckpt;
      po.data = data;
      po.out = work / "pred.h5";
      po.threads = std::max(1, o.threads);
      po.provenance = provenance();
      model::predictSplit(po);
      metrics = detail::evaluateCase(data, po.out, ckpt.string(), o.out / "report", std::max(1, o.threads),
                                     std::min(2, c.sequences));
      res.stats["report"] = "report/index.html";
      res.stats["model"] = ckpt.string();
    } catch (const std::exception& e) {
      pred_error = e.what();
    }
    pred_seconds = secondsSince(t0);
  }

  // Determinism: the same case in a second process must give the same grids.
  std::optional<std::string> det_digest;
  std::string det_error;
  double det_seconds = 0;
  const bool any_det =
      std::any_of(c.checks.begin(), c.checks.end(), [](const auto& k) { return k.type == CheckType::kDeterminism; });
  if (any_det && sim) {
    const auto t0 = Clock::now();
    try {
      const fs::path dd = o.out / "determinism";
      fs::create_directories(dd);
      const pid_t pid = detail::spawn(childArgs(suite, c, o, dd), dd / "log.txt");
      const detail::ExitInfo ex = detail::waitFor(pid, c.timeout_s);
      if (!ex.exited || ex.code != 0)
        throw core::Error("the second run " + ex.describe() + ": " + detail::tail(dd / "log.txt", 600));
      std::ifstream in(dd / "digest.json");
      det_digest = json::parse(in).at("digest").get<std::string>();
    } catch (const std::exception& e) {
      det_error = e.what();
    }
    det_seconds = secondsSince(t0);
  }

  for (const auto& k : c.checks) {
    CheckResult r;
    r.name = k.name;
    r.type = std::string(io::checkTypeName(k.type));
    r.value = r.limit = r.reference = kNaN;
    const auto t0 = Clock::now();
    try {
      switch (k.type) {
        case CheckType::kAgentCount:
        case CheckType::kPoints:
        case CheckType::kCells:
        case CheckType::kGroundRemoval:
        case CheckType::kAgentOccupancy:
          if (!sim) {
            r = errorResult(k, k.name + ": " + sim_error);
            break;
          }
          pipelineCheck(r, k, res.stats["pipeline"]);
          r.seconds = sim_seconds;
          break;
        case CheckType::kMetric:
        case CheckType::kObjectPersistence:
          if (!sim) {
            r = errorResult(k, k.name + ": " + sim_error);
            break;
          }
          if (!metrics) {
            r = errorResult(k, k.name + ": " + pred_error);
            break;
          }
          predictorCheck(r, k, *metrics);
          r.seconds = pred_seconds;
          break;
        case CheckType::kDeterminism:
          if (!sim) {
            r = errorResult(k, k.name + ": " + sim_error);
            break;
          }
          if (!det_digest) {
            r = errorResult(k, k.name + ": " + det_error);
            break;
          }
          r.pass = *det_digest == sim->digest;
          r.value = r.pass ? 0.0 : 1.0;
          r.limit = 0;
          r.bound = "identical grids (SHA-256 of every frame's eOGM, SMGM, mask and ego pose)";
          r.message = r.pass ? k.name + ": two runs gave identical grids (" + sim->digest.substr(0, 16) + ")"
                             : k.name + ": the second run's grids differ (digest " + det_digest->substr(0, 16) +
                                   " vs " + sim->digest.substr(0, 16) + ")";
          r.seconds = det_seconds;
          break;
        case CheckType::kGoldenGrid:
          goldenGridCheck(r, k, faults, o);
          break;
        case CheckType::kGoldenRender:
          goldenRenderCheck(r, k, o);
          break;
      }
    } catch (const std::exception& e) {
      r = errorResult(k, k.name + ": " + e.what());
    }
    if (r.seconds == 0) r.seconds = secondsSince(t0);
    res.checks.push_back(std::move(r));
  }
  res.stats["stage_seconds"] = {
      {"simulate", sim_seconds}, {"predict_evaluate", pred_seconds}, {"determinism", det_seconds}};
  return finish();
}

// ---------------------------------------------------------------------------------------
// Child processes

namespace detail {

pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string log_s = log.string();
  const pid_t pid = ::fork();
  if (pid < 0) throw core::Error(std::string("regress: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log_s.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(args[0], args.data());
    std::fprintf(stderr, "regress: cannot execute %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

std::string ExitInfo::describe() const {
  if (timed_out) return "timed out (killed)";
  if (exited) return "exit status " + std::to_string(code);
  if (signal) return "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  return "ended";
}

ExitInfo waitFor(pid_t pid, double timeout_s) {
  const auto t0 = Clock::now();
  ExitInfo e;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      if (WIFEXITED(status)) {
        e.exited = true;
        e.code = WEXITSTATUS(status);
      } else if (WIFSIGNALED(status)) {
        e.signal = WTERMSIG(status);
      }
      return e;
    }
    if (r < 0) return e;
    if (secondsSince(t0) > timeout_s) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      e.timed_out = true;
      return e;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::string tail(const fs::path& file, std::size_t max_bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t start = size > max_bytes ? size - max_bytes : 0;
  in.seekg(static_cast<std::streamoff>(start));
  std::string s(size - start, '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

fs::path selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw core::Error("regress: cannot find the running binary (/proc/self/exe)");
  return p;
}

}  // namespace detail

}  // namespace ogm::pipeline
