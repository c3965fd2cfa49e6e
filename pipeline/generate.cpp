#include "pipeline/generate.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/hash.hpp"
#include "io/scenario_yaml.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::string runName(const RunPlan& plan, const PlannedRun& r, std::uint64_t seed) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run-%06d", r.slot);
  return std::string(buf) + "_" + plan.input.scenarios[static_cast<std::size_t>(r.scenario)].name + "_s" +
         std::to_string(seed);
}

std::string partName(int slot) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run-%06d.h5", slot);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Plan

std::uint64_t RunPlan::runSeed(int slot, int attempt) const {
  const std::uint64_t h =
      splitmix64(splitmix64(input.seed) ^ splitmix64(0x5107ULL + static_cast<std::uint64_t>(slot) * 1000003ULL +
                                                     static_cast<std::uint64_t>(attempt)));
  return 1 + h % 2147483646ULL;
}

std::array<std::size_t, 3> RunPlan::windowsPerSplit() const {
  std::array<std::size_t, 3> n{};
  for (const auto& r : runs) n[static_cast<int>(r.split)] += r.window_starts.size();
  return n;
}

std::size_t RunPlan::windows() const {
  std::size_t n = 0;
  for (const auto& r : runs) n += r.window_starts.size();
  return n;
}

std::size_t RunPlan::frames() const {
  std::size_t n = 0;
  for (const auto& r : runs) n += static_cast<std::size_t>(r.frames);
  return n;
}

std::vector<int> RunPlan::shardSlots(int index, int count) const {
  std::vector<int> s;
  for (const auto& r : runs) {
    if (r.slot % count == index) s.push_back(r.slot);
  }
  return s;
}

nlohmann::json RunPlan::toJson() const {
  nlohmann::json j;
  nlohmann::json sc = nlohmann::json::array();
  for (const auto& s : input.scenarios) {
    sc.push_back({{"name", s.name}, {"max_frames", s.max_frames}, {"test_only", s.test_only}});
  }
  j["scenarios"] = sc;
  j["sequences"] = input.sequences;
  j["seed"] = input.seed;
  j["stride"] = input.stride;
  j["sequence_length"] = input.sequence_length;
  j["fractions"] = input.fractions;
  // Redundant with the inputs (makePlan recomputes it) but handy to read.
  nlohmann::json runs_j = nlohmann::json::array();
  for (const auto& r : runs) {
    runs_j.push_back({{"scenario", input.scenarios[static_cast<std::size_t>(r.scenario)].name},
                      {"split", std::string(io::splitName(r.split))},
                      {"frames", r.frames},
                      {"windows", r.window_starts.size()}});
  }
  j["runs"] = runs_j;
  return j;
}

RunPlan RunPlan::fromJson(const nlohmann::json& j) {
  try {
    PlanInput in;
    for (const auto& s : j.at("scenarios")) {
      in.scenarios.push_back(
          {s.at("name").get<std::string>(), s.at("max_frames").get<int>(), s.at("test_only").get<bool>()});
    }
    in.sequences = j.at("sequences").get<int>();
    in.seed = j.at("seed").get<std::uint64_t>();
    in.stride = j.at("stride").get<int>();
    in.sequence_length = j.at("sequence_length").get<int>();
    in.fractions = j.at("fractions").get<std::array<double, 3>>();
    RunPlan p = makePlan(in);
    if (j.contains("runs") && j["runs"].size() != p.runs.size()) {
      throw core::Error("RunPlan::fromJson(...) : recorded plan has " + std::to_string(j["runs"].size()) +
                        " runs, recomputed plan " + std::to_string(p.runs.size()));
    }
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(std::string("RunPlan::fromJson(...) : malformed plan (") + e.what() + ")");
  }
}

