#include "io/grid_builder_yaml.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/yaml.hpp"

namespace ogm::io {
namespace {

using core::Error;

void unit(const std::filesystem::path& f, const YAML::Node& m, const char* key, double& out) {
  if (read(f, m, key, out) && !(out >= 0.0 && out <= 1.0)) {
    throw Error(where(f, m[key]) + ": key '" + key + "' = " + std::to_string(out) + " outside [0, 1]");
  }
}
void positive(const std::filesystem::path& f, const YAML::Node& m, const char* key, double& out) {
  if (read(f, m, key, out) && !(out > 0.0 && std::isfinite(out))) {
    throw Error(where(f, m[key]) + ": key '" + key + "' = " + std::to_string(out) + " must be positive");
  }
}
void nonNegative(const std::filesystem::path& f, const YAML::Node& m, const char* key, double& out) {
  if (read(f, m, key, out) && !(out >= 0.0 && std::isfinite(out))) {
    throw Error(where(f, m[key]) + ": key '" + key + "' = " + std::to_string(out) + " must be >= 0");
  }
}
void positiveInt(const std::filesystem::path& f, const YAML::Node& m, const char* key, int& out) {
  if (read(f, m, key, out) && out <= 0) {
    throw Error(where(f, m[key]) + ": key '" + key + "' = " + std::to_string(out) + " must be positive");
  }
}

core::GroundMethod methodFrom(const std::filesystem::path& f, const YAML::Node& n) {
  try {
    return core::groundMethodFromName(n.as<std::string>());
  } catch (const Error& e) {
    throw Error(where(f, n) + ": key 'method': " + e.what());
  }
}

void parseGrid(const std::filesystem::path& f, const YAML::Node& n, core::GridSpec& g) {
  checkKeys(f, n, "grid", {"rows", "cols", "resolution", "extent"});
  positive(f, n, "resolution", g.resolution);
  if (n["extent"].IsDefined()) {
    if (n["rows"].IsDefined() || n["cols"].IsDefined()) {
      throw Error(where(f, n["extent"]) + ": give either 'extent' or 'rows'/'cols' in 'grid', not both");
    }
    double extent = 0;
    positive(f, n, "extent", extent);
    try {
      g = core::GridSpec::fromExtent(extent, extent, g.resolution);
    } catch (const Error& e) {
      throw Error(where(f, n["extent"]) + ": " + e.what());
    }
    return;
  }
  positiveInt(f, n, "rows", g.rows);
  positiveInt(f, n, "cols", g.cols);
}

void parseNoise(const std::filesystem::path& f, const YAML::Node& n, core::SegmentationNoiseConfig& c) {
  checkKeys(f, n, "smgm.noise",
            {"enabled", "seed", "flip_probability", "confusion", "boundary_probability", "boundary_radius"});
  read(f, n, "enabled", c.enabled);
  read(f, n, "seed", c.seed);
  unit(f, n, "flip_probability", c.flip_probability);
  unit(f, n, "boundary_probability", c.boundary_probability);
  nonNegative(f, n, "boundary_radius", c.boundary_radius);
  if (const YAML::Node m = n["confusion"]; m.IsDefined() && !m.IsNull()) {
    if (!m.IsSequence() || m.size() != static_cast<std::size_t>(core::kNumSmgmClasses)) {
      throw Error(where(f, m) + ": key 'confusion' must be a 12 x 12 list of rows (SMGM ids 0..11)");
    }
    c.confusion.clear();
    for (const YAML::Node& row : m) {
      if (!row.IsSequence() || row.size() != static_cast<std::size_t>(core::kNumSmgmClasses)) {
        throw Error(where(f, row) + ": each 'confusion' row must list 12 probabilities");
      }
      double sum = 0;
      for (const YAML::Node& v : row) {
        double p = 0;
        try {
          p = v.as<double>();
        } catch (const YAML::Exception&) {
          throw Error(where(f, v) + ": 'confusion' entry '" + (v.IsScalar() ? v.Scalar() : "") + "' is not a number");
        }
        if (!(p >= 0.0)) throw Error(where(f, v) + ": 'confusion' entry " + std::to_string(p) + " is negative");
        sum += p;
        c.confusion.push_back(p);
      }
      if (std::abs(sum - 1.0) > 1e-6) {
        throw Error(where(f, row) + ": 'confusion' row sums to " + std::to_string(sum) + ", not 1");
      }
    }
  }
}

}  // namespace

core::GridBuilderConfig loadGridBuilderConfig(const std::filesystem::path& f) {
  const YAML::Node root = loadYamlFile(f);
  core::GridBuilderConfig c;
  if (!root.IsDefined() || root.IsNull()) return c;
  checkKeys(f, root, "grid file", {"grid", "measurement", "fusion", "ground", "smgm", "dynamic"});
  if (const YAML::Node n = root["grid"]; n.IsDefined()) parseGrid(f, n, c.grid);
  if (const YAML::Node n = root["measurement"]; n.IsDefined()) {
    checkKeys(f, n, "measurement",
              {"mass_occupied", "mass_free", "mass_ego", "height_limit", "azimuth_bins", "sensor_x", "sensor_y",
               "ego_length", "ego_width"});
    unit(f, n, "mass_occupied", c.mass_occupied);
    unit(f, n, "mass_free", c.mass_free);
    unit(f, n, "mass_ego", c.mass_ego);
    positive(f, n, "height_limit", c.height_limit);
    positiveInt(f, n, "azimuth_bins", c.azimuth_bins);
    if (c.azimuth_bins < 8 || c.azimuth_bins > 65535) {
      throw Error(where(f, n["azimuth_bins"]) + ": key 'azimuth_bins' = " + std::to_string(c.azimuth_bins) +
                  " outside [8, 65535]");
    }
    read(f, n, "sensor_x", c.sensor_x);
    read(f, n, "sensor_y", c.sensor_y);
    nonNegative(f, n, "ego_length", c.ego_length);
    nonNegative(f, n, "ego_width", c.ego_width);
  }
  if (const YAML::Node n = root["fusion"]; n.IsDefined()) {
    checkKeys(f, n, "fusion", {"temporal", "alpha", "keep_conflict"});
    read(f, n, "temporal", c.temporal_fusion);
    unit(f, n, "alpha", c.alpha);
    read(f, n, "keep_conflict", c.keep_conflict);
  }
  if (const YAML::Node n = root["ground"]; n.IsDefined()) {
    checkKeys(f, n, "ground",
              {"method", "sectors", "ring_width", "max_range", "seed_radius", "max_slope", "max_gap", "max_step",
               "point_tolerance", "vertical_spread", "vertical_tolerance", "fixed_height_threshold"});
    auto& g = c.ground;
    if (n["method"].IsDefined()) g.method = methodFrom(f, n["method"]);
    positiveInt(f, n, "sectors", g.sectors);
    positive(f, n, "ring_width", g.ring_width);
    positive(f, n, "max_range", g.max_range);
    nonNegative(f, n, "seed_radius", g.seed_radius);
    nonNegative(f, n, "max_slope", g.max_slope);
    nonNegative(f, n, "max_step", g.max_step);
    nonNegative(f, n, "max_gap", g.max_gap);
    nonNegative(f, n, "point_tolerance", g.point_tolerance);
    nonNegative(f, n, "vertical_tolerance", g.vertical_tolerance);
    nonNegative(f, n, "vertical_spread", g.vertical_spread);
    read(f, n, "fixed_height_threshold", g.fixed_height_threshold);
    if (g.sectors < 3) throw Error(where(f, n["sectors"]) + ": key 'sectors' must be >= 3");
    if (!(g.max_range > g.ring_width)) throw Error(where(f, n) + ": 'max_range' must exceed 'ring_width'");
  }
  if (const YAML::Node n = root["smgm"]; n.IsDefined()) {
    checkKeys(f, n, "smgm", {"ego_footprint", "noise"});
    read(f, n, "ego_footprint", c.smgm_ego_footprint);
    if (const YAML::Node z = n["noise"]; z.IsDefined()) parseNoise(f, z, c.noise);
  }
  if (const YAML::Node n = root["dynamic"]; n.IsDefined()) {
    checkKeys(
        f, n, "dynamic",
        {"vehicle_speed_kmh", "other_speed_kmh", "length_margin", "width_margin", "agents_margin", "point_dilation"});
    auto& d = c.dynamic;
    double kmh = d.vehicle_speed * 3.6;
    nonNegative(f, n, "vehicle_speed_kmh", kmh);
    d.vehicle_speed = kmh / 3.6;
    kmh = d.other_speed * 3.6;
    nonNegative(f, n, "other_speed_kmh", kmh);
    d.other_speed = kmh / 3.6;
    nonNegative(f, n, "length_margin", d.length_margin);
    nonNegative(f, n, "width_margin", d.width_margin);
    nonNegative(f, n, "agents_margin", d.agents_margin);
    read(f, n, "point_dilation", d.point_dilation);
    if (d.point_dilation < 0) throw Error(where(f, n["point_dilation"]) + ": key 'point_dilation' must be >= 0");
  }
  return c;
}

core::GridBuilderConfig resolveGridBuilderConfig(const std::string& ref) {
  if (ref.empty() || ref == "default") return {};
  if (ref == "per-sweep") {
    core::GridBuilderConfig c;
    c.temporal_fusion = false;
    return c;
  }
  const std::filesystem::path p(ref);
  if (p.extension() != ".yaml" && p.extension() != ".yml" && !std::filesystem::exists(p)) {
    throw Error("grid configuration '" + ref + "' is neither a preset (default, per-sweep) nor a YAML file");
  }
  return loadGridBuilderConfig(p);
}

nlohmann::json gridBuilderToJson(const core::GridBuilderConfig& c) {
  nlohmann::json j;
  j["grid"] = {{"rows", c.grid.rows}, {"cols", c.grid.cols}, {"resolution", c.grid.resolution}};
  j["measurement"] = {{"mass_occupied", c.mass_occupied}, {"mass_free", c.mass_free},       {"mass_ego", c.mass_ego},
                      {"height_limit", c.height_limit},   {"azimuth_bins", c.azimuth_bins}, {"sensor_x", c.sensor_x},
                      {"sensor_y", c.sensor_y},           {"ego_length", c.ego_length},     {"ego_width", c.ego_width}};
  j["fusion"] = {{"temporal", c.temporal_fusion}, {"alpha", c.alpha}, {"keep_conflict", c.keep_conflict}};
  const auto& g = c.ground;
  j["ground"] = {{"method", std::string(core::groundMethodName(g.method))},
                 {"sectors", g.sectors},
                 {"ring_width", g.ring_width},
                 {"max_range", g.max_range},
                 {"seed_radius", g.seed_radius},
                 {"max_slope", g.max_slope},
                 {"max_gap", g.max_gap},
                 {"max_step", g.max_step},
                 {"point_tolerance", g.point_tolerance},
                 {"vertical_spread", g.vertical_spread},
                 {"vertical_tolerance", g.vertical_tolerance},
                 {"fixed_height_threshold", g.fixed_height_threshold}};
  nlohmann::json noise = {{"enabled", c.noise.enabled},
                          {"seed", c.noise.seed},
                          {"flip_probability", c.noise.flip_probability},
                          {"boundary_probability", c.noise.boundary_probability},
                          {"boundary_radius", c.noise.boundary_radius}};
  if (!c.noise.confusion.empty()) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < core::kNumSmgmClasses; ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (int k = 0; k < core::kNumSmgmClasses; ++k)
        row.push_back(c.noise.confusion[static_cast<std::size_t>(r * core::kNumSmgmClasses + k)]);
      rows.push_back(row);
    }
    noise["confusion"] = rows;
  } else {
    noise["confusion"] = nullptr;
  }
  j["smgm"] = {{"ego_footprint", c.smgm_ego_footprint}, {"noise", noise}};
  j["dynamic"] = {
      {"vehicle_speed_kmh", c.dynamic.vehicle_speed * 3.6}, {"other_speed_kmh", c.dynamic.other_speed * 3.6},
      {"length_margin", c.dynamic.length_margin},           {"width_margin", c.dynamic.width_margin},
      {"agents_margin", c.dynamic.agents_margin},           {"point_dilation", c.dynamic.point_dilation}};
  return j;
}

}  // namespace ogm::io
