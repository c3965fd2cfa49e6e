#include "core/config/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "core/error.hpp"

namespace ogm::core {
namespace {

// Velodyne VLP-32C factory vertical angles [deg], by laser id (VLP-32C user manual,
// "Laser ID / vertical angle" table). Non-uniform: dense around the horizon.
const std::vector<double> kVlp32cAngles = {-25.0,  -1.0,  -1.667, -15.639, -11.31, 0.0,   -0.667, -8.843,
                                           -7.254, 0.333, -0.333, -6.148,  -5.333, 1.333, 0.667,  -4.0,
                                           -4.667, 1.667, 1.0,    -3.667,  -3.333, 3.333, 2.333,  -2.667,
                                           -3.0,   7.0,   4.667,  -2.333,  -2.0,   15.0,  10.333, -1.333};

// Velodyne HDL-64E S2 (KITTI): upper block of 32 lasers from +2.0 deg at 1/3 deg spacing,
// lower block of 32 from -8.83 deg at 1/2 deg spacing (down to -24.33 deg).
std::vector<double> hdl64eAngles() {
  std::vector<double> a;
  for (int i = 0; i < 32; ++i) a.push_back(2.0 - i / 3.0);
  for (int i = 0; i < 32; ++i) a.push_back(-8.83 - 0.5 * i);
  return a;
}

template <typename T>
std::string str(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::vector<std::string> sensorPresetNames() { return {"waymo-top", "hdl-64e", "vlp-32c", "os1-64"}; }

SensorConfig sensorPreset(std::string_view name) {
  SensorConfig c;  // defaults are waymo-top
  c.preset = std::string(name);
  if (name == "waymo-top") {
    // Waymo Open Dataset top LiDAR: 64 beams over +2.4 .. -17.6 deg, 2650 columns, 75 m.
    return c;
  }
  if (name == "hdl-64e") {
    c.beams = 64;
    c.elevations_deg = hdl64eAngles();
    c.columns = 2083;  // ~1.33 M points/s at 10 Hz -> 0.173 deg azimuth step
    c.max_range_m = 120.0;
    c.min_range_m = 0.9;
    c.mount.z = 1.73;  // KITTI's Velodyne height
    return c;
  }
  if (name == "vlp-32c") {
    c.beams = 32;
    c.elevations_deg = kVlp32cAngles;
    c.columns = 1800;  // 0.2 deg at 10 Hz
    c.max_range_m = 200.0;
    c.min_range_m = 0.5;
    return c;
  }
  if (name == "os1-64") {
    // Ouster OS1-64 (Rev 6/7): 45 deg uniform vertical field of view, 1024 x 10 Hz mode.
    c.beams = 64;
    c.elevation_max_deg = 22.5;
    c.elevation_min_deg = -22.5;
    c.columns = 1024;
    c.max_range_m = 120.0;
    c.min_range_m = 0.5;
    return c;
  }
  std::string known;
  for (const auto& n : sensorPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("sensorPreset(...) : unknown sensor preset '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<double> beamElevationsDeg(const SensorConfig& cfg) {
  std::vector<double> e = cfg.elevations_deg;
  if (e.empty()) {
    const int n = std::max(cfg.beams, 0);
    for (int i = 0; i < n; ++i) {
      e.push_back(n == 1 ? cfg.elevation_max_deg
                         : cfg.elevation_max_deg + (cfg.elevation_min_deg - cfg.elevation_max_deg) * i / (n - 1));
    }
  }
  std::sort(e.begin(), e.end(), std::greater<double>());
  return e;
}

int raysPerSweep(const SensorConfig& cfg) { return static_cast<int>(beamElevationsDeg(cfg).size()) * cfg.columns; }

void validateSensorConfig(const SensorConfig& c) {
  auto fail = [](const std::string& key, const std::string& value, const std::string& why) {
    throw Error("SensorConfig: '" + key + "' = " + value + ": " + why);
  };
  auto finite = [&](const char* key, double v) {
    if (!std::isfinite(v)) fail(key, str(v), "must be a finite number");
  };
  if (c.elevations_deg.empty()) {
    if (c.beams < 1) fail("beams", str(c.beams), "a sensor needs at least one beam");
    if (c.beams > 1024) fail("beams", str(c.beams), "more than 1024 beams is not supported");
    finite("elevation_max_deg", c.elevation_max_deg);
    finite("elevation_min_deg", c.elevation_min_deg);
    if (c.elevation_min_deg > c.elevation_max_deg) {
      fail("elevation_min_deg", str(c.elevation_min_deg),
           "must not be above elevation_max_deg (" + str(c.elevation_max_deg) + ")");
    }
  } else if (c.elevations_deg.size() > 1024) {
    fail("elevations_deg", str(c.elevations_deg.size()) + " entries", "more than 1024 beams is not supported");
  }
  for (double e : beamElevationsDeg(c)) {
    if (!std::isfinite(e) || e <= -90.0 || e >= 90.0) fail("elevations_deg", str(e), "must lie in (-90, 90) deg");
  }
  if (c.columns < 1 || c.columns > 65535) fail("columns", str(c.columns), "must lie in [1, 65535]");
  if (!(c.rotation_hz == 10.0)) {
    fail("rotation_hz", str(c.rotation_hz), "only 10 Hz is supported (one sweep per 10 Hz simulation frame)");
  }
  finite("min_range_m", c.min_range_m);
  finite("max_range_m", c.max_range_m);
  if (c.min_range_m < 0.0) fail("min_range_m", str(c.min_range_m), "must not be negative");
  if (c.max_range_m <= 0.0) fail("max_range_m", str(c.max_range_m), "must be positive");
  if (c.max_range_m <= c.min_range_m) {
    fail("max_range_m", str(c.max_range_m), "must exceed min_range_m (" + str(c.min_range_m) + ")");
  }
  for (auto [key, v] : {std::pair<const char*, double>{"mount.x", c.mount.x},
                        {"mount.y", c.mount.y},
                        {"mount.z", c.mount.z},
                        {"mount.roll_deg", c.mount.roll_deg},
                        {"mount.pitch_deg", c.mount.pitch_deg},
                        {"mount.yaw_deg", c.mount.yaw_deg}}) {
    finite(key, v);
  }
  if (c.mount.z <= 0.0) fail("mount.z", str(c.mount.z), "the sensor must be above the ground");
  if (!std::isfinite(c.range_noise_stddev_m) || c.range_noise_stddev_m < 0.0) {
    fail("range_noise_stddev_m", str(c.range_noise_stddev_m), "must be a non-negative number");
  }
  if (!(c.dropout_rate >= 0.0 && c.dropout_rate <= 1.0))
    fail("dropout_rate", str(c.dropout_rate), "must lie in [0, 1]");
  if (!(c.grazing_angle_deg > 0.0 && c.grazing_angle_deg < 90.0)) {
    fail("grazing_angle_deg", str(c.grazing_angle_deg), "must lie in (0, 90) deg");
  }
}

}  // namespace ogm::core
