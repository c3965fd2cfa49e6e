#include "pipeline/grid_kitti.hpp"

#include <algorithm>
#include <deque>
#include <fstream>

#include "core/config/sensor.hpp"
#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/atomic.hpp"
#include "io/dataset.hpp"
#include "io/grid_builder_yaml.hpp"
#include "io/kitti.hpp"
#include "io/yaml.hpp"
#include "pipeline/grid_stage.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::FineClass;

namespace {

RawLabelMap emptyMap(std::string name) {
  RawLabelMap m;
  m.name = std::move(name);
  m.fine.assign(65536, static_cast<std::uint16_t>(FineClass::kUndefined));
  m.moving.assign(65536, 0);
  return m;
}

std::uint16_t id(FineClass c) { return static_cast<std::uint16_t>(c); }

}  // namespace

std::vector<std::uint8_t> RawLabelMap::apply(core::LabeledCloud& cloud) const {
  std::vector<std::uint8_t> mv(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint16_t raw = cloud.label[i];
    mv[i] = moving[raw];
    cloud.label[i] = fine[raw];
  }
  return mv;
}

RawLabelMap ogmsimLabelMap() {
  RawLabelMap m = emptyMap("ogmsim");
  for (int i = 0; i < core::kNumFineClasses; ++i) m.fine[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(i);
  return m;
}

RawLabelMap semanticKittiLabelMap() {
  RawLabelMap m = emptyMap("semantickitti");
  const std::pair<int, FineClass> table[] = {
      {0, FineClass::kUndefined},      {1, FineClass::kUndefined},    {10, FineClass::kCar},
      {11, FineClass::kBicycle},       {13, FineClass::kBus},         {15, FineClass::kMotorcycle},
      {16, FineClass::kOtherVehicle},  {18, FineClass::kTruck},       {20, FineClass::kOtherVehicle},
      {30, FineClass::kPedestrian},    {31, FineClass::kBicyclist},   {32, FineClass::kMotorcyclist},
      {40, FineClass::kRoad},          {44, FineClass::kRoad},        {48, FineClass::kSidewalk},
      {49, FineClass::kOtherGround},   {50, FineClass::kBuilding},    {51, FineClass::kBuilding},
      {52, FineClass::kBuilding},      {60, FineClass::kLaneMarker},  {70, FineClass::kVegetation},
      {71, FineClass::kTreeTrunk},     {72, FineClass::kWalkable},    {80, FineClass::kPole},
      {81, FineClass::kSign},          {99, FineClass::kUndefined},   {252, FineClass::kCar},
      {253, FineClass::kBicyclist},    {254, FineClass::kPedestrian}, {255, FineClass::kMotorcyclist},
      {256, FineClass::kOtherVehicle}, {257, FineClass::kBus},        {258, FineClass::kTruck},
      {259, FineClass::kOtherVehicle},
  };
  for (const auto& [raw, f] : table) m.fine[static_cast<std::size_t>(raw)] = id(f);
  for (int raw = 252; raw <= 259; ++raw) m.moving[static_cast<std::size_t>(raw)] = 1;
  return m;
}

RawLabelMap loadLabelMap(const fs::path& file) {
  const YAML::Node root = io::loadYamlFile(file);
  io::checkKeys(file, root, "label map", {"map", "moving"});
  RawLabelMap m = emptyMap(file.string());
  const YAML::Node map = root["map"];
  if (!map.IsDefined() || !map.IsMap())
    throw Error(io::where(file, root) + ": label map needs a 'map' of raw id: class");
  for (const auto& kv : map) {
    int raw = -1;
    try {
      raw = kv.first.as<int>();
    } catch (const YAML::Exception&) {
    }
    if (raw < 0 || raw > 65535) {
      throw Error(io::where(file, kv.first) + ": raw label id '" + kv.first.Scalar() + "' outside [0, 65535]");
    }
    const auto f = core::fineClassFromName(kv.second.as<std::string>());
    if (!f)
      throw Error(io::where(file, kv.second) + ": unknown class '" + kv.second.Scalar() + "' (use fine class names)");
    m.fine[static_cast<std::size_t>(raw)] = id(*f);
  }
  if (const YAML::Node mv = root["moving"]; mv.IsDefined()) {
    if (!mv.IsSequence()) throw Error(io::where(file, mv) + ": 'moving' must be a list of raw ids");
    for (const auto& v : mv) {
      const int raw = v.as<int>();
      if (raw < 0 || raw > 65535) throw Error(io::where(file, v) + ": raw label id outside [0, 65535]");
      m.moving[static_cast<std::size_t>(raw)] = 1;
    }
  }
  return m;
}

RawLabelMap resolveLabelMap(const std::string& spec, const fs::path& dir) {
  if (spec == "ogmsim") return ogmsimLabelMap();
  if (spec == "semantickitti") return semanticKittiLabelMap();
  if (!spec.empty()) {
    if (!fs::exists(spec)) {
      throw Error("--labels '" + spec + "' is neither 'ogmsim', 'semantickitti' nor an existing label-map file");
    }
    return loadLabelMap(spec);
  }
  // Auto: look at a labels.yaml beside the sweeps (or one folder up, as in
  // SemanticKITTI's dataset/sequences/NN layout with the config beside it).
  for (const fs::path& p : {dir / "labels.yaml", dir.parent_path() / "labels.yaml"}) {
    if (!fs::exists(p)) continue;
    const YAML::Node root = io::loadYamlFile(p);
    const YAML::Node labels = root["labels"];
    if (root["name"].IsDefined() && root["name"].as<std::string>("") == "ogmsim") return ogmsimLabelMap();
    bool above = false, ego = false;
    if (labels.IsMap()) {
      for (const auto& kv : labels) {
        const int raw = kv.first.as<int>(-1);
        above = above || raw >= core::kNumFineClasses;
        ego = ego || (raw == 23 && kv.second.as<std::string>("") == "ego");
      }
    }
    if (ego && !above) return ogmsimLabelMap();
    if (above) return semanticKittiLabelMap();
  }
  return fs::exists(dir / "ogmsim.yaml") ? ogmsimLabelMap() : semanticKittiLabelMap();
}

GridKittiResult runGridKitti(const GridKittiOptions& o) {
  if (o.out.empty()) throw Error("grid: --out FILE.h5 is required");
  if (o.stride <= 0) throw Error("grid: --stride " + std::to_string(o.stride) + " must be positive");
  if (o.mount_height && !(*o.mount_height > 0.0 && *o.mount_height < 10.0)) {
    throw Error("grid: --mount-height " + std::to_string(*o.mount_height) + " m outside (0, 10)");
  }
  const io::Split split = io::splitFromName(o.split);
  std::optional<core::SensorMount> mount;
  if (o.mount_height) {
    core::SensorMount m;
    m.z = *o.mount_height;
    mount = m;
  }
  io::KittiReader reader(o.kitti, mount);
  const RawLabelMap labels = resolveLabelMap(o.labels, o.kitti);
  const core::GridBuilderConfig cfg = io::resolveGridBuilderConfig(o.grid);
  std::size_t n = reader.size();
  if (o.max_frames > 0) n = std::min(n, static_cast<std::size_t>(o.max_frames));

  io::ensureWritableDir(fs::absolute(o.out).parent_path());
  io::AtomicPath out(fs::absolute(o.out));
  std::unique_ptr<io::AtomicPath> ds_path;
  std::unique_ptr<io::DatasetWriter> ds;
  if (!o.dataset.empty()) {
    ds_path = std::make_unique<io::AtomicPath>(fs::absolute(o.dataset));
    io::DatasetAttributes a;
    a.grid = cfg.grid;
    a.sensor_preset = reader.sensor() ? reader.sensor()->preset : "kitti";
    a.grid_config = io::gridBuilderToJson(cfg).dump();
    a.provenance = provenance().dump();
    a.generation = nlohmann::json{
        {"source", fs::absolute(o.kitti).string()},
        {"labels", labels.name},
        {"stride", o.stride},
        {"split",
         o.split}}.dump();
    ds = std::make_unique<io::DatasetWriter>(ds_path->tmp(), a);
  }

  GridStage stage(cfg, out.tmp(), fs::absolute(o.kitti).string(), reader.hasLabels());
  std::deque<core::Frame> window;
  std::size_t windows = 0;
  std::vector<double> ms;
  const std::string name = "kitti:" + fs::absolute(o.kitti).lexically_normal().filename().string();
  for (std::size_t i = 0; i < n; ++i) {
    core::LabeledCloud cloud = reader.read(i);
    const std::vector<std::uint8_t> moving = labels.apply(cloud);
    const core::Frame& f = stage.add(cloud, reader.egoPose(i), static_cast<int>(i), reader.time(i),
                                     reader.hasLabels() ? moving : std::vector<std::uint8_t>{});
    ms.push_back(stage.lastMs());
    if (ds) {
      window.push_back(f);
      if (window.size() > static_cast<std::size_t>(core::kSequenceLength)) window.pop_front();
      const std::size_t first = i + 1 - window.size();
      if (window.size() == static_cast<std::size_t>(core::kSequenceLength) && first % o.stride == 0) {
        core::Sequence seq;
        seq.scenario = name;
        seq.start_step = static_cast<int>(first);
        seq.frames.assign(window.begin(), window.end());
        ds->append(split, seq);
        ++windows;
      }
    }
    if (o.progress) o.progress(i, n);
  }
  stage.finish();
  out.commit();
  if (ds) {
    ds->close();
    ds_path->commit();
  }
  GridKittiResult r;
  r.frames = n;
  r.windows = windows;
  r.summary = stage.summary();
  r.summary["labels"] = labels.name;
  r.summary["labelled"] = reader.hasLabels();
  if (!ms.empty()) {
    std::vector<double> s = ms;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    r.summary["timing_ms"] = {{"grid", s[s.size() / 2]}};
  }
  r.summary["windows"] = windows;
  return r;
}

}  // namespace ogm::pipeline
