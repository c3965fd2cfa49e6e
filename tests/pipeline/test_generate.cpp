// generate(): workers + one writer, determinism, sharding + merge, resume, faults. Uses
// the synthetic frame source (tests/pipeline/generate_fixture.hpp); the real pipeline
// is exercised end to end in test_generate_cli.cpp.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "pipeline/generate.hpp"
#include "pipeline/merge.hpp"
#include "tests/pipeline/generate_fixture.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  fs::path dir;
  std::vector<fs::path> scenarios;
};

Fixture setup(const std::string& name) {
  Fixture s;
  s.dir = gentest::freshDir(name);
  s.scenarios = {gentest::writeScenario(s.dir, "alpha", 8.0), gentest::writeScenario(s.dir, "beta", 6.0)};
  return s;
}

pipeline::GenerateOptions options(const Fixture& s, const std::string& out, int sequences = 17) {
  pipeline::GenerateOptions o;
  o.scenarios = s.scenarios;
  o.out = s.dir / out;
  o.sequences = sequences;
  o.seed = 5;
  o.stride = 6;
  o.max_agents = 4;
  return o;
}

std::string hashOf(const fs::path& p) { return io::datasetContentHash(p); }

}  // namespace

TEST(Generate, LayoutMassesAndSplitsByRun) {
  const Fixture s = setup("layout");
  auto o = options(s, "d.h5");
  std::vector<pipeline::GenerateProgress> progress;
  o.progress = [&](const pipeline::GenerateProgress& p) { progress.push_back(p); };
  const auto res = pipeline::generate(o, gentest::syntheticFactory());
  ASSERT_TRUE(fs::exists(res.out));
  EXPECT_FALSE(fs::exists(pipeline::partialDir(res.out)));
  EXPECT_EQ(res.windows[0] + res.windows[1] + res.windows[2], 17u);
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().phase, "done");
  EXPECT_EQ(progress.back().frames_done, res.plan.frames());

  io::DatasetReader r(res.out);
  EXPECT_EQ(r.attributes().grid, gentest::kTestGrid);
  EXPECT_EQ(r.attributes().sensor_preset, "synthetic");
  const auto hashes = nlohmann::json::parse(r.attributes().scenario_hashes);
  EXPECT_TRUE(hashes.contains("alpha") && hashes.contains("beta"));
  EXPECT_TRUE(nlohmann::json::parse(r.attributes().provenance).contains("ogmsim"));
  std::map<std::uint64_t, io::Split> run_split;
  for (io::Split sp : io::kAllSplits) {
    EXPECT_GE(r.size(sp), 1u);
    const io::SampleBatch b = r.read(sp, 0, r.size(sp));
    EXPECT_EQ(b.eogm.size(), b.count * 20 * 2 * gentest::kTestGrid.cellCount());
    const std::size_t C = b.cells();
    for (std::size_t k = 0; k < b.count * 20; ++k) {
      for (std::size_t c = 0; c < C; ++c) {
        const float mo = b.eogm[k * 2 * C + c], me = b.eogm[k * 2 * C + C + c];
        ASSERT_TRUE(mo >= 0.f && mo <= 1.f && me >= 0.f && me <= 1.f && mo + me <= 1.f + 1e-6f);
      }
    }
    for (std::size_t i = 0; i < b.count; ++i) {
      // No run in two splits.
      const auto [it, fresh] = run_split.emplace(b.run_seed[i], sp);
      EXPECT_EQ(it->second, sp) << "seed " << b.run_seed[i] << " in two splits";
      EXPECT_EQ(b.start_step[i] % 6, 0);
    }
  }
}

TEST(Generate, SameSeedSameContentsWhateverTheJobs) {
  const Fixture s = setup("determinism");
  auto a = options(s, "a.h5"), b = options(s, "b.h5"), c = options(s, "c.h5");
  b.jobs = 3;
  c.seed = 6;
  pipeline::generate(a, gentest::syntheticFactory());
  pipeline::generate(b, gentest::syntheticFactory());
  pipeline::generate(c, gentest::syntheticFactory());
  EXPECT_EQ(hashOf(a.out), hashOf(b.out));
  EXPECT_NE(hashOf(a.out), hashOf(c.out));
}

