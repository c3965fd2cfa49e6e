#pragma once
// Subcommand registry: each cmd_*.cpp registers itself, so adding a subcommand
// touches one file. apps/ holds no logic a test would want: that lives in pipeline/.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ogm::app {

/// Runs the parsed subcommand; returns the process exit code.
using Runner = std::function<int()>;

struct CommandSpec {
  std::string name;
  std::string description;
  int order = 0;  ///< position in --help
  /// Adds options to `sub` (bound to state it owns) and returns the runner.
  std::function<Runner(CLI::App& sub)> setup;
};

/// Called from a static initialiser in each cmd_*.cpp; returns true.
bool registerCommand(CommandSpec spec);
std::vector<CommandSpec>& commands();

}  // namespace ogm::app
