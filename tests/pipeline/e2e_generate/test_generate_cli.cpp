// End to end: the real `ogmsim generate` / `ogmsim merge` (SUMO -> Embree LiDAR -> grid
// builder -> HDF5) on the CTest fixture `generate_real` (tests/pipeline/CMakeLists.txt):
// OGM_GENERATE_DIR/real.h5, intersection.yaml, 3 sequences (one per split), 20-frame
// runs, --jobs 2, with both exports.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/dataset.hpp"
#include "tests/support/shell.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {

const fs::path kDir = OGM_GENERATE_DIR;
const fs::path kReal = kDir / "real.h5";
const std::string kScenario = std::string(OGM_SOURCE_DIR) + "/scenarios/intersection.yaml";
const std::string kArgs = " --sequences 3 --run-frames 20 ";  // as the fixture, plus --out/--jobs

using Result = ogm_test::ShellResult;
Result sh(const std::string& cmd) { return ogm_test::shell(cmd); }
Result ogmsim(const std::string& args) { return sh(std::string(OGMSIM_BIN) + " " + args); }
int lines(const std::string& s) { return ogm_test::countLines(s); }
fs::path fresh(const std::string& name) {
  const fs::path d = kDir / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(GenerateCli, RealDatasetHasTheDocumentedLayout) {
  ASSERT_TRUE(fs::exists(kReal)) << "fixture generate_real missing";
  const std::string py = SYSTEM_PYTHON3;
  if (py.empty() || sh(py + " -c 'import h5py'").code != 0) GTEST_SKIP() << "python3-h5py not installed";
  const fs::path script = kDir / "check_layout.py";
  std::ofstream(script) << R"PY(
import sys, json, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
H, W, M = int(f.attrs["grid_rows"]), int(f.attrs["grid_cols"]), int(f.attrs["max_agents"])
assert (H, W) == (128, 128) and abs(float(f.attrs["grid_resolution"]) - 0.33) < 1e-12
assert f.attrs["sensor_preset"] == "waymo-top"
assert "intersection" in json.loads(f.attrs["scenario_hashes"])
prov = json.loads(f.attrs["provenance"]); assert "sumo" in prov and "embree" in prov
json.loads(f.attrs["label_map"]); json.loads(f.attrs["sensor_config"]); json.loads(f.attrs["grid_config"])
for split in ("train", "val", "test"):
    g = f[split]
    n = g["eogm"].shape[0]
    assert n == 1, (split, n)
    for name, dt, shape in (("eogm", "float32", (20, 2, H, W)), ("smgm", "uint8", (20, H, W)),
                            ("dynamic_mask", "uint8", (20, H, W)), ("ego_pose", "float64", (20, 3)),
                            ("agents", "float32", (20, M, 8)), ("agents_valid", "uint8", (20, M))):
        d = g[name]
        assert d.dtype == np.dtype(dt) and d.shape == (n,) + shape, (split, name, d.dtype, d.shape)
        assert d.chunks == (1,) + shape and d.compression == "gzip", (split, name, d.chunks)
    e = g["eogm"][...]
    assert (e >= 0).all() and (e <= 1).all() and (e.sum(axis=2) <= 1 + 1e-6).all(), split
    assert (e[:, :, 0] > 0.5).any() and (e[:, :, 1] > 0.5).any(), "no occupied or no free cells"
    s = g["smgm"][...]
    assert s.max() < 12 and (s == 10).any() and (s == 8).any(), np.bincount(s.ravel())
    assert g["agents_valid"][...].sum() > 0
    assert g["scenario"].asstr()[0] == "intersection" and g["start_step"][0] == 0 and g["run_seed"][0] > 0
print("ok")
)PY";
  const auto r = sh(py + " " + script.string() + " " + kReal.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ok"), std::string::npos) << r.out;
  // Exports: one SemanticKITTI folder and one tracks CSV per run.
  std::size_t kitti = 0, tracks = 0;
  for (const auto& e : fs::directory_iterator(kDir / "real_kitti")) {
    ASSERT_TRUE(fs::is_directory(e.path()));
    std::size_t bins = 0;
    for (const auto& b : fs::directory_iterator(e.path() / "velodyne")) bins += b.path().extension() == ".bin";
    EXPECT_EQ(bins, 20u) << e.path();
    EXPECT_TRUE(fs::exists(e.path() / "poses.txt"));
    ++kitti;
  }
  for (const auto& e : fs::directory_iterator(kDir / "real_tracks")) tracks += e.path().extension() == ".csv";
  EXPECT_EQ(kitti, 3u);
  EXPECT_EQ(tracks, 3u);
}

TEST(GenerateCli, ShardsMergedEqualTheFixture) {
  ASSERT_TRUE(fs::exists(kReal));
  const fs::path d = fresh("shards");
  for (int i = 0; i < 2; ++i) {
    const auto r = ogmsim("generate " + kScenario + kArgs + "--shard " + std::to_string(i) + "/2 --out " +
                          (d / ("s" + std::to_string(i) + ".h5")).string());
    ASSERT_EQ(r.code, 0) << r.out;
    if (i == 0) {
      EXPECT_NE(r.out.find("generate: done 100%"), std::string::npos) << r.out;  // plain lines off a TTY
    }
  }
  const auto r =
      ogmsim("merge " + (d / "s1.h5").string() + " " + (d / "s0.h5").string() + " --out " + (d / "merged.h5").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(io::datasetContentHash(d / "merged.h5"), io::datasetContentHash(kReal));
  // A shard given twice / a missing shard: one line, exit 2.
  const auto dup =
      ogmsim("merge " + (d / "s0.h5").string() + " " + (d / "s0.h5").string() + " --out " + (d / "dup.h5").string());
  EXPECT_EQ(dup.code, 2) << dup.out;
  EXPECT_EQ(lines(dup.out), 1) << dup.out;
  EXPECT_FALSE(fs::exists(d / "dup.h5"));
}

TEST(GenerateCli, StatsCarryTheContentHash) {
  ASSERT_TRUE(fs::exists(kReal));
  const fs::path d = fresh("stats");
  const auto r = ogmsim("--quiet generate " + kScenario + kArgs + "--jobs 2 --out " + (d / "s.h5").string() +
                        " --stats " + (d / "stats.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(d / "stats.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const std::string hash = j.at("content_hash").get<std::string>();
  EXPECT_EQ(hash.size(), 64u);
  EXPECT_EQ(hash, io::datasetContentHash(d / "s.h5"));
  EXPECT_EQ(hash, io::datasetContentHash(kReal));  // same arguments, same contents
  EXPECT_EQ(j.at("frames_simulated").get<int>(), 60);
  EXPECT_GT(j.at("process_wall_s").get<double>(), j.at("wall_s").get<double>());
  EXPECT_EQ(j.at("run_log").size(), 3u);
}

TEST(GenerateCli, KilledThenResumedEqualsTheFixture) {
  ASSERT_TRUE(fs::exists(kReal));
  const fs::path d = fresh("resume");
  const fs::path out = d / "r.h5";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = std::string(OGMSIM_BIN) + " --quiet generate " + kScenario + kArgs + "--jobs 1 --out " +
                            out.string() + " --export-tracks";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path first_part = d / "r.h5.partial" / "run-000000.h5";
  for (int i = 0; i < 3000 && !fs::exists(first_part); ++i) usleep(20000);
  kill(pid, SIGKILL);  // workers follow (PR_SET_PDEATHSIG)
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(fs::exists(first_part));
  ASSERT_FALSE(fs::exists(out)) << "finished before it could be interrupted";
  // Without --resume: refused with one line.
  auto r = ogmsim("generate " + kScenario + kArgs + "--out " + out.string() + " --export-tracks");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  r = ogmsim("--quiet generate " + kScenario + kArgs + "--jobs 2 --resume --out " + out.string() + " --export-tracks");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("(1 resumed)"), std::string::npos) << r.out;
  EXPECT_EQ(io::datasetContentHash(out), io::datasetContentHash(kReal));
  EXPECT_FALSE(fs::exists(d / "r.h5.partial"));
}

TEST(GenerateCli, BadInputIsOneLineAndExitTwo) {
  const fs::path d = fresh("bad");
  // Missing folder.
  auto r = ogmsim("generate " + kScenario + " --out " + (d / "nope" / "x.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("does not exist"), std::string::npos) << r.out;
  // Existing finished file without --force.
  std::ofstream(d / "done.h5") << "keep me";
  r = ogmsim("generate " + kScenario + " --out " + (d / "done.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
  EXPECT_EQ(fs::file_size(d / "done.h5"), 7u);
  // Bad --shard.
  r = ogmsim("generate " + kScenario + " --shard 2/2 --out " + (d / "s.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  // merge: a corrupt file, a foreign HDF5 file, a full dataset that is not a shard.
  std::ofstream(d / "corrupt.h5") << "\x89HDF\r\n\x1a\nnot really";
  r = ogmsim("merge " + (d / "corrupt.h5").string() + " --out " + (d / "m.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  const std::string py = SYSTEM_PYTHON3;
  if (!py.empty() && sh(py + " -c 'import h5py'").code == 0) {
    sh(py + " -c \"import h5py; h5py.File('" + (d / "foreign.h5").string() + "', 'w')['x'] = [1, 2, 3]\"");
    r = ogmsim("merge " + (d / "foreign.h5").string() + " --out " + (d / "m.h5").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("not an ogmsim dataset"), std::string::npos) << r.out;
  }
  if (fs::exists(kReal)) {
    r = ogmsim("merge " + kReal.string() + " --out " + (d / "m.h5").string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("not a shard"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(d / "m.h5"));
}

TEST(GenerateCli, FullDiskIsOneLineExitTwoAndNoFile) {
  const fs::path d = fresh("full");
  // 64 KiB file-size limit: the first run's part file cannot be written.
  const auto r = sh("ulimit -f 64; exec " + std::string(OGMSIM_BIN) + " --quiet generate " + kScenario +
                    " --sequences 1 --run-frames 20 --out " + (d / "f.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("disk full"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "f.h5"));
}