TEST(Generate, ContentHashOnRequestAndEqualAtEveryDeflateLevel) {
  // Windows overlap (stride 6): the worker compresses each frame once and assembles the
  // windows from segments; deflate 0 stores the plain bytes. Same contents either way.
  const Fixture s = setup("hash");
  auto a = options(s, "a.h5"), b = options(s, "b.h5"), c = options(s, "c.h5");
  a.content_hash = b.content_hash = true;
  b.deflate = 0;
  b.jobs = 2;
  c.deflate = 9;
  const auto ra = pipeline::generate(a, gentest::syntheticFactory());
  const auto rb = pipeline::generate(b, gentest::syntheticFactory());
  const auto rc = pipeline::generate(c, gentest::syntheticFactory());
  EXPECT_EQ(ra.content_hash.size(), 64u);
  EXPECT_EQ(ra.content_hash, hashOf(a.out));
  EXPECT_EQ(rb.content_hash, ra.content_hash);
  EXPECT_TRUE(rc.content_hash.empty());  // not asked for
  EXPECT_EQ(hashOf(c.out), ra.content_hash);
  EXPECT_GE(ra.hash_s, 0.0);
  // The stats JSON carries it, with the per-run log and the per-run setup times.
  const nlohmann::json j = ra.toJson();
  EXPECT_EQ(j.at("content_hash").get<std::string>(), ra.content_hash);
  EXPECT_EQ(j.at("run_log").size(), ra.plan.runs.size());
  EXPECT_TRUE(j.at("stages").contains("sim_setup_ms") && j.at("stages").contains("lidar_setup_ms"));
  const double u = j.at("worker_utilisation").get<double>();
  EXPECT_GT(u, 0.0);
  EXPECT_LE(u, 1.0 + 1e-9);
  int frames = 0;
  for (const auto& r : j.at("run_log")) {
    frames += r.at("frames").get<int>();
    EXPECT_LE(r.at("start_s").get<double>(), r.at("end_s").get<double>());
  }
  EXPECT_EQ(static_cast<std::size_t>(frames), ra.plan.frames());
}

TEST(Generate, StrideLongerThanASequenceLeavesGaps) {
  // Frames between windows are simulated but in no window (and not compressed).
  const Fixture s = setup("gaps");
  auto a = options(s, "a.h5", 6), b = options(s, "b.h5", 6);
  a.stride = 25;
  b.stride = 25;
  b.deflate = 0;
  a.content_hash = b.content_hash = true;
  const auto ra = pipeline::generate(a, gentest::syntheticFactory());
  const auto rb = pipeline::generate(b, gentest::syntheticFactory());
  EXPECT_EQ(ra.content_hash, rb.content_hash);
  io::DatasetReader r(a.out);
  for (io::Split sp : io::kAllSplits) {
    for (auto st : r.meta(sp).start_step) EXPECT_EQ(st % 25, 0);
  }
}

TEST(Generate, ReplacementSeedsWhenTheEgoLeaves) {
  const Fixture s = setup("replace");
  auto o = options(s, "r.h5", 30);
  std::vector<std::string> warnings;
  o.warn = [&](const std::string& w) { warnings.push_back(w); };
  const auto res = pipeline::generate(o, gentest::syntheticFactory(/*lose_every=*/2));
  EXPECT_GT(res.attempts_replaced, 0u);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("replaced by seed"), std::string::npos) << warnings[0];
  io::DatasetReader r(res.out);
  for (io::Split sp : io::kAllSplits) {
    for (auto seed : r.meta(sp).run_seed) EXPECT_EQ(seed % 2, 1u);  // only seeds that kept the ego
  }
  EXPECT_EQ(res.windows[0] + res.windows[1] + res.windows[2], 30u);
}