RunPlan makePlan(const PlanInput& in) {
  if (in.scenarios.empty()) throw core::Error("makePlan(...) : no scenarios");
  if (in.sequences < 1) throw core::Error("makePlan(...) : --sequences " + std::to_string(in.sequences) + " < 1");
  if (in.stride < 1) throw core::Error("makePlan(...) : --stride " + std::to_string(in.stride) + " < 1");
  if (in.sequence_length < 1)
    throw core::Error("makePlan(...) : sequence length " + std::to_string(in.sequence_length) + " < 1");
  std::set<std::string> names;
  for (const auto& s : in.scenarios) {
    if (!names.insert(s.name).second) throw core::Error("makePlan(...) : two scenarios named '" + s.name + "'");
    if (s.max_frames < in.sequence_length) {
      throw core::Error("makePlan(...) : scenario '" + s.name + "' records " + std::to_string(s.max_frames) +
                        " frames per run, fewer than one " + std::to_string(in.sequence_length) + "-frame sequence");
    }
  }
  for (double f : in.fractions) {
    if (!(f >= 0.0)) throw core::Error("makePlan(...) : split fraction " + std::to_string(f) + " < 0");
  }
  const double fsum = in.fractions[0] + in.fractions[1] + in.fractions[2];
  if (!(fsum > 0.0)) throw core::Error("makePlan(...) : split fractions sum to 0");

  // Windows per split: 0.7 / 0.15 / 0.15, every split >= 1 once 3 windows are asked for.
  const int n = in.sequences;
  std::array<int, 3> count{};
  if (n >= 3) {
    count[1] = std::max(1, static_cast<int>(std::lround(in.fractions[1] / fsum * n)));
    count[2] = std::max(1, static_cast<int>(std::lround(in.fractions[2] / fsum * n)));
    count[0] = n - count[1] - count[2];
    if (count[0] < 1) {  // only with unusual fractions
      count[0] = 1;
      if (count[1] >= count[2])
        --count[1];
      else
        --count[2];
    }
  } else {
    count[0] = 1;
    count[2] = n - 1;  // 2 sequences: one train, one test
  }

  std::vector<int> trainval_pool, test_pool, all_pool;
  for (int i = 0; i < static_cast<int>(in.scenarios.size()); ++i) {
    all_pool.push_back(i);
    (in.scenarios[static_cast<std::size_t>(i)].test_only ? test_pool : trainval_pool).push_back(i);
  }
  if (test_pool.empty()) test_pool = all_pool;
  if (trainval_pool.empty() && count[0] + count[1] > 0) {
    throw core::Error("makePlan(...) : every scenario is a test scenario; train and val need at least one other");
  }

  RunPlan plan;
  plan.input = in;
  const int L = in.sequence_length, K = in.stride;
  for (io::Split split : io::kAllSplits) {
    const int ns = count[static_cast<int>(split)];
    if (ns == 0) continue;
    const std::vector<int>& pool = split == io::Split::kTest ? test_pool : trainval_pool;
    int min_w = 1 << 30;
    for (int s : pool) min_w = std::min(min_w, (in.scenarios[static_cast<std::size_t>(s)].max_frames - L) / K + 1);
    // At least one run per scenario while windows last, at most min_w windows a run.
    const int runs = std::max(std::min(static_cast<int>(pool.size()), ns), (ns + min_w - 1) / min_w);
    const int base = ns / runs, extra = ns % runs;
    for (int i = 0; i < runs; ++i) {
      PlannedRun r;
      r.slot = static_cast<int>(plan.runs.size());
      r.scenario = pool[static_cast<std::size_t>(i) % pool.size()];
      r.split = split;
      r.index_in_split = i;
      const int w = base + (i < extra ? 1 : 0);
      for (int k = 0; k < w; ++k) r.window_starts.push_back(k * K);
      r.frames = (w - 1) * K + L;
      plan.runs.push_back(std::move(r));
    }
  }
  return plan;
}

// ---------------------------------------------------------------------------------------
// Stage times

StageTimes& StageTimes::operator+=(const StageTimes& o) {
  sim_ms += o.sim_ms;
  lidar_ms += o.lidar_ms;
  grid_ms += o.grid_ms;
  export_ms += o.export_ms;
  encode_ms += o.encode_ms;
  sim_setup_ms += o.sim_setup_ms;
  lidar_setup_ms += o.lidar_setup_ms;
  return *this;
}

nlohmann::json StageTimes::toJson() const {
  return {{"sim_ms", sim_ms},
          {"lidar_ms", lidar_ms},
          {"grid_ms", grid_ms},
          {"export_ms", export_ms},
          {"encode_ms", encode_ms},
          {"sim_setup_ms", sim_setup_ms},
          {"lidar_setup_ms", lidar_setup_ms}};
}

static StageTimes stageTimesFromJson(const nlohmann::json& j) {
  StageTimes t;
  t.sim_ms = j.value("sim_ms", 0.0);
  t.lidar_ms = j.value("lidar_ms", 0.0);
  t.grid_ms = j.value("grid_ms", 0.0);
  t.export_ms = j.value("export_ms", 0.0);
  t.encode_ms = j.value("encode_ms", 0.0);
  t.sim_setup_ms = j.value("sim_setup_ms", 0.0);
  t.lidar_setup_ms = j.value("lidar_setup_ms", 0.0);
  return t;
}

