#pragma once
// YAML form of core::SensorConfig (docs/LIDAR.md):
//
//   sensor:
//     preset: waymo-top          # start from a preset (default waymo-top), then override:
//     beams: 64                  # uniform table ...
//     elevation_max_deg: 2.4
//     elevation_min_deg: -17.6
//     elevations_deg: [...]      # ... or an explicit table (overrides the three above)
//     columns: 2650
//     rotation_hz: 10            # must be 10
//     min_range_m: 0.3
//     max_range_m: 75
//     mount: {x: 0, y: 0, z: 2.1, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}
//     range_noise: {enabled: false, stddev_m: 0.02}
//     dropout: {enabled: false, rate: 0.05}
//     grazing_dropout: {enabled: false, angle_deg: 80}
//     intensity: true
//     motion_distortion: false
//
// Unknown keys are errors naming file, line and key; the result is validated.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "core/config/sensor.hpp"

namespace ogm::io {

/// Parse a `sensor:` mapping (the node itself, not its parent). A scalar node names a
/// preset ("sensor: hdl-64e"). Throws core::Error "FILE:LINE: ..." naming the key.
core::SensorConfig parseSensorConfig(const YAML::Node& node, const std::filesystem::path& file);
/// Load a file whose root is either a sensor mapping or holds one under `sensor:`.
core::SensorConfig loadSensorConfig(const std::filesystem::path& file);
/// A scenario's `sensor:` reference: a YAML file (loadSensorConfig) or a preset name
/// (empty = waymo-top). Throws core::Error naming the reference if it is neither.
core::SensorConfig resolveSensorConfig(const std::string& ref);
/// The YAML form of a configuration (every key written; parseSensorConfig reads it back).
YAML::Node sensorConfigToYaml(const core::SensorConfig& cfg);

}  // namespace ogm::io
