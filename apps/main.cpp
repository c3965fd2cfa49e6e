// ogmsim: the command line over pipeline/, predictor/ and eval/.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <map>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::app {

std::vector<CommandSpec>& commands() {
  static std::vector<CommandSpec> c;
  return c;
}

bool registerCommand(CommandSpec spec) {
  commands().push_back(std::move(spec));
  return true;
}

}  // namespace ogm::app

int main(int argc, char** argv) {
  using namespace ogm;
  auto logger = spdlog::stderr_color_mt("ogmsim");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");

  CLI::App app{"ogmsim: simulation-driven test harness for semantic occupancy-grid prediction", "ogmsim"};
  app.set_help_all_flag("--help-all", "Expand all subcommands' help");
  bool version = false, quiet = false, verbose = false;
  app.add_flag("--version", version, "Print ogmsim's version and the SUMO, Embree, Mesa and LibTorch versions");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors on stderr");
  app.add_flag("-v,--verbose", verbose, "Debug output on stderr");

  auto& specs = app::commands();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  std::map<CLI::App*, app::Runner> runners;
  for (auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    runners[sub] = spec.setup(*sub);
  }
  app.require_subcommand(0, 1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "ogmsim: " << e.what() << " (see --help)\n";
    return 2;
  }

  if (quiet) spdlog::set_level(spdlog::level::warn);
  if (verbose) spdlog::set_level(spdlog::level::debug);

  if (version) {
    std::cout << pipeline::versionText();
    return 0;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const core::Error& e) {
      std::cerr << "ogmsim " << sub->get_name() << ": " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "ogmsim " << sub->get_name() << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cout << app.help();
  return 2;
}