nlohmann::json GenerateResult::toJson() const {
  const double rt = simulate_wall_s > 0 ? frames_simulated / simulate_wall_s / 10.0 : 0.0;
  // Worker utilisation: busy worker time over jobs x simulate wall.
  double busy_s = 0;
  nlohmann::json log = nlohmann::json::array();
  for (const auto& r : run_log) {
    busy_s += r.end_s - r.start_s;
    log.push_back({{"slot", r.slot},
                   {"scenario", r.scenario},
                   {"frames", r.frames},
                   {"attempts", r.attempts},
                   {"start_s", r.start_s},
                   {"end_s", r.end_s},
                   {"stages", r.stages.toJson()}});
  }
  return {{"out", out.string()},
          {"content_hash", content_hash},
          {"hash_s", hash_s},
          {"jobs", jobs},
          {"worker_utilisation", simulate_wall_s > 0 && jobs > 0 ? busy_s / (jobs * simulate_wall_s) : 0.0},
          {"run_log", log},
          {"runs", slots.size()},
          {"runs_simulated", runs_simulated},
          {"runs_resumed", runs_resumed},
          {"runs_replaced", attempts_replaced},
          {"windows", {{"train", windows[0]}, {"val", windows[1]}, {"test", windows[2]}}},
          {"frames_simulated", frames_simulated},
          {"wall_s", wall_s},
          {"simulate_wall_s", simulate_wall_s},
          {"join_s", join_s},
          {"frames_per_s", simulate_wall_s > 0 ? frames_simulated / simulate_wall_s : 0.0},
          {"x_real_time", rt},
          {"stages", stages.toJson()},
          {"write_ms", write_ms}};
}

void requireFreeSpace(const fs::path& target, std::uintmax_t bytes) {
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const auto mib = [](std::uintmax_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) == 0) {
    const std::uintmax_t avail = static_cast<std::uintmax_t>(st.f_bavail) * st.f_frsize;
    if (avail < bytes) {
      throw core::Error(target.string() + ": needs about " + mib(bytes) + ", only " + mib(avail) + " free in " +
                        dir.string() + " (disk full)");
    }
  }
  rlimit lim{};
  if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && lim.rlim_cur < bytes) {
    throw core::Error(target.string() + ": needs about " + mib(bytes) + ", the file-size limit (ulimit -f) is " +
                      mib(lim.rlim_cur) + " (disk full)");
  }
}

fs::path partialDir(const fs::path& out) { return out.parent_path() / (out.filename().string() + ".partial"); }

// ---------------------------------------------------------------------------------------
// Worker <-> writer protocol: [u32 type][u32 slot][u64 length][payload]

