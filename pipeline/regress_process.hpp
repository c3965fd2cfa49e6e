#pragma once
// Internal to pipeline/regress*.cpp: child processes for cases (fork + exec of the
// ogmsim binary, output into a log file, killed with its process group on timeout).
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ogm::pipeline::detail {

/// Starts `argv` (argv[0] = the program path) with stdout and stderr appended to `log`,
/// in its own process group. Throws core::Error if fork fails.
pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log);

/// Outcome of a finished child.
struct ExitInfo {
  bool exited = false;  ///< normal exit (then `code`)
  int code = 0;
  int signal = 0;  ///< killed by this signal
  bool timed_out = false;
  std::string describe() const;  ///< "exit status 1", "killed by signal 11 (Segmentation fault)", "timed out after N s"
};

/// Wait for `pid`, killing its process group after `timeout_s`.
ExitInfo waitFor(pid_t pid, double timeout_s);

/// The last `max_bytes` of a text file ("" if missing).
std::string tail(const std::filesystem::path& file, std::size_t max_bytes = 4000);

/// The running binary (/proc/self/exe).
std::filesystem::path selfExe();

}  // namespace ogm::pipeline::detail

#include <nlohmann/json.hpp>

namespace ogm::pipeline::detail {

/// `evaluate` of one prediction file (report name "model") plus the baselines on the test
/// split of `data`, report into `out`; returns metrics.json. In its own translation unit:
/// core/config/eval.hpp and core/config/scenario.hpp cannot meet in one.
nlohmann::json evaluateCase(const std::filesystem::path& data, const std::filesystem::path& pred,
                            const std::string& source, const std::filesystem::path& out, int threads,
                            int qualitative_cases);

}  // namespace ogm::pipeline::detail
