// `ogmsim validate FILE...`: parse and check scenario files (and .sumocfg) without running them.
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/scenario_yaml.hpp"
#include "io/suite_yaml.hpp"
#include "pipeline/regress.hpp"

namespace ogm::app {
namespace {

/// A suite: parse it and check every case's files (pipeline::validateSuite); returns 1 if bad.
int validateSuiteFile(const std::string& file) {
  try {
    const auto suite = io::loadSuite(file);
    const auto problems = pipeline::validateSuite(suite);
    for (const auto& p : problems) std::cerr << "ogmsim validate: " << file << ": " << p << "\n";
    if (!problems.empty()) return 1;
    std::size_t checks = 0;
    for (const auto& c : suite.cases) checks += c.checks.size();
    std::cout << file << ": ok (suite '" << suite.name << "': " << suite.cases.size() << " cases, " << checks
              << " checks)\n";
    return 0;
  } catch (const core::Error& e) {
    std::cerr << "ogmsim validate: " << e.what() << "\n";
    return 1;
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
       sub.add_option("files", *files, "Scenario YAML, .sumocfg or suite YAML files")->required();
       return [files] {
         int bad = 0;
         for (const auto& f : *files) {
           if (io::isSuiteFile(f)) {
             bad += validateSuiteFile(f);
             continue;
           }
           try {
             const auto cfg = io::loadScenario(f);
             io::checkScenarioSettings(cfg);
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