namespace {

enum MsgType : std::uint32_t { kMsgProgress = 1, kMsgWindow = 2, kMsgDone = 3, kMsgError = 4, kMsgWarn = 5 };
struct MsgHeader {
  std::uint32_t type;
  std::uint32_t slot;
  std::uint64_t length;
};

bool writeAll(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

void sendMsg(int fd, MsgType t, int slot, const void* data, std::size_t n) {
  const MsgHeader h{t, static_cast<std::uint32_t>(slot), n};
  if (!writeAll(fd, &h, sizeof h) || !writeAll(fd, data, n)) ::_exit(4);  // writer gone
}
void sendStr(int fd, MsgType t, int slot, const std::string& s) { sendMsg(fd, t, slot, s.data(), s.size()); }

struct WorkerJob {
  const RunPlan* plan = nullptr;
  const PlannedRun* run = nullptr;
  const core::ScenarioConfig* scenario = nullptr;
  core::GridSpec grid;
  int max_agents = 64;
  int deflate = 4;
  int max_attempts = 10;
  int threads = 1;
  fs::path kitti_root;   ///< non-empty: OUT.partial/kitti
  fs::path tracks_root;  ///< non-empty: OUT.partial/tracks
};

// The child: simulate one run (with replacement seeds), cut and compress its windows,
// send them. Never returns.
[[noreturn]] void workerMain(int fd, const WorkerJob& job, const FrameSourceFactory& factory) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  ::signal(SIGPIPE, SIG_DFL);
  ::signal(SIGINT, SIG_DFL);
  const PlannedRun& run = *job.run;
  try {
    tbb::global_control tbb_threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(job.threads));
    std::unique_ptr<FrameSource> src = factory();
    const int L = job.plan->input.sequence_length;
    std::vector<char> in_window(static_cast<std::size_t>(std::max(run.frames, 0)), 0);  // (stride > L leaves gaps)
    for (int s0 : run.window_starts) {
      for (int i = s0; i < std::min(s0 + L, run.frames); ++i) in_window[static_cast<std::size_t>(i)] = 1;
    }
    for (int attempt = 0; attempt < job.max_attempts; ++attempt) {
      const std::uint64_t seed = job.plan->runSeed(run.slot, attempt);
      const std::string name = runName(*job.plan, run, seed);
      RunRequest req;
      req.scenario = job.scenario;
      req.seed = seed;
      req.frames = run.frames;
      req.threads = job.threads;
      fs::path kitti_tmp, tracks_tmp;
      if (!job.kitti_root.empty()) {
        kitti_tmp = job.kitti_root / (".tmp-" + name);
        fs::remove_all(kitti_tmp);
        fs::create_directories(kitti_tmp);
        req.kitti_dir = kitti_tmp;
      }
      if (!job.tracks_root.empty()) {
        tracks_tmp = job.tracks_root / (".tmp-" + name + ".csv");
        req.tracks_csv = tracks_tmp;
      }
      // Each frame's grids are compressed once, however many windows hold it.
      io::WindowEncoder encoder(job.grid, job.max_agents, job.deflate, L);
      std::vector<std::vector<std::uint8_t>> windows;
      std::size_t next_window = 0;
      int frame_count = 0;
      StageTimes times;
      auto on_frame = [&](core::Frame&& f) {
        if (frame_count >= run.frames) return;  // a source that delivers extra frames
        const auto t0 = Clock::now();
        if (in_window[static_cast<std::size_t>(frame_count)]) encoder.addFrame(f);
        ++frame_count;
        while (next_window < run.window_starts.size() && frame_count == run.window_starts[next_window] + L) {
          windows.push_back(encoder
                                .window(job.plan->input.scenarios[static_cast<std::size_t>(run.scenario)].name, seed,
                                        run.window_starts[next_window])
                                .serialize());
          ++next_window;
        }
        times.encode_ms += 1e3 * since(t0);
        const std::uint32_t fc = static_cast<std::uint32_t>(frame_count);
        sendMsg(fd, kMsgProgress, run.slot, &fc, sizeof fc);
      };
      const RunOutcome outcome = src->run(req, on_frame, times);
      if (outcome == RunOutcome::kComplete && frame_count >= run.frames && next_window == run.window_starts.size()) {
        if (!kitti_tmp.empty()) {
          const fs::path dst = job.kitti_root / name;
          fs::remove_all(dst);
          fs::rename(kitti_tmp, dst);
        }
        if (!tracks_tmp.empty()) fs::rename(tracks_tmp, job.tracks_root / (name + ".csv"));
        for (const auto& w : windows) sendMsg(fd, kMsgWindow, run.slot, w.data(), w.size());
        nlohmann::json done = {{"seed", seed},
                               {"attempts", attempt + 1},
                               {"frames", frame_count},
                               {"name", name},
                               {"stages", times.toJson()}};
        sendStr(fd, kMsgDone, run.slot, done.dump());
        ::close(fd);
        src.reset();
        ::_exit(0);
      }
      if (!kitti_tmp.empty()) fs::remove_all(kitti_tmp);
      if (!tracks_tmp.empty()) fs::remove(tracks_tmp);
      const std::uint32_t zero = 0;
      sendMsg(fd, kMsgProgress, run.slot, &zero, sizeof zero);
      sendStr(fd, kMsgWarn, run.slot,
              "run " + std::to_string(run.slot) + " (" + job.scenario->name + "): the ego left after " +
                  std::to_string(frame_count) + " of " + std::to_string(run.frames) + " frames with seed " +
                  std::to_string(seed) +
                  (attempt + 1 < job.max_attempts
                       ? "; replaced by seed " + std::to_string(job.plan->runSeed(run.slot, attempt + 1))
                       : std::string()));
    }
    sendStr(fd, kMsgError, run.slot,
            "run " + std::to_string(run.slot) + " of scenario '" + job.scenario->name + "': no ego stayed for " +
                std::to_string(run.frames) + " frames in " + std::to_string(job.max_attempts) +
                " seeds (lower --stride/--run-frames or make the scenario's ego stay longer)");
    ::_exit(3);
  } catch (const std::exception& e) {
    sendStr(fd, kMsgError, run.slot, e.what());
    ::_exit(3);
  } catch (...) {
    sendStr(fd, kMsgError, run.slot, "unknown error in worker");
    ::_exit(3);
  }
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  int slot = -1;
  std::vector<std::uint8_t> buf;
  std::size_t frames_now = 0;
  std::unique_ptr<io::DatasetWriter> part;
  fs::path part_tmp;
  bool done = false;
  nlohmann::json done_info;
  std::chrono::steady_clock::time_point started;
};

std::string describeStatus(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

// Settings that must match for --resume (and are recorded in OUT.partial/settings.json).
nlohmann::json firstDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path = "") {
  if (a.type() != b.type() || !a.is_object())
    return a == b ? nlohmann::json() : nlohmann::json(path.empty() ? "/" : path);
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (!b.contains(it.key())) return path + "/" + it.key();
    auto d = firstDifference(it.value(), b.at(it.key()), path + "/" + it.key());
    if (!d.is_null()) return d;
  }
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (!a.contains(it.key())) return path + "/" + it.key();
  }
  return nlohmann::json();
}

std::string scenarioHash(const core::ScenarioConfig& c) {
  io::Sha256 h;
  auto add = [&](const fs::path& p) {
    if (p.empty()) return;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) return;
    h.updateField(p.filename().string());
    h.updateField(io::sha256File(p));
  };
  add(c.source);
  add(c.sumocfg);
  add(c.network.file);
  add(c.network.nodes);
  add(c.network.edges);
  add(c.network.connections);
  for (const auto& p : c.demand.route_files) add(p);
  for (const auto& p : c.demand.additional_files) add(p);
  return h.hex();
}

}  // namespace