TEST(Generate, ShardsMergeIntoTheUnshardedFile) {
  const Fixture s = setup("shards");
  auto whole = options(s, "whole.h5", 23);
  pipeline::generate(whole, gentest::syntheticFactory());
  pipeline::MergeOptions m;
  for (int i = 0; i < 3; ++i) {
    auto sh = options(s, "shard" + std::to_string(i) + ".h5", 23);
    sh.shard_index = i;
    sh.shard_count = 3;
    sh.jobs = 2;
    pipeline::generate(sh, gentest::syntheticFactory());
    m.shards.insert(m.shards.begin(), sh.out);  // any order
  }
  m.out = s.dir / "merged.h5";
  const auto res = pipeline::mergeShards(m);
  EXPECT_EQ(res.samples, 23u);
  EXPECT_EQ(hashOf(m.out), hashOf(whole.out));
  io::DatasetReader r(m.out);
  EXPECT_EQ(r.attributes().extra.count("shard"), 0u);

  // Errors: a missing shard, a duplicate, a shard of other settings, an existing OUT.
  pipeline::MergeOptions bad = m;
  bad.out = s.dir / "bad.h5";
  bad.shards.pop_back();
  EXPECT_THROW(pipeline::mergeShards(bad), core::Error);
  bad.shards.push_back(bad.shards.front());
  EXPECT_THROW(pipeline::mergeShards(bad), core::Error);
  auto other = options(s, "other1.h5", 24);
  other.shard_index = 1;
  other.shard_count = 3;
  pipeline::generate(other, gentest::syntheticFactory());
  bad = m;
  bad.out = s.dir / "bad.h5";
  bad.shards[1] = other.out;
  try {
    pipeline::mergeShards(bad);
    FAIL() << "shards of different settings merged";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("different settings"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(bad.out));
  EXPECT_THROW(pipeline::mergeShards(m), core::Error);  // OUT exists, no force
  m.force = true;
  EXPECT_NO_THROW(pipeline::mergeShards(m));
  // Not a shard, foreign, corrupt.
  bad = m;
  bad.out = s.dir / "bad.h5";
  bad.shards = {whole.out};
  EXPECT_THROW(pipeline::mergeShards(bad), core::Error);
  std::ofstream(s.dir / "corrupt.h5") << "\x89HDF\r\n\x1a\ngarbage";
  bad.shards = {m.shards[0], s.dir / "corrupt.h5"};
  EXPECT_THROW(pipeline::mergeShards(bad), core::Error);
  EXPECT_FALSE(fs::exists(bad.out));
}

TEST(Generate, InterruptedThenResumedEqualsUninterrupted) {
  const Fixture s = setup("resume");
  auto ref = options(s, "ref.h5", 20);
  pipeline::generate(ref, gentest::syntheticFactory());

  auto o = options(s, "res.h5", 20);
  o.jobs = 2;
  const auto plan = pipeline::generate(options(s, "probe.h5", 20), gentest::syntheticFactory()).plan;
  // A worker failure at run 4 stops the run; finished runs stay in OUT.partial.
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory(0, plan.runSeed(4, 0))), core::Error);
  EXPECT_FALSE(fs::exists(o.out));
  ASSERT_TRUE(fs::exists(pipeline::partialDir(o.out)));
  // Without --resume (or --force): refused.
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
  // Other settings: refused.
  auto changed = o;
  changed.resume = true;
  changed.stride = 5;
  try {
    pipeline::generate(changed, gentest::syntheticFactory());
    FAIL() << "resumed with other settings";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("settings differ"), std::string::npos) << e.what();
  }
  o.resume = true;
  const auto res = pipeline::generate(o, gentest::syntheticFactory());
  EXPECT_GT(res.runs_resumed, 0u);
  EXPECT_LT(res.runs_simulated, res.plan.runs.size());
  EXPECT_EQ(hashOf(o.out), hashOf(ref.out));
}

TEST(Generate, KilledThenResumedEqualsUninterrupted) {
  const Fixture s = setup("kill");
  auto ref = options(s, "ref.h5", 20);
  pipeline::generate(ref, gentest::syntheticFactory());
  auto o = options(s, "k.h5", 20);
  o.jobs = 2;
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      pipeline::generate(o, gentest::syntheticFactory(0, 0, /*delay_ms=*/15));
    } catch (...) {
    }
    _exit(0);
  }
  // Kill -9 once a few runs are finished.
  const fs::path partial = pipeline::partialDir(o.out);
  for (int i = 0; i < 400; ++i) {
    std::size_t parts = 0;
    std::error_code ec;
    if (fs::exists(partial, ec)) {
      for (const auto& e : fs::directory_iterator(partial, ec))
        parts += e.path().extension() == ".h5" && e.path().filename().string()[0] != '.';
    }
    if (parts >= 3) break;
    usleep(10000);
  }
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_FALSE(fs::exists(o.out));
  o.resume = true;
  const auto res = pipeline::generate(o, gentest::syntheticFactory());
  EXPECT_GT(res.runs_resumed, 0u);
  EXPECT_EQ(hashOf(o.out), hashOf(ref.out));
}

