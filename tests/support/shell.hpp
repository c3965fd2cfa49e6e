#pragma once
// Test helpers shared by the end-to-end tests: run a command line with its stdout and
// stderr captured, run the real ogmsim binary (targets that define OGMSIM_BIN), count
// lines, read a whole file.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace ogm_test {

struct ShellResult {
  int code;         ///< exit status, -1 when the command did not exit normally
  std::string out;  ///< stdout and stderr, interleaved
};

/// Run `cmd` through /bin/sh with stderr folded into stdout.
inline ShellResult shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed: " + cmd};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

#ifdef OGMSIM_BIN
/// The real ogmsim binary with `args`, `env` (e.g. "OGM_X=1") prefixed to the command.
inline ShellResult runOgmsim(const std::string& args, const std::string& env = "") {
  return shell(env + " " + std::string(OGMSIM_BIN) + " " + args);
}
#endif

inline int countLines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

inline std::string slurp(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace ogm_test

namespace ogm_test {

/// Write `text` to `name` in the temporary directory; returns the path.
inline std::filesystem::path writeTmp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

/// The message of the exception of type E that `fn` throws; "" when it throws none.
template <typename E, typename F>
std::string messageOf(F&& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace ogm_test