// ---------------------------------------------------------------------------------------
// generate

GenerateResult generate(const GenerateOptions& o, const FrameSourceFactory& factory) {
  const auto t_start = Clock::now();
  auto warn = [&](const std::string& m) {
    if (o.warn) o.warn(m);
  };
  if (o.scenarios.empty()) throw core::Error("generate: no scenario given");
  if (o.out.empty()) throw core::Error("generate: --out is required");
  if (o.jobs < 1) throw core::Error("generate: --jobs " + std::to_string(o.jobs) + " < 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw core::Error("generate: --shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
                      " is not I/N with 0 <= I < N");
  }
  if (o.deflate < 0 || o.deflate > 9)
    throw core::Error("generate: --deflate " + std::to_string(o.deflate) + " outside 0..9");
  if (o.max_agents < 0) throw core::Error("generate: --max-agents " + std::to_string(o.max_agents) + " < 0");
  if (o.max_attempts < 1) throw core::Error("generate: max attempts " + std::to_string(o.max_attempts) + " < 1");
  if (o.run_frames < 0) throw core::Error("generate: --run-frames " + std::to_string(o.run_frames) + " < 0");
  if (!factory) throw core::Error("generate: no frame source");

  // Scenarios and the plan (pure function of the arguments and the files).
  std::vector<core::ScenarioConfig> cfgs;
  for (const auto& p : o.scenarios) cfgs.push_back(io::loadScenario(p));
  PlanInput pin;
  pin.sequences = o.sequences;
  pin.seed = o.seed;
  pin.stride = o.stride;
  std::set<std::string> test_names(o.test_scenarios.begin(), o.test_scenarios.end());
  std::set<std::string> matched;
  for (std::size_t i = 0; i < cfgs.size(); ++i) {
    PlanScenario ps;
    ps.name = cfgs[i].name.empty() ? o.scenarios[i].stem().string() : cfgs[i].name;
    cfgs[i].name = ps.name;
    ps.max_frames = o.run_frames > 0 ? o.run_frames : cfgs[i].frames();
    const std::string stem = o.scenarios[i].stem().string();
    if (test_names.count(ps.name) || test_names.count(stem)) {
      ps.test_only = true;
      matched.insert(test_names.count(ps.name) ? ps.name : stem);
    }
    pin.scenarios.push_back(ps);
  }
  for (const auto& t : test_names) {
    if (!matched.count(t)) {
      std::string known;
      for (const auto& s : pin.scenarios) known += (known.empty() ? "" : ", ") + s.name;
      throw core::Error("generate: --test-scenarios '" + t + "' is none of the scenarios given (" + known + ")");
    }
  }
  const RunPlan plan = makePlan(pin);

  // Layout: every scenario must describe the same grid and sensor.
  io::DatasetAttributes attrs;
  {
    std::unique_ptr<FrameSource> probe = factory();
    for (std::size_t i = 0; i < cfgs.size(); ++i) {
      io::DatasetAttributes a = probe->describe(cfgs[i]);
      if (i == 0) {
        attrs = a;
      } else if (a.grid != attrs.grid || a.sensor_preset != attrs.sensor_preset ||
                 a.sensor_config != attrs.sensor_config || a.grid_config != attrs.grid_config) {
        throw core::Error("generate: scenario '" + cfgs[i].name + "' uses other grid or sensor settings (" +
                          a.grid.str() + ", " + a.sensor_preset + ") than '" + cfgs[0].name + "' (" + attrs.grid.str() +
                          ", " + attrs.sensor_preset + "); one dataset has one layout");
      }
    }
  }
  attrs.max_agents = o.max_agents;
  attrs.sequence_length = plan.input.sequence_length;
  nlohmann::json hashes = nlohmann::json::object();
  for (const auto& c : cfgs) hashes[c.name] = scenarioHash(c);
  attrs.scenario_hashes = hashes.dump();
  nlohmann::json prov = provenance();
  attrs.provenance = prov.dump();
  nlohmann::json generation = {{"plan", plan.toJson()},
                               {"max_agents", o.max_agents},
                               {"max_attempts", o.max_attempts},
                               {"run_frames", o.run_frames},
                               {"scenario_files", nlohmann::json::array()}};
  for (const auto& p : o.scenarios) generation["scenario_files"].push_back(p.filename().string());
  attrs.generation = generation.dump();
  if (o.shard_count > 1) {
    attrs.extra["shard"] = nlohmann::json{{"index", o.shard_index}, {"count", o.shard_count}}.dump();
  }

  // Outputs: never overwrite a finished file without --force.
  std::error_code ec;
  const fs::path out = o.out;
  const fs::path stem_base = out.parent_path() / out.stem();
  const fs::path kitti_dst = stem_base.string() + "_kitti", tracks_dst = stem_base.string() + "_tracks";
  io::AtomicPath final_path(out);  // checks the folder exists and is writable
  if (fs::exists(out, ec) && !o.force) {
    throw core::Error(out.string() + ": exists; pass --force to overwrite it");
  }
  for (const auto& [on, dst] : {std::pair{o.export_kitti, kitti_dst}, std::pair{o.export_tracks, tracks_dst}}) {
    if (on && fs::exists(dst, ec) && !o.force)
      throw core::Error(dst.string() + ": exists; pass --force to overwrite it");
  }

  const fs::path partial = partialDir(out);
  nlohmann::json settings = {{"generation", generation},
                             {"scenario_hashes", hashes},
                             {"grid", attrs.grid.str()},
                             {"sensor_preset", attrs.sensor_preset},
                             {"sensor_config", attrs.sensor_config},
                             {"grid_config", attrs.grid_config},
                             {"shard", {o.shard_index, o.shard_count}},
                             {"deflate", o.deflate},
                             {"export_kitti", o.export_kitti},
                             {"export_tracks", o.export_tracks}};
  const std::string settings_hash = io::sha256Hex(settings.dump());
  const fs::path settings_file = partial / "settings.json";
  if (fs::exists(partial, ec)) {
    if (!o.resume && o.force) {
      fs::remove_all(partial, ec);
    } else if (!o.resume) {
      throw core::Error(partial.string() +
                        " holds an interrupted run: pass --resume to continue it or --force to start over");
    } else {
      nlohmann::json old;
      try {
        std::ifstream in(settings_file);
        if (!in) throw core::Error("missing");
        old = nlohmann::json::parse(in);
      } catch (const std::exception&) {
        throw core::Error(settings_file.string() +
                          ": missing or unreadable; cannot --resume (use --force to start over)");
      }
      const nlohmann::json diff = firstDifference(old, settings);
      if (!diff.is_null()) {
        throw core::Error("--resume: settings differ from the interrupted run in " + partial.string() + " (at " +
                          diff.get<std::string>() + "); use the same arguments, or --force to start over");
      }
    }
  }
  io::ensureWritableDir(partial);
  if (!fs::exists(settings_file, ec)) io::writeFileAtomic(settings_file, settings.dump(2));
  for (const auto& e : fs::directory_iterator(partial)) {  // leftovers of an interrupted writer
    if (e.path().filename().string().rfind(".", 0) == 0) fs::remove_all(e.path(), ec);
  }
  const fs::path kitti_root = o.export_kitti ? partial / "kitti" : fs::path();
  const fs::path tracks_root = o.export_tracks ? partial / "tracks" : fs::path();
  for (const auto& r : {kitti_root, tracks_root}) {
    if (r.empty()) continue;
    io::ensureWritableDir(r);
    for (const auto& e : fs::directory_iterator(r)) {
      if (e.path().filename().string().rfind(".tmp-", 0) == 0) fs::remove_all(e.path(), ec);
    }
  }

  GenerateResult res;
  res.out = out;
  res.plan = plan;
  res.slots = plan.shardSlots(o.shard_index, o.shard_count);

  // Which runs are already finished (--resume)?
  std::vector<int> pending;
  std::size_t frames_resumed = 0, windows_total = 0, frames_total = 0, windows_done = 0;
  for (int slot : res.slots) {
    const PlannedRun& run = plan.runs[static_cast<std::size_t>(slot)];
    windows_total += run.window_starts.size();
    frames_total += static_cast<std::size_t>(run.frames);
    const fs::path part = partial / partName(slot);
    if (!fs::exists(part, ec)) {
      pending.push_back(slot);
      continue;
    }
    try {
      io::DatasetReader r(part);
      if (!r.hasAttribute("part_settings") || r.attribute("part_settings") != settings_hash ||
          r.attribute("part_slot") != std::to_string(slot) || r.size(run.split) != run.window_starts.size()) {
        throw core::Error("it belongs to another run");
      }
    } catch (const core::Error& e) {
      throw core::Error(part.string() + ": cannot be resumed (" + e.what() +
                        "); delete it to simulate that run again, or use --force to start over");
    }
    ++res.runs_resumed;
    frames_resumed += static_cast<std::size_t>(run.frames);
    windows_done += run.window_starts.size();
  }

  // Simulate the pending runs: at most `jobs` worker processes, one run each.
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(pending.size())));
  res.jobs = jobs;
  const int threads_per_worker = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / jobs);
  std::vector<Worker> workers;
  std::size_t next = 0, runs_done = res.runs_resumed, frames_done_runs = frames_resumed;
  const auto t_sim = Clock::now();
  auto last_progress = Clock::now() - std::chrono::seconds(10);
  auto report = [&](const char* phase, bool force_report) {
    if (!o.progress) return;
    if (!force_report && since(last_progress) < 0.5) return;
    last_progress = Clock::now();
    GenerateProgress p;
    p.phase = phase;
    p.runs_done = runs_done;
    p.runs_total = res.slots.size();
    p.windows_done = windows_done;
    p.windows_total = windows_total;
    std::size_t now = 0;
    for (const auto& w : workers) now += w.frames_now;
    p.frames_done = std::min(frames_total, frames_done_runs + now);
    p.frames_total = frames_total;
    p.elapsed_s = since(t_start);
    const double sim_s = since(t_sim);
    const double simulated = static_cast<double>(p.frames_done - frames_resumed);
    p.frames_per_s = sim_s > 0 ? simulated / sim_s : 0.0;
    p.eta_s = p.frames_per_s > 0 ? static_cast<double>(frames_total - p.frames_done) / p.frames_per_s : -1.0;
    o.progress(p);
  };

  auto killAll = [&]() {
    for (auto& w : workers) {
      if (w.pid > 0) {
        ::kill(w.pid, SIGKILL);
        int st = 0;
        ::waitpid(w.pid, &st, 0);
        w.pid = -1;
      }
      if (w.fd >= 0) ::close(w.fd);
      w.fd = -1;
      w.part.reset();
      if (!w.part_tmp.empty()) fs::remove(w.part_tmp, ec);
    }
    workers.clear();
  };

  auto spawn = [&](int slot) {
    const PlannedRun& run = plan.runs[static_cast<std::size_t>(slot)];
    WorkerJob job;
    job.plan = &plan;
    job.run = &run;
    job.scenario = &cfgs[static_cast<std::size_t>(run.scenario)];
    job.grid = attrs.grid;
    job.max_agents = o.max_agents;
    job.deflate = o.deflate;
    job.max_attempts = o.max_attempts;
    job.threads = threads_per_worker;
    job.kitti_root = kitti_root;
    job.tracks_root = tracks_root;
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw core::Error(std::string("generate: pipe() failed: ") + std::strerror(errno));
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      throw core::Error(std::string("generate: fork() failed: ") + std::strerror(errno));
    }
    if (pid == 0) {
      ::close(fds[0]);
      for (auto& w : workers) {
        if (w.fd >= 0) ::close(w.fd);
      }
      workerMain(fds[1], job, factory);
    }
    ::close(fds[1]);
    Worker w;
    w.pid = pid;
    w.fd = fds[0];
    w.slot = slot;
    w.started = Clock::now();
    workers.push_back(std::move(w));
  };

  auto finishRun = [&](Worker& w) {
    const PlannedRun& run = plan.runs[static_cast<std::size_t>(w.slot)];
    const auto t0 = Clock::now();
    if (!w.part) throw core::Error("generate: worker for run " + std::to_string(w.slot) + " sent no windows");
    if (w.part->size(run.split) != run.window_starts.size()) {
      throw core::Error("generate: worker for run " + std::to_string(w.slot) + " sent " +
                        std::to_string(w.part->size(run.split)) + " windows, the plan says " +
                        std::to_string(run.window_starts.size()));
    }
    w.part->close();
    w.part.reset();
    fs::rename(w.part_tmp, partial / partName(w.slot), ec);
    if (ec) throw core::Error((partial / partName(w.slot)).string() + ": cannot move into place: " + ec.message());
    w.part_tmp.clear();
    res.write_ms += 1e3 * since(t0);
    RunRecord rec;
    rec.slot = w.slot;
    rec.scenario = cfgs[static_cast<std::size_t>(run.scenario)].name;
    rec.frames = run.frames;
    rec.attempts = w.done_info.value("attempts", 1);
    rec.start_s = std::chrono::duration<double>(w.started - t_sim).count();
    rec.end_s = since(t_sim);
    rec.stages = stageTimesFromJson(w.done_info.value("stages", nlohmann::json::object()));
    res.stages += rec.stages;
    res.run_log.push_back(std::move(rec));
    if (w.done_info.value("attempts", 1) > 1) ++res.attempts_replaced;
    ++res.runs_simulated;
    res.frames_simulated += static_cast<std::size_t>(run.frames);
    frames_done_runs += static_cast<std::size_t>(run.frames);
    ++runs_done;
    w.frames_now = 0;
  };

  // Parse complete messages from a worker's buffer.
  auto handle = [&](Worker& w) {
    std::size_t off = 0;
    while (w.buf.size() - off >= sizeof(MsgHeader)) {
      MsgHeader h;
      std::memcpy(&h, w.buf.data() + off, sizeof h);
      if (w.buf.size() - off - sizeof h < h.length) break;
      const std::uint8_t* payload = w.buf.data() + off + sizeof h;
      const PlannedRun& run = plan.runs[static_cast<std::size_t>(w.slot)];
      switch (h.type) {
        case kMsgProgress: {
          std::uint32_t fc = 0;
          std::memcpy(&fc, payload, std::min<std::size_t>(sizeof fc, h.length));
          w.frames_now = fc;
          break;
        }
        case kMsgWindow: {
          const auto t0 = Clock::now();
          if (!w.part) {
            io::DatasetAttributes pa = attrs;
            pa.extra["part_settings"] = settings_hash;
            pa.extra["part_slot"] = std::to_string(w.slot);
            w.part_tmp = partial / ("." + partName(w.slot) + ".tmp");
            w.part = std::make_unique<io::DatasetWriter>(w.part_tmp, pa, o.deflate, /*in_memory=*/true);
          }
          w.part->appendEncoded(run.split, io::EncodedSequence::deserialize(payload, h.length));
          ++windows_done;
          res.write_ms += 1e3 * since(t0);
          break;
        }
        case kMsgDone:
          w.done_info = nlohmann::json::parse(std::string(reinterpret_cast<const char*>(payload), h.length));
          w.done = true;
          finishRun(w);
          break;
        case kMsgWarn:
          warn(std::string(reinterpret_cast<const char*>(payload), h.length));
          break;
        case kMsgError:
          throw core::Error(std::string(reinterpret_cast<const char*>(payload), h.length));
        default:
          throw core::Error("generate: garbled message from the worker of run " + std::to_string(w.slot));
      }
      off += sizeof h + h.length;
    }
    w.buf.erase(w.buf.begin(), w.buf.begin() + static_cast<std::ptrdiff_t>(off));
  };

  try {
    report("simulating", true);
    while (next < pending.size() || !workers.empty()) {
      while (next < pending.size() && static_cast<int>(workers.size()) < jobs) spawn(pending[next++]);
      std::vector<pollfd> pfds;
      for (const auto& w : workers) pfds.push_back({w.fd, POLLIN, 0});
      const int pr = ::poll(pfds.data(), pfds.size(), 250);
      if (pr < 0 && errno != EINTR) throw core::Error(std::string("generate: poll() failed: ") + std::strerror(errno));
      for (std::size_t i = 0; i < pfds.size(); ++i) {
        if (!(pfds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Worker& w = workers[i];
        std::uint8_t chunk[1 << 16];
        const ssize_t n = ::read(w.fd, chunk, sizeof chunk);
        if (n > 0) {
          w.buf.insert(w.buf.end(), chunk, chunk + n);
          handle(w);
          continue;
        }
        if (n < 0 && errno == EINTR) continue;
        // EOF: the worker is gone.
        ::close(w.fd);
        w.fd = -1;
        int st = 0;
        ::waitpid(w.pid, &st, 0);
        w.pid = -1;
        if (!w.done) {
          throw core::Error("generate: the worker simulating run " + std::to_string(w.slot) + " (" +
                            cfgs[static_cast<std::size_t>(plan.runs[static_cast<std::size_t>(w.slot)].scenario)].name +
                            ") " + describeStatus(st) + " without finishing");
        }
      }
      workers.erase(std::remove_if(workers.begin(), workers.end(), [](const Worker& w) { return w.fd < 0; }),
                    workers.end());
      report("simulating", false);
    }
  } catch (...) {
    killAll();
    throw;
  }
  res.simulate_wall_s = since(t_sim);

  // Join the runs in plan order into OUT (temp name, then rename).
  report("joining", true);
  const auto t_join = Clock::now();
  {
    std::uintmax_t bytes = 1 << 20;
    for (int slot : res.slots) bytes += fs::file_size(partial / partName(slot), ec);
    requireFreeSpace(out, bytes);
    io::DatasetWriter w(final_path.tmp(), attrs, o.deflate);
    for (io::Split split : io::kAllSplits) {
      for (int slot : res.slots) {
        const PlannedRun& run = plan.runs[static_cast<std::size_t>(slot)];
        if (run.split != split) continue;
        io::DatasetReader r(partial / partName(slot));
        w.copyFrom(r, split, 0, r.size(split), split);
      }
    }
    for (io::Split s : io::kAllSplits) res.windows[static_cast<int>(s)] = w.size(s);
    w.close();
  }
  if (o.export_kitti) {
    fs::remove_all(kitti_dst, ec);
    fs::rename(kitti_root, kitti_dst, ec);
    if (ec) throw core::Error(kitti_dst.string() + ": cannot move the KITTI export into place: " + ec.message());
  }
  if (o.export_tracks) {
    fs::remove_all(tracks_dst, ec);
    fs::rename(tracks_root, tracks_dst, ec);
    if (ec) throw core::Error(tracks_dst.string() + ": cannot move the tracks export into place: " + ec.message());
  }
  final_path.commit();
  fs::remove_all(partial, ec);
  res.join_s = since(t_join);
  res.wall_s = since(t_start);
  if (o.content_hash) {
    const auto t_hash = Clock::now();
    res.content_hash = io::datasetContentHash(out);
    res.hash_s = since(t_hash);
  }
  report("done", true);
  return res;
}

}  // namespace ogm::pipeline
