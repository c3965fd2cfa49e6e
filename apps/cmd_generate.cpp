// `ogmsim generate`: synthetic training data (pipeline/generate.hpp, docs/DATASET.md).
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/command.hpp"
#include "core/error.hpp"
#include "io/atomic.hpp"
#include "pipeline/generate.hpp"

namespace ogm::app {
namespace {

std::string duration(double s) {
  if (s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

/// A bar with rate and ETA on a terminal; a plain line every 10 s otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(::isatty(STDERR_FILENO) != 0), enabled_(spdlog::get_level() <= spdlog::level::info) {}
  ~ProgressPrinter() {
    if (drawn_) std::fputc('\n', stderr);
  }
  void operator()(const pipeline::GenerateProgress& p) {
    if (!enabled_) return;
    const double frac = p.frames_total ? double(p.frames_done) / double(p.frames_total) : 0.0;
    char line[256];
    std::snprintf(line, sizeof line, "%3.0f%% %zu/%zu frames, %zu/%zu runs, %.1f frames/s (%.1fx real time), ETA %s",
                  100.0 * frac, p.frames_done, p.frames_total, p.runs_done, p.runs_total, p.frames_per_s,
                  p.frames_per_s / 10.0, duration(p.eta_s).c_str());
    if (tty_) {
      const int width = 30, fill = static_cast<int>(frac * width + 0.5);
      std::string bar(static_cast<std::size_t>(fill), '#');
      bar.resize(width, '.');
      std::fprintf(stderr, "\r%-9s [%s] %s\033[K", p.phase.c_str(), bar.c_str(), line);
      std::fflush(stderr);
      drawn_ = true;
    } else if (p.phase != "simulating" || p.elapsed_s - last_ >= 10.0) {
      last_ = p.elapsed_s;
      std::fprintf(stderr, "generate: %s %s\n", p.phase.c_str(), line);
    }
  }
  void clearLine() {
    if (drawn_) std::fputs("\r\033[K", stderr);
  }

 private:
  bool tty_, enabled_;
  bool drawn_ = false;
  double last_ = -1e9;
};

/// Seconds since this process started (/proc/self/stat field 22), or -1 if unknown: the
/// stats' process_wall_s, which includes the start-up before generate() (shared
/// libraries, LibTorch's static initialisation, loading the scenarios).
double processAgeSeconds() {
  std::ifstream stat("/proc/self/stat"), up("/proc/uptime");
  std::string line;
  double uptime = 0;
  if (!std::getline(stat, line) || !(up >> uptime)) return -1;
  const auto rp = line.rfind(')');  // the command name may hold spaces
  if (rp == std::string::npos) return -1;
  std::istringstream rest(line.substr(rp + 2));
  std::string field;
  for (int i = 3; i <= 22 && rest >> field; ++i) {
    if (i == 22) return uptime - std::stod(field) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  return -1;
}

struct Args {
  pipeline::GenerateOptions opts;
  std::vector<std::string> scenarios;
  std::string out, shard, stats;
};

const bool registered = registerCommand(
    {"generate", "Synthetic training data: simulate scenarios, cut 20-frame windows, write an HDF5 dataset", 30,
     [](CLI::App& sub) -> Runner {
       auto a = std::make_shared<Args>();
       auto& o = a->opts;
       sub.add_option("scenarios", a->scenarios, "Scenario files (YAML or .sumocfg)")
           ->required()
           ->check(CLI::ExistingFile);
       sub.add_option("--out", a->out, "Output dataset FILE.h5 (appears only when complete)")->required();
       sub.add_option("--sequences", o.sequences, "Sequences (20-frame windows) in all splits together")
           ->default_val(100)
           ->check(CLI::PositiveNumber);
       sub.add_option("--seed", o.seed, "Base seed: every run's SUMO seed derives from it")->default_val(1);
       sub.add_option("--stride", o.stride, "Frames between window starts within a run")
           ->default_val(10)
           ->check(CLI::PositiveNumber);
       sub.add_option("--run-frames", o.run_frames, "Longest run in frames (default: the scenario's duration)")
           ->check(CLI::NonNegativeNumber);
       sub.add_option("--test-scenarios", o.test_scenarios,
                      "Scenario names (or file stems) whose runs all go to the test split");
       sub.add_option("--shard", a->shard, "Make shard I of N of the plan (I/N, 0-based); join with `ogmsim merge`");
       sub.add_option("--jobs,-j", o.jobs, "Worker processes (one simulation each)")
           ->default_val(1)
           ->check(CLI::PositiveNumber);
       sub.add_flag("--resume", o.resume, "Continue an interrupted run (FILE.h5.partial/) with the same arguments");
       sub.add_flag("--force", o.force, "Overwrite an existing FILE.h5 / exports, or discard FILE.h5.partial/");
       sub.add_flag("--export-kitti", o.export_kitti, "Also write SemanticKITTI sweeps per run to FILE_kitti/<run>/");
       sub.add_flag("--export-tracks", o.export_tracks, "Also write the tracks CSV per run to FILE_tracks/<run>.csv");
       sub.add_option("--max-agents", o.max_agents, "Agent rows per frame (nearest kept)")
           ->default_val(64)
           ->check(CLI::NonNegativeNumber);
       sub.add_option("--deflate", o.deflate, "Compression level 0..9")->default_val(4)->check(CLI::Range(0, 9));
       sub.add_option("--stats", a->stats, "Write throughput and per-stage timings (JSON) to this file");
       return [a] {
         auto& o = a->opts;
         for (const auto& s : a->scenarios) o.scenarios.emplace_back(s);
         o.out = a->out;
         if (!a->shard.empty()) {
           int i = -1, n = -1;
           char tail = 0;
           if (std::sscanf(a->shard.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n) {
             throw core::Error("--shard '" + a->shard + "': expected I/N with 0 <= I < N, e.g. 3/8");
           }
           o.shard_index = i;
           o.shard_count = n;
         }
         o.content_hash = !a->stats.empty();
         ::signal(SIGXFSZ, SIG_IGN);  // a file-size limit is a clean "disk full" error, not a crash
         ProgressPrinter printer;
         o.progress = [&printer](const pipeline::GenerateProgress& p) { printer(p); };
         o.warn = [&printer](const std::string& m) {
           printer.clearLine();
           spdlog::warn("{}", m);
         };
         pipeline::GenerateResult r;
         try {
           r = pipeline::generate(o);
         } catch (...) {
           printer.clearLine();
           throw;
         }
         printer.clearLine();
         auto j = r.toJson();
         if (!a->stats.empty()) {
           j["process_wall_s"] = processAgeSeconds();
           io::writeFileAtomic(a->stats, j.dump(2) + "\n");
         }
         std::printf(
             "%s: %zu train, %zu val, %zu test sequences from %zu runs (%zu resumed); %zu frames in %.1f s "
             "(%.1f frames/s, %.1fx real time)\n",
             r.out.c_str(), r.windows[0], r.windows[1], r.windows[2], r.slots.size(), r.runs_resumed,
             r.frames_simulated, r.simulate_wall_s, j["frames_per_s"].get<double>(), j["x_real_time"].get<double>());
         return 0;
       };
     }});

}  // namespace
}  // namespace ogm::app
