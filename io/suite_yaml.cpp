#include "io/suite_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "io/yaml.hpp"

namespace ogm::io {
namespace fs = std::filesystem;
using core::CheckConfig;
using core::CheckType;

namespace {

struct TypeName {
  CheckType type;
  const char* name;
};
constexpr TypeName kTypes[] = {
    {CheckType::kMetric, "metric"},
    {CheckType::kObjectPersistence, "object_persistence"},
    {CheckType::kAgentCount, "agent_count"},
    {CheckType::kPoints, "points"},
    {CheckType::kCells, "cells"},
    {CheckType::kGroundRemoval, "ground_removal"},
    {CheckType::kAgentOccupancy, "agent_occupancy"},
    {CheckType::kGoldenGrid, "golden_grid"},
    {CheckType::kGoldenRender, "golden_render"},
    {CheckType::kDeterminism, "determinism"},
};

const std::set<std::string> kSmgmNames = {
    "unobserved", "car",        "other_vehicle", "bicyclist",          "pedestrian",  "traffic_object",
    "building",   "vegetation", "road",          "undrivable_surface", "ego_vehicle", "others"};
const std::set<std::string> kEogmStates = {"occupied", "free", "unknown", "certain"};
const std::set<std::string> kAgentNames = {"all", "car", "other_vehicle", "bicyclist", "pedestrian"};

std::string join(const std::set<std::string>& s) {
  std::string r;
  for (const auto& e : s) r += (r.empty() ? "" : ", ") + e;
  return r;
}

fs::path resolve(const fs::path& base, const std::string& p) {
  const fs::path q(p);
  return q.is_absolute() ? q.lexically_normal() : (base / q).lexically_normal();
}

/// A bound value: a finite number.
std::optional<double> readBound(const fs::path& file, const YAML::Node& m, const char* key) {
  double v = 0;
  if (!read(file, m, key, v)) return std::nullopt;
  if (!std::isfinite(v)) throw core::Error(where(file, m[key]) + ": bound '" + key + "' must be a finite number");
  return v;
}

/// `ratio_to`: the non-learned reference of a predictor check's ratio bounds.
void readRatioTo(const fs::path& file, const YAML::Node& n, CheckConfig& c) {
  if (!read(file, n, "ratio_to", c.ratio_to)) return;
  static const std::set<std::string> known = {"persistence", "constant_velocity", "ego_motion_persistence"};
  if (!known.count(c.ratio_to))
    throw core::Error(where(file, n["ratio_to"]) + ": unknown ratio_to '" + c.ratio_to + "' (known: " + join(known) +
                      ")");
  if (!c.min_ratio && !c.max_ratio)
    throw core::Error(where(file, n["ratio_to"]) + ": ratio_to without min_ratio or max_ratio");
}

CheckConfig parseCheck(const fs::path& file, const fs::path& base, const YAML::Node& n) {
  if (!n.IsMap()) throw core::Error(where(file, n) + ": a check must be a mapping with a 'type'");
  CheckConfig c;
  c.line = n.Mark().line + 1;
  std::string type;
  if (!read(file, n, "type", type)) throw core::Error(where(file, n) + ": check without 'type'");
  try {
    c.type = checkTypeFromName(type);
  } catch (const core::Error& e) {
    throw core::Error(where(file, n["type"]) + ": " + e.what());
  }
  read(file, n, "name", c.name);
  c.min = readBound(file, n, "min");
  c.max = readBound(file, n, "max");
  c.min_ratio = readBound(file, n, "min_ratio");
  c.max_ratio = readBound(file, n, "max_ratio");
  if (c.min && c.max && *c.min > *c.max)
    throw core::Error(where(file, n) + ": min " + std::to_string(*c.min) + " > max " + std::to_string(*c.max));
  const bool any_bound = c.min || c.max || c.min_ratio || c.max_ratio;
  const bool ratio = c.min_ratio || c.max_ratio;
  auto needBound = [&] {
    if (!any_bound)
      throw core::Error(where(file, n) + ": " + type + " check needs a bound (min, max, min_ratio or max_ratio)");
  };
  auto noRatio = [&] {
    if (ratio)
      throw core::Error(where(file, n) + ": " + type +
                        " check takes absolute bounds only (min_ratio/max_ratio compare with persistence, "
                        "which only predictor checks have)");
  };
  auto clsIn = [&](const std::set<std::string>& allowed, const std::string& what) {
    if (!read(file, n, "class", c.cls)) throw core::Error(where(file, n) + ": " + type + " check needs 'class'");
    if (!allowed.count(c.cls))
      throw core::Error(where(file, n["class"]) + ": unknown " + what + " '" + c.cls + "' (known: " + join(allowed) +
                        ")");
  };
  switch (c.type) {
    case CheckType::kMetric: {
      checkKeys(file, n, "metric check",
                {"type", "name", "metric", "step", "model", "min", "max", "min_ratio", "max_ratio", "ratio_to"});
      if (!read(file, n, "metric", c.metric)) throw core::Error(where(file, n) + ": metric check needs 'metric'");
      if (c.metric != "mse" && c.metric != "is" && c.metric != "dynamic_mse")
        throw core::Error(where(file, n["metric"]) + ": unknown metric '" + c.metric +
                          "' (known: mse, is, dynamic_mse)");
      read(file, n, "step", c.step);
      if (c.step < 0 || c.step > 15)
        throw core::Error(where(file, n["step"]) + ": step " + std::to_string(c.step) + " outside 0..15 (0 = mean)");
      read(file, n, "model", c.model);
      readRatioTo(file, n, c);
      needBound();
      break;
    }
    case CheckType::kObjectPersistence: {
      checkKeys(file, n, "object_persistence check",
                {"type", "name", "class", "horizon", "min_seen", "model", "min", "max", "min_ratio", "max_ratio",
                 "ratio_to"});
      clsIn(kAgentNames, "agent class");
      read(file, n, "horizon", c.horizon);
      const double steps = c.horizon / 0.1;
      if (!(c.horizon >= 0.1 - 1e-9 && c.horizon <= 1.5 + 1e-9) || std::fabs(steps - std::round(steps)) > 1e-6)
        throw core::Error(where(file, n["horizon"]) + ": horizon " + std::to_string(c.horizon) +
                          " s must be a multiple of 0.1 s in 0.1 .. 1.5");
      read(file, n, "min_seen", c.min_seen);
      if (c.min_seen < 1) throw core::Error(where(file, n["min_seen"]) + ": min_seen must be >= 1");
      read(file, n, "model", c.model);
      readRatioTo(file, n, c);
      needBound();
      break;
    }
    case CheckType::kAgentCount:
    case CheckType::kAgentOccupancy: {
      checkKeys(file, n, type + " check", {"type", "name", "class", "min", "max"});
      clsIn(kAgentNames, "agent class");
      needBound();
      noRatio();
      break;
    }
    case CheckType::kPoints: {
      checkKeys(file, n, "points check", {"type", "name", "class", "min", "max"});
      clsIn(kSmgmNames, "SMGM class");
      needBound();
      noRatio();
      break;
    }
    case CheckType::kCells: {
      checkKeys(file, n, "cells check", {"type", "name", "class", "min", "max"});
      std::set<std::string> all = kSmgmNames;
      all.insert(kEogmStates.begin(), kEogmStates.end());
      clsIn(all, "SMGM class or eOGM state");
      needBound();
      noRatio();
      break;
    }
    case CheckType::kGroundRemoval: {
      checkKeys(file, n, "ground_removal check", {"type", "name", "quantity", "min", "max"});
      if (!read(file, n, "quantity", c.quantity) ||
          (c.quantity != "precision" && c.quantity != "recall" && c.quantity != "height"))
        throw core::Error(where(file, n) + ": ground_removal check needs 'quantity: precision', 'recall' or 'height'");
      needBound();
      noRatio();
      break;
    }
    case CheckType::kGoldenGrid: {
      checkKeys(file, n, "golden_grid check", {"type", "name", "scene", "file", "tolerance", "max_bad_fraction"});
      read(file, n, "scene", c.scene);
      if (c.scene != "street")
        throw core::Error(where(file, n["scene"]) + ": unknown synthetic scene '" + c.scene + "' (known: street)");
      std::string f;
      if (!read(file, n, "file", f)) throw core::Error(where(file, n) + ": golden_grid check needs 'file' (.npy)");
      c.file = resolve(base, f);
      read(file, n, "tolerance", c.tolerance);
      read(file, n, "max_bad_fraction", c.max_bad_fraction);
      if (!(c.tolerance >= 0) || !(c.max_bad_fraction >= 0 && c.max_bad_fraction <= 1))
        throw core::Error(where(file, n) + ": tolerance must be >= 0 and max_bad_fraction in [0, 1]");
      break;
    }
    case CheckType::kGoldenRender: {
      checkKeys(file, n, "golden_render check", {"type", "name", "input", "frame", "cell_px", "file"});
      std::string f, in;
      if (!read(file, n, "file", f)) throw core::Error(where(file, n) + ": golden_render check needs 'file' (.png)");
      if (!read(file, n, "input", in)) throw core::Error(where(file, n) + ": golden_render check needs 'input' (.npy)");
      c.file = resolve(base, f);
      c.input = resolve(base, in);
      read(file, n, "frame", c.frame);
      read(file, n, "cell_px", c.cell_px);
      if (c.cell_px < 1 || c.cell_px > 16) throw core::Error(where(file, n["cell_px"]) + ": cell_px must be in 1..16");
      break;
    }
    case CheckType::kDeterminism: {
      checkKeys(file, n, "determinism check", {"type", "name"});
      break;
    }
  }
  if (c.name.empty()) c.name = defaultCheckName(c);
  return c;
}

core::CaseConfig parseCase(const fs::path& file, const fs::path& base, const YAML::Node& n,
                           const core::SuiteConfig& suite, const YAML::Node& defaults) {
  core::CaseConfig c;
  c.line = n.Mark().line + 1;
  if (!n.IsMap()) {
    c.name = "case-line-" + std::to_string(c.line);
    c.error = where(file, n) + ": a case must be a mapping";
    return c;
  }
  read(file, n, "name", c.name);
  if (c.name.empty()) c.name = "case-line-" + std::to_string(c.line);
  try {
    checkKeys(file, n, "case '" + c.name + "'",
              {"name", "scenario", "seed", "frames", "sequences", "stride", "model", "faults", "timeout", "checks"});
    for (char ch : c.name)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
        throw core::Error(where(file, n["name"]) + ": case name '" + c.name +
                          "' may only hold letters, digits, '_' and '-'");
    // Defaults first, then the case's own keys.
    for (const YAML::Node* src : {&defaults, &n}) {
      const YAML::Node& m = *src;
      if (!m.IsDefined() || m.IsNull()) continue;
      std::string s;
      if (read(file, m, "scenario", s)) c.scenario = resolve(base, s);
      std::uint64_t seed = 0;
      if (read(file, m, "seed", seed)) c.seed = seed;
      read(file, m, "frames", c.frames);
      read(file, m, "sequences", c.sequences);
      read(file, m, "stride", c.stride);
      read(file, m, "model", c.model);
      read(file, m, "timeout", c.timeout_s);
      if (m["faults"].IsDefined()) {
        if (!m["faults"].IsSequence()) throw core::Error(where(file, m["faults"]) + ": 'faults' must be a list");
        c.faults.clear();
        for (const auto& f : m["faults"]) {
          try {
            c.faults.push_back(parseFault(f.as<std::string>()));
          } catch (const core::Error& e) {
            throw core::Error(where(file, f) + ": " + e.what());
          }
        }
      }
    }
    if (c.frames < 1 || c.frames > 10000) throw core::Error(where(file, n) + ": frames must be in 1..10000");
    if (c.sequences < 0) throw core::Error(where(file, n) + ": sequences must be >= 0");
    if (c.stride < 1) throw core::Error(where(file, n) + ": stride must be >= 1");
    if (c.timeout_s < 1) throw core::Error(where(file, n) + ": timeout must be >= 1 s");
    if (c.sequences > 0 && (c.sequences - 1) * c.stride + 20 > c.frames)
      throw core::Error(where(file, n) + ": " + std::to_string(c.sequences) + " windows of 20 frames at stride " +
                        std::to_string(c.stride) + " need " + std::to_string((c.sequences - 1) * c.stride + 20) +
                        " frames, the case simulates " + std::to_string(c.frames));
    if (!c.model.empty() && !suite.models.count(c.model)) {
      // Not a suite model name: a checkpoint path.
      c.model = resolve(base, expandEnv(c.model)).string();
    }
    const YAML::Node checks = n["checks"];
    if (!checks.IsDefined() || !checks.IsSequence() || checks.size() == 0)
      throw core::Error(where(file, n) + ": case '" + c.name + "' needs a non-empty 'checks' list");
    std::set<std::string> names;
    for (const auto& cn : checks) {
      CheckConfig ck = parseCheck(file, base, cn);
      if (!names.insert(ck.name).second)
        throw core::Error(where(file, cn) + ": duplicate check name '" + ck.name + "' (set 'name')");
      const bool predictor = ck.type == CheckType::kMetric || ck.type == CheckType::kObjectPersistence;
      if (predictor && (c.sequences < 1 || c.model.empty()))
        throw core::Error(where(file, cn) + ": predictor check '" + ck.name +
                          "' needs the case's 'model' and 'sequences' >= 1");
      c.checks.push_back(std::move(ck));
    }
    const bool needs_sim = std::any_of(c.checks.begin(), c.checks.end(), [](const CheckConfig& k) {
      return k.type != CheckType::kGoldenGrid && k.type != CheckType::kGoldenRender;
    });
    if (needs_sim && c.scenario.empty())
      throw core::Error(where(file, n) + ": case '" + c.name + "' needs 'scenario' (its checks simulate)");
  } catch (const core::Error& e) {
    c.error = e.what();
  }
  return c;
}

}  // namespace

std::string_view checkTypeName(CheckType t) {
  for (const auto& e : kTypes)
    if (e.type == t) return e.name;
  return "unknown";
}

CheckType checkTypeFromName(std::string_view name) {
  for (const auto& e : kTypes)
    if (name == e.name) return e.type;
  std::string known;
  for (const auto& e : kTypes) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw core::Error("unknown check type '" + std::string(name) + "' (known: " + known + ")");
}

std::string defaultCheckName(const CheckConfig& c) {
  const std::string t(checkTypeName(c.type));
  switch (c.type) {
    case CheckType::kMetric:
      return "metric." + c.metric + (c.step ? ".step" + std::to_string(c.step) : std::string()) +
             (c.model.empty() ? "" : "." + c.model);
    case CheckType::kObjectPersistence: {
      char b[32];
      std::snprintf(b, sizeof b, "%.1fs", c.horizon);
      return "persistence." + c.cls + "." + b + (c.model.empty() ? "" : "." + c.model);
    }
    case CheckType::kAgentCount:
      return "agents." + c.cls;
    case CheckType::kAgentOccupancy:
      return "agent_occupancy." + c.cls;
    case CheckType::kPoints:
      return "points." + c.cls;
    case CheckType::kCells:
      return "cells." + c.cls;
    case CheckType::kGroundRemoval:
      return "ground_removal." + c.quantity;
    case CheckType::kGoldenGrid:
      return "golden_grid." + c.file.stem().string();
    case CheckType::kGoldenRender:
      return "golden_render." + c.file.stem().string();
    case CheckType::kDeterminism:
      return "determinism";
  }
  return t;
}

const std::vector<std::string>& faultNames() {
  static const std::vector<std::string> n = {"semantic_zeroed",       "grid_mirrored",   "mount_height",
                                             "pedestrians_as_others", "untrained_model", "temporal_fusion_off"};
  return n;
}

core::FaultConfig parseFault(const std::string& spec) {
  core::FaultConfig f;
  const auto eq = spec.find('=');
  f.name = spec.substr(0, eq);
  bool known = false;
  for (const auto& n : faultNames()) known = known || n == f.name;
  if (!known) {
    std::string list;
    for (const auto& n : faultNames()) list += (list.empty() ? "" : ", ") + n;
    throw core::Error("unknown fault '" + f.name + "' (known: " + list + ")");
  }
  if (f.name == "mount_height") f.value = 0.5;
  if (eq != std::string::npos) {
    if (f.name != "mount_height") throw core::Error("fault '" + f.name + "' takes no value");
    const std::string v = spec.substr(eq + 1);
    char* end = nullptr;
    f.value = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !std::isfinite(f.value))
      throw core::Error("fault '" + spec + "': value '" + v + "' is not a number");
  }
  return f;
}

