#include "pipeline/provenance.hpp"

#include "core/build_info.hpp"
#include "eval/version.hpp"
#include "lidar/version.hpp"
#include "predictor/model/version.hpp"
#include "sim/version.hpp"

namespace ogm::pipeline {

const nlohmann::json& provenance() {
  static const nlohmann::json p = [] {
    nlohmann::json j;
    j["ogmsim"] = core::kVersion;
    j["git"] = core::kGitHash;
    j["sumo"] = sim::sumoVersion();
    j["embree"] = lidar::embreeVersion();
    j["mesa"] = eval::mesaVersion().value_or("unavailable");
    j["libtorch"] = model::torchVersion();
    return j;
  }();
  return p;
}

std::string versionText() {
  const auto& p = provenance();
  return "ogmsim " + p["ogmsim"].get<std::string>() + " (git " + p["git"].get<std::string>() + ")\n" + "  SUMO     " +
         p["sumo"].get<std::string>() + "\n" + "  Embree   " + p["embree"].get<std::string>() + "\n" + "  Mesa     " +
         p["mesa"].get<std::string>() + "\n" + "  LibTorch " + p["libtorch"].get<std::string>() + "\n";
}

}  // namespace ogm::pipeline
