#pragma once
// LiDAR sensor model configuration: beam table, rotation, range, mount pose on the ego
// and the realism switches. Plain aggregate with defaults (the `waymo-top` preset);
// YAML parsing lives in io/sensor_yaml.hpp, the ray caster in lidar/.
#include <string>
#include <string_view>
#include <vector>

namespace ogm::core {

/// Mount pose of the sensor in the ego frame (origin on the ground under the ego's
/// centre, x forward, y left, z up). Rotations are applied roll (x), pitch (y), yaw (z):
/// R = Rz(yaw) Ry(pitch) Rx(roll).
struct SensorMount {
  double x = 0.0;          ///< [m]
  double y = 0.0;          ///< [m]
  double z = 2.1;          ///< height of the optical centre above the ground [m]
  double roll_deg = 0.0;   ///< [deg]
  double pitch_deg = 0.0;  ///< [deg]
  double yaw_deg = 0.0;    ///< [deg]
};

struct SensorConfig {
  std::string preset = "waymo-top";  ///< name of the preset this configuration started from

  // Beam table. If `elevations_deg` is non-empty it is used as is (any order; rings are
  // numbered from the top beam down); otherwise `beams` beams are spread uniformly over
  // [elevation_min_deg, elevation_max_deg].
  int beams = 64;                      ///< number of beams (uniform table) [-]
  double elevation_max_deg = 2.4;      ///< top beam [deg], positive up
  double elevation_min_deg = -17.6;    ///< bottom beam [deg]
  std::vector<double> elevations_deg;  ///< explicit table [deg] (overrides the three above)

  int columns = 2650;         ///< azimuth columns per rotation [-]
  double rotation_hz = 10.0;  ///< rotation rate [Hz]; must be 10 (one sweep per 10 Hz frame)
  double min_range_m = 0.3;   ///< returns closer than this are dropped [m]
  double max_range_m = 75.0;  ///< no return beyond this [m]

  SensorMount mount;

  // Realism switches (each off/on).
  bool range_noise = false;            ///< Gaussian range noise
  double range_noise_stddev_m = 0.02;  ///< its standard deviation [m]
  bool dropout = false;                ///< random drop-out of returns
  double dropout_rate = 0.05;          ///< probability that a return is dropped [0, 1]
  bool grazing_dropout = false;        ///< drop returns at grazing incidence
  double grazing_angle_deg = 80.0;     ///< incidence angle (from the normal) where drop-out starts; the
                                       ///< drop probability rises linearly to 1 at 90 deg [deg]
  bool intensity_model = true;         ///< intensity = per-class reflectivity x cos(incidence); off: 0
  bool motion_distortion = false;      ///< rolling sweep over [t - 100 ms, t) (see docs/LIDAR.md)
};

/// Names of the presets: "waymo-top" (default), "hdl-64e", "vlp-32c", "os1-64".
std::vector<std::string> sensorPresetNames();
/// A preset by name; throws core::Error naming the value and the known presets.
SensorConfig sensorPreset(std::string_view name);
/// The beam elevations [deg] sorted from the top beam (ring 0) down.
std::vector<double> beamElevationsDeg(const SensorConfig& cfg);
/// Number of rays per sweep: beams x columns.
int raysPerSweep(const SensorConfig& cfg);
/// Throws core::Error naming the offending key and value ("SensorConfig: 'columns' = 0 ...")
/// if the configuration is unusable: no beams, non-positive columns, a rotation rate other
/// than 10 Hz, negative or inverted ranges, rates outside [0, 1], non-finite values.
void validateSensorConfig(const SensorConfig& cfg);

}  // namespace ogm::core