std::string faultToString(const core::FaultConfig& f) {
  if (f.name != "mount_height") return f.name;
  char b[64];
  std::snprintf(b, sizeof b, "%s=%g", f.name.c_str(), f.value);
  return b;
}

std::string expandEnv(const std::string& s) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s.compare(i, 2, "${") == 0) {
      const auto close = s.find('}', i);
      if (close == std::string::npos) throw core::Error("'" + s + "': unterminated '${'");
      const std::string body = s.substr(i + 2, close - i - 2);
      const auto dflt = body.find(":-");
      const std::string var = body.substr(0, dflt);
      const char* v = std::getenv(var.c_str());
      if (v && *v)
        out += v;
      else if (dflt != std::string::npos)
        out += body.substr(dflt + 2);
      i = close + 1;
    } else {
      out += s[i++];
    }
  }
  return out;
}

bool isSuiteFile(const fs::path& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    return root.IsMap() && root["cases"].IsDefined();
  } catch (const std::exception&) {
    return false;
  }
}

core::SuiteConfig loadSuite(const fs::path& file) {
  const YAML::Node root = loadYamlFile(file);
  if (!root.IsMap()) throw core::Error(file.string() + ": a suite file must be a mapping with 'cases'");
  checkKeys(file, root, "suite", {"name", "description", "models", "defaults", "cases"});
  core::SuiteConfig s;
  s.file = fs::absolute(file).lexically_normal();
  const fs::path base = s.file.parent_path();
  read(file, root, "name", s.name);
  if (s.name.empty()) s.name = file.stem().string();
  read(file, root, "description", s.description);
  if (root["models"].IsDefined()) {
    if (!root["models"].IsMap())
      throw core::Error(where(file, root["models"]) + ": 'models' must map names to checkpoints");
    for (const auto& kv : root["models"]) {
      std::string path;
      try {
        path = kv.second.as<std::string>();
      } catch (const YAML::Exception&) {
        throw core::Error(where(file, kv.second) + ": model '" + kv.first.as<std::string>() + "' must be a path");
      }
      s.models[kv.first.as<std::string>()] = resolve(base, expandEnv(path));
    }
  }
  const YAML::Node defaults = root["defaults"];
  if (defaults.IsDefined() && !defaults.IsNull()) {
    checkKeys(file, defaults, "defaults",
              {"scenario", "seed", "frames", "sequences", "stride", "model", "faults", "timeout"});
  }
  const YAML::Node cases = root["cases"];
  if (!cases.IsDefined() || !cases.IsSequence() || cases.size() == 0)
    throw core::Error(where(file, root) + ": 'cases' must be a non-empty list");
  std::set<std::string> names;
  for (const auto& cn : cases) {
    core::CaseConfig c = parseCase(file, base, cn, s, defaults);
    if (!names.insert(c.name).second) throw core::Error(where(file, cn) + ": duplicate case name '" + c.name + "'");
    s.cases.push_back(std::move(c));
  }
  return s;
}

