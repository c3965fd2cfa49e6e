#include "sim/network.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

extern char** environ;

namespace ogm::sim {
namespace fs = std::filesystem;
using core::Error;

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void fnv(std::uint64_t& h, const std::string& s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  h ^= 0xff;  // separator
  h *= 1099511628211ULL;
}

/// Run `argv`, stdout+stderr into `log`; returns the exit status (-1 if it could not start).
int runTool(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string firstErrorLine(const std::string& log) {
  std::istringstream in(log);
  std::string line, first;
  while (std::getline(in, line)) {
    if (line.rfind("Error", 0) == 0) return line;
    if (first.empty() && !line.empty() && line.rfind("Warning", 0) != 0) first = line;
  }
  return first.empty() ? "no output" : first;
}

}  // namespace

fs::path networkCacheDir() {
  fs::path dir;
  if (const char* c = std::getenv("OGM_CACHE_DIR"); c && *c) {
    dir = fs::path(c) / "nets";
  } else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    dir = fs::path(x) / "ogmsim" / "nets";
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    dir = fs::path(h) / ".cache" / "ogmsim" / "nets";
  } else {
    dir = fs::temp_directory_path() / "ogmsim-cache" / "nets";
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw Error("networkCacheDir() : cannot create network cache '" + dir.string() + "'");
  return dir;
}

std::vector<std::string> networkCommand(const core::NetworkConfig& n, std::uint64_t seed) {
  using K = core::NetworkKind;
  std::vector<std::string> cmd;
  switch (n.kind) {
    case K::kFile:
      return {};
    case K::kPlain:
      cmd = {OGM_NETCONVERT, "--node-files", n.nodes.string(), "--edge-files", n.edges.string()};
      if (!n.connections.empty()) {
        cmd.push_back("--connection-files");
        cmd.push_back(n.connections.string());
      }
      break;
    case K::kGrid:
      cmd = {OGM_NETGENERATE,          "--grid",           "--grid.x-number",
             std::to_string(n.grid_x), "--grid.y-number",  std::to_string(n.grid_y),
             "--grid.length",          num(n.grid_length), "--grid.attach-length",
             num(n.attach_length)};
      break;
    case K::kSpider:
      cmd = {OGM_NETGENERATE,          "--spider",
             "--spider.arm-number",    std::to_string(n.spider_arms),
             "--spider.circle-number", std::to_string(n.spider_circles),
             "--spider.space-radius",  num(n.spider_radius)};
      break;
    case K::kRandom:
      cmd = {OGM_NETGENERATE,
             "--rand",
             "--rand.iterations",
             std::to_string(n.random_iterations),
             "--seed",
             std::to_string(seed % 2147483647ULL)};
      break;
  }
  if (n.kind != K::kPlain) {
    cmd.insert(cmd.end(), {"--default.lanenumber", std::to_string(n.lanes), "--default.speed", num(n.speed)});
    if (n.perturb_z > 0) {
      // Fixed generator seed: the elevation profile is part of the network, not of the traffic.
      cmd.insert(cmd.end(), {"--perturb-z", num(n.perturb_z)});
      if (n.kind != K::kRandom) cmd.insert(cmd.end(), {"--seed", "1"});
    }
  }
  if (n.sidewalks) cmd.push_back("--sidewalks.guess");
  if (n.crossings) cmd.push_back("--crossings.guess");
  if (n.bike_lanes) cmd.push_back("--bikelanes.guess");
  // SUMO's default threshold (250 km/h of incoming lane speeds) leaves one-lane 50 km/h
  // crossings unsignalised; 40 m/s signals every 4-way and T-junction of such streets.
  if (n.traffic_lights) cmd.insert(cmd.end(), {"--tls.guess", "--tls.guess.threshold", "40"});
  if (n.roundabouts) cmd.push_back("--roundabouts.guess");
  cmd.insert(cmd.end(), {"--xml-validation", "never", "--no-turnarounds.except-deadend"});
  cmd.insert(cmd.end(), n.extra_args.begin(), n.extra_args.end());
  return cmd;
}

std::string networkHash(const core::NetworkConfig& n, std::uint64_t seed) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const auto& a : networkCommand(n, seed)) fnv(h, a);
  for (const fs::path* p : {&n.nodes, &n.edges, &n.connections}) {
    if (!p->empty()) fnv(h, readFile(*p));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

fs::path buildNetwork(const core::NetworkConfig& n, std::uint64_t seed) {
  std::error_code ec;
  if (n.kind == core::NetworkKind::kFile) {
    if (!fs::is_regular_file(n.file, ec))
      throw Error("buildNetwork() : network file '" + n.file.string() + "' not found");
    return n.file;
  }
  const fs::path dir = networkCacheDir();
  const std::string stem = std::string(n.kind == core::NetworkKind::kPlain ? "plain-" : "gen-") + networkHash(n, seed);
  const fs::path out = dir / (stem + ".net.xml");
  if (fs::is_regular_file(out, ec) && fs::file_size(out, ec) > 0) return out;

  const std::string unique = std::to_string(::getpid()) + "-" + std::to_string(reinterpret_cast<std::uintptr_t>(&n));
  const fs::path tmp = dir / ("." + stem + ".tmp-" + unique + ".net.xml");
  const fs::path log = dir / ("." + stem + ".tmp-" + unique + ".log");
  auto cmd = networkCommand(n, seed);
  cmd.insert(cmd.end(), {"--output-file", tmp.string()});
  const int rc = runTool(cmd, log);
  const std::string text = readFile(log);
  fs::remove(log, ec);
  const std::string tool = fs::path(cmd[0]).filename().string();
  if (rc != 0 || !fs::is_regular_file(tmp, ec)) {
    fs::remove(tmp, ec);
    const std::string input =
        n.kind == core::NetworkKind::kPlain ? " (" + n.nodes.string() + ", " + n.edges.string() + ")" : "";
    throw Error("buildNetwork() : " + tool + " failed" + input + ": " + firstErrorLine(text));
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    if (!fs::is_regular_file(out)) throw Error("buildNetwork() : cannot store network in cache '" + out.string() + "'");
  }
  return out;
}

}  // namespace ogm::sim
