// `ogmsim validate FILE...`: parse and check scenario files (and .sumocfg) without running them.
#include <yaml-cpp/yaml.h>

#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/scenario_yaml.hpp"

namespace ogm::app {
namespace {

/// A suite file (a top-level `cases` key) rather than a scenario.
bool isSuite(const std::string& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file);
    return root.IsMap() && root["cases"].IsDefined();
  } catch (const std::exception&) {
    return false;
  }
}

std::string describe(const core::ScenarioConfig& c) {
  if (!c.sumocfg.empty()) return "SUMO configuration " + c.sumocfg.string();
  std::string ego = c.ego.mode == core::EgoMode::kAuto ? "auto"
                    : c.ego.mode == core::EgoMode::kId ? "id " + c.ego.id
                                                       : "route";
  return "scenario '" + c.name + "': network " + std::string(io::networkKindName(c.network.kind)) + ", " +
         std::to_string(c.demand.flows.size()) + " flows, " + std::to_string(c.demand.route_files.size()) +
         " route files, ego " + ego + ", " + std::to_string(c.frames()) + " frames";
}

const bool registered = registerCommand(
    {"validate", "Parse and check scenario files (or .sumocfg) without running them", 90, [](CLI::App& sub) -> Runner {
       auto files = std::make_shared<std::vector<std::string>>();
       sub.add_option("files", *files, "Scenario YAML or .sumocfg files")->required();
       return [files] {
         int bad = 0;
         for (const auto& f : *files) {
           if (isSuite(f)) {
             std::cerr << "ogmsim validate: " << f
                       << ": suite files are not supported yet (the regression stage is not built)\n";
             ++bad;
             continue;
           }
           try {
             const auto cfg = io::loadScenario(f);
             std::cout << f << ": ok (" << describe(cfg) << ")\n";
           } catch (const core::Error& e) {
             std::cerr << "ogmsim validate: " << e.what() << "\n";
             ++bad;
           }
         }
         return bad ? 2 : 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