TEST(Generate, ExportsPerRun) {
  const Fixture s = setup("exports");
  auto o = options(s, "e.h5", 5);
  o.export_kitti = o.export_tracks = true;
  const auto res = pipeline::generate(o, gentest::syntheticFactory());
  std::size_t kitti = 0, tracks = 0;
  for (const auto& e : fs::directory_iterator(s.dir / "e_kitti")) kitti += fs::is_directory(e.path());
  for (const auto& e : fs::directory_iterator(s.dir / "e_tracks")) tracks += e.path().extension() == ".csv";
  EXPECT_EQ(kitti, res.plan.runs.size());
  EXPECT_EQ(tracks, res.plan.runs.size());
  // A second run without --force must not overwrite anything.
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
}

TEST(Generate, BadOutputsAreClearErrors) {
  const Fixture s = setup("faults");
  auto o = options(s, "x.h5");
  o.out = s.dir / "missing" / "x.h5";
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
  // Existing finished file: not overwritten without --force.
  o = options(s, "x.h5");
  std::ofstream(o.out) << "finished";
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
  EXPECT_EQ(fs::file_size(o.out), 8u);
  o.force = true;
  EXPECT_NO_THROW(pipeline::generate(o, gentest::syntheticFactory()));
  // Unknown test scenario, bad shard.
  o = options(s, "y.h5");
  o.test_scenarios = {"gamma"};
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
  o = options(s, "y.h5");
  o.shard_index = 3;
  o.shard_count = 3;
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
  // Read-only folder (root ignores permissions: skip that part there).
  if (geteuid() != 0) {
    const fs::path ro = s.dir / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    o = options(s, "z.h5");
    o.out = ro / "z.h5";
    EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory()), core::Error);
    fs::permissions(ro, fs::perms::owner_all);
  }
}

TEST(Generate, FullDiskIsAClearErrorAndLeavesNoFile) {
  const Fixture s = setup("fulldisk");
  auto o = options(s, "full.h5", 40);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    signal(SIGXFSZ, SIG_IGN);  // as ogmsim does: writes past the limit fail with EFBIG
    rlimit lim{64 * 1024, 64 * 1024};
    setrlimit(RLIMIT_FSIZE, &lim);
    std::string msg = "no error";
    int code = 0;
    try {
      pipeline::generate(o, gentest::syntheticFactory());
    } catch (const core::Error& e) {
      msg = e.what();
      code = 2;
    } catch (const std::exception& e) {
      msg = e.what();
      code = 1;
    }
    (void)!write(fds[1], msg.data(), msg.size());
    _exit(code);
  }
  close(fds[1]);
  std::string msg;
  char buf[512];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 2) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_NE(msg.find("disk full"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(o.out));
}

TEST(Generate, CorruptPartIsRefusedOnResume) {
  const Fixture s = setup("corruptpart");
  auto o = options(s, "c.h5", 10);
  const auto plan = pipeline::generate(options(s, "probe.h5", 10), gentest::syntheticFactory()).plan;
  EXPECT_THROW(pipeline::generate(o, gentest::syntheticFactory(0, plan.runSeed(2, 0))), core::Error);
  const fs::path part = pipeline::partialDir(o.out) / "run-000000.h5";
  ASSERT_TRUE(fs::exists(part));
  std::ofstream(part, std::ios::trunc) << "\x89HDF\r\n\x1a\nbroken";
  o.resume = true;
  try {
    pipeline::generate(o, gentest::syntheticFactory());
    FAIL() << "corrupt part accepted";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("run-000000.h5"), std::string::npos) << e.what();
  }
  o.resume = false;
  o.force = true;  // start over
  EXPECT_NO_THROW(pipeline::generate(o, gentest::syntheticFactory()));
}