nlohmann::json caseToJson(const core::CaseConfig& c) {
  nlohmann::json j;
  j["name"] = c.name;
  j["scenario"] = c.scenario.string();
  j["seed"] = c.seed ? nlohmann::json(*c.seed) : nlohmann::json(nullptr);
  j["frames"] = c.frames;
  j["sequences"] = c.sequences;
  j["stride"] = c.stride;
  j["model"] = c.model;
  j["timeout"] = c.timeout_s;
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& f : c.faults) faults.push_back(faultToString(f));
  j["faults"] = faults;
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& k : c.checks) {
    nlohmann::json e;
    e["name"] = k.name;
    e["type"] = std::string(checkTypeName(k.type));
    if (!k.metric.empty()) e["metric"] = k.metric;
    if (k.type == CheckType::kMetric) e["step"] = k.step;
    if (k.type == CheckType::kObjectPersistence) {
      e["horizon"] = k.horizon;
      e["min_seen"] = k.min_seen;
    }
    if (!k.model.empty()) e["model"] = k.model;
    if (!k.cls.empty()) e["class"] = k.cls;
    if (!k.quantity.empty()) e["quantity"] = k.quantity;
    if (k.min) e["min"] = *k.min;
    if (k.max) e["max"] = *k.max;
    if (k.min_ratio) e["min_ratio"] = *k.min_ratio;
    if (k.max_ratio) e["max_ratio"] = *k.max_ratio;
    if (k.ratio_to != "persistence") e["ratio_to"] = k.ratio_to;
    if (!k.file.empty()) e["file"] = k.file.string();
    if (!k.input.empty()) e["input"] = k.input.string();
    if (k.type == CheckType::kGoldenGrid) {
      e["scene"] = k.scene;
      e["tolerance"] = k.tolerance;
      e["max_bad_fraction"] = k.max_bad_fraction;
    }
    if (k.type == CheckType::kGoldenRender) {
      e["frame"] = k.frame;
      e["cell_px"] = k.cell_px;
    }
    checks.push_back(e);
  }
  j["checks"] = checks;
  if (!c.error.empty()) j["error"] = c.error;
  return j;
}

nlohmann::json suiteToJson(const core::SuiteConfig& s) {
  nlohmann::json j;
  j["file"] = s.file.string();
  j["name"] = s.name;
  j["description"] = s.description;
  nlohmann::json m = nlohmann::json::object();
  for (const auto& [k, v] : s.models) m[k] = v.string();
  j["models"] = m;
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& c : s.cases) cases.push_back(caseToJson(c));
  j["cases"] = cases;
  return j;
}

}  // namespace ogm::io
