// `ogmsim regress SUITE --out DIR [--junit FILE] [--case NAME]... [--update-golden] [--jobs J]`
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/suite_yaml.hpp"
#include "pipeline/regress.hpp"

namespace ogm::app {
namespace {

struct RegressArgs {
  std::string suite, out, junit;
  std::vector<std::string> cases, faults, models;
  bool update_golden = false, worker = false, digest_only = false;
  int jobs = 1, threads = 1;
  std::uint64_t seed_offset = 0;
  std::filesystem::path sim_cache;
};

std::map<std::string, std::filesystem::path> parseModels(const std::vector<std::string>& specs) {
  std::map<std::string, std::filesystem::path> m;
  for (const auto& s : specs) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
      throw core::Error("--model '" + s + "': expected NAME=CHECKPOINT");
    m[s.substr(0, eq)] = std::filesystem::absolute(s.substr(eq + 1));
  }
  return m;
}

const bool registered = registerCommand(
    {"regress", "Run a regression suite (one process per case); exit 1 if any check fails", 80,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<RegressArgs>();
       sub.add_option("suite", a->suite, "Suite YAML (scenarios/suites/*.yaml; docs/REGRESSION.md)")->required();
       sub.add_option("--out", a->out, "Report folder: index.html, summary.json, summary.md, junit.xml, cases/NAME/")
           ->required();
       sub.add_option("--junit", a->junit, "JUnit XML file (default: OUT/junit.xml)");
       sub.add_option("--case", a->cases, "Run only this case (repeatable)");
       sub.add_flag("--update-golden", a->update_golden,
                    "Rewrite golden files (printing what changes) instead of comparing");
       sub.add_option("--jobs", a->jobs, "Case processes at a time")->check(CLI::PositiveNumber);
       sub.add_option("--threads", a->threads, "CPU threads per case process")->check(CLI::PositiveNumber);
       auto* so = sub.add_option("--seed-offset", a->seed_offset,
                                 "Add this to every case's seed (reruns with other seeds must pass too)");
       sub.add_option("--inject-fault", a->faults,
                      "Plant a fault in every case (repeatable): semantic_zeroed, grid_mirrored, mount_height[=M], "
                      "pedestrians_as_others, untrained_model, temporal_fusion_off (docs/REGRESSION.md)");
       sub.add_option("--model", a->models, "Override a suite model: NAME=CHECKPOINT (repeatable)");
       sub.add_option("--sim-cache", a->sim_cache,
                      "Folder of cached healthy simulations: runs whose faults act after the grid builder "
                      "(semantic_zeroed, grid_mirrored, untrained_model) reuse a case's grids; keyed by this "
                      "binary, the scenario and its files, seed, frames, sensor and grid settings");
       sub.add_flag("--worker", a->worker, "Internal: run one --case in this process")->group("");
       sub.add_flag("--digest-only", a->digest_only, "Internal: with --worker, only simulate and write digest.json")
           ->group("");
       return [a, so] {
         std::vector<core::FaultConfig> faults;
         for (const auto& f : a->faults) faults.push_back(io::parseFault(f));
         const auto models = parseModels(a->models);
         std::optional<std::uint64_t> seed_offset;
         if (so->count() > 0) seed_offset = a->seed_offset;
         if (a->worker) {
           if (a->cases.size() != 1) throw core::Error("--worker needs exactly one --case");
           const core::SuiteConfig suite = io::loadSuite(a->suite);
           pipeline::CaseRunOptions o;
           o.out = a->out;
           o.update_golden = a->update_golden;
           o.threads = a->threads;
           o.seed_offset = seed_offset;
           o.faults = faults;
           o.models = models;
           o.digest_only = a->digest_only;
           o.sim_cache = a->sim_cache;
           o.log = [](const std::string& s) { spdlog::info("{}", s); };
           pipeline::runCase(suite, a->cases.front(), o);
           return 0;
         }
         pipeline::RegressOptions o;
         o.suite = a->suite;
         o.out = a->out;
         o.junit = a->junit;
         o.cases = a->cases;
         o.update_golden = a->update_golden;
         o.jobs = a->jobs;
         o.threads = a->threads;
         o.seed_offset = seed_offset;
         o.faults = faults;
         o.models = models;
         o.sim_cache = a->sim_cache;
         o.log = [](const std::string& s) { spdlog::info("{}", s); };
         const auto r = pipeline::runRegress(o);
         std::cout << pipeline::summaryText(r) << "\n";
         std::cout << "report: " << r.index.string() << "\njunit: " << r.junit.string() << "\n";
         return r.passed() ? 0 : 1;
       };
     }});

}  // namespace
}  // namespace ogm::app
