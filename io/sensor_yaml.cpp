#include "io/sensor_yaml.hpp"

#include "core/error.hpp"
#include "io/yaml.hpp"

namespace ogm::io {

namespace {

void readSwitch(const std::filesystem::path& file, const YAML::Node& node, const char* key, bool& enabled,
                const char* value_key, double& value) {
  const YAML::Node n = node[key];
  if (!n.IsDefined() || n.IsNull()) return;
  if (n.IsScalar()) {  // "dropout: true"
    read(file, node, key, enabled);
    return;
  }
  checkKeys(file, n, std::string("sensor.") + key, {"enabled", value_key});
  read(file, n, "enabled", enabled);
  read(file, n, value_key, value);
}

}  // namespace

core::SensorConfig parseSensorConfig(const YAML::Node& node, const std::filesystem::path& file) {
  if (node.IsScalar()) {
    try {
      return core::sensorPreset(node.Scalar());
    } catch (const core::Error& e) {
      throw core::Error(where(file, node) + ": key 'sensor': " + e.what());
    }
  }
  checkKeys(file, node, "sensor",
            {"preset", "beams", "elevation_max_deg", "elevation_min_deg", "elevations_deg", "columns", "rotation_hz",
             "min_range_m", "max_range_m", "mount", "range_noise", "dropout", "grazing_dropout", "intensity",
             "motion_distortion"});
  core::SensorConfig c;
  std::string preset = "waymo-top";
  read(file, node, "preset", preset);
  try {
    c = core::sensorPreset(preset);
  } catch (const core::Error& e) {
    throw core::Error(where(file, node["preset"]) + ": key 'preset': " + e.what());
  }
  const bool uniform =
      node["beams"].IsDefined() || node["elevation_max_deg"].IsDefined() || node["elevation_min_deg"].IsDefined();
  if (uniform) c.elevations_deg.clear();  // a uniform table replaces the preset's explicit one
  read(file, node, "beams", c.beams);
  read(file, node, "elevation_max_deg", c.elevation_max_deg);
  read(file, node, "elevation_min_deg", c.elevation_min_deg);
  if (node["elevations_deg"].IsDefined()) {
    if (!node["elevations_deg"].IsSequence() || node["elevations_deg"].size() == 0) {
      throw core::Error(where(file, node["elevations_deg"]) +
                        ": key 'elevations_deg' must be a non-empty list of degrees");
    }
    read(file, node, "elevations_deg", c.elevations_deg);
  }
  read(file, node, "columns", c.columns);
  read(file, node, "rotation_hz", c.rotation_hz);
  read(file, node, "min_range_m", c.min_range_m);
  read(file, node, "max_range_m", c.max_range_m);
  if (const YAML::Node m = node["mount"]; m.IsDefined() && !m.IsNull()) {
    checkKeys(file, m, "sensor.mount", {"x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"});
    read(file, m, "x", c.mount.x);
    read(file, m, "y", c.mount.y);
    read(file, m, "z", c.mount.z);
    read(file, m, "roll_deg", c.mount.roll_deg);
    read(file, m, "pitch_deg", c.mount.pitch_deg);
    read(file, m, "yaw_deg", c.mount.yaw_deg);
  }
  readSwitch(file, node, "range_noise", c.range_noise, "stddev_m", c.range_noise_stddev_m);
  readSwitch(file, node, "dropout", c.dropout, "rate", c.dropout_rate);
  readSwitch(file, node, "grazing_dropout", c.grazing_dropout, "angle_deg", c.grazing_angle_deg);
  read(file, node, "intensity", c.intensity_model);
  read(file, node, "motion_distortion", c.motion_distortion);
  try {
    core::validateSensorConfig(c);
  } catch (const core::Error& e) {
    throw core::Error(where(file, node) + ": " + e.what());
  }
  return c;
}

core::SensorConfig loadSensorConfig(const std::filesystem::path& file) {
  const YAML::Node root = loadYamlFile(file);
  if (root.IsMap() && root["sensor"].IsDefined()) {
    checkKeys(file, root, "root", {"sensor"});
    return parseSensorConfig(root["sensor"], file);
  }
  return parseSensorConfig(root, file);
}

core::SensorConfig resolveSensorConfig(const std::string& ref) {
  std::error_code ec;
  if (!ref.empty() && std::filesystem::is_regular_file(ref, ec)) return loadSensorConfig(ref);
  const std::filesystem::path p(ref);
  if (p.extension() == ".yaml" || p.extension() == ".yml" || ref.find('/') != std::string::npos) {
    throw core::Error(ref + ": sensor configuration file not found");
  }
  return core::sensorPreset(ref.empty() ? "waymo-top" : ref);
}

YAML::Node sensorConfigToYaml(const core::SensorConfig& c) {
  YAML::Node n;
  n["preset"] = c.preset;
  if (c.elevations_deg.empty()) {
    n["beams"] = c.beams;
    n["elevation_max_deg"] = c.elevation_max_deg;
    n["elevation_min_deg"] = c.elevation_min_deg;
  } else {
    n["elevations_deg"] = c.elevations_deg;
  }
  n["columns"] = c.columns;
  n["rotation_hz"] = c.rotation_hz;
  n["min_range_m"] = c.min_range_m;
  n["max_range_m"] = c.max_range_m;
  n["mount"]["x"] = c.mount.x;
  n["mount"]["y"] = c.mount.y;
  n["mount"]["z"] = c.mount.z;
  n["mount"]["roll_deg"] = c.mount.roll_deg;
  n["mount"]["pitch_deg"] = c.mount.pitch_deg;
  n["mount"]["yaw_deg"] = c.mount.yaw_deg;
  n["range_noise"]["enabled"] = c.range_noise;
  n["range_noise"]["stddev_m"] = c.range_noise_stddev_m;
  n["dropout"]["enabled"] = c.dropout;
  n["dropout"]["rate"] = c.dropout_rate;
  n["grazing_dropout"]["enabled"] = c.grazing_dropout;
  n["grazing_dropout"]["angle_deg"] = c.grazing_angle_deg;
  n["intensity"] = c.intensity_model;
  n["motion_distortion"] = c.motion_distortion;
  return n;
}

}  // namespace ogm::io
