// The LiDAR stage of `ogmsim simulate` (pipeline::runSimulate): SemanticKITTI export,
// instance table, points_per_class and timing_ms.lidar in summary.json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/kitti.hpp"
#include "pipeline/scenario_run.hpp"
#include "tests/support/shell.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {

struct TmpDir {
  fs::path path = fs::temp_directory_path() / ("ogm-simulate-lidar-" + std::to_string(::getpid()));
  TmpDir() { fs::create_directories(path); }
  ~TmpDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

using ogm_test::slurp;

pipeline::SimulateResult run(const fs::path& out) {
  pipeline::SimulateOptions o;
  o.scenario = fs::path(OGM_SOURCE_DIR) / "scenarios" / "intersection.yaml";
  o.out = out;
  o.frames = 4;
  o.export_kitti = true;
  return pipeline::runSimulate(o);
}

}  // namespace

TEST(SimulateLidar, ExportsSemanticKittiAndCountsPointsPerClass) {
  TmpDir d;
  const auto r = run(d.path / "a");
  const fs::path seq = d.path / "a" / "kitti" / "sequences" / "00";
  const io::KittiReader k(seq);
  ASSERT_EQ(k.size(), 4u);
  ASSERT_TRUE(k.sensor().has_value());
  std::uint64_t points = 0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const auto c = k.read(i);
    EXPECT_GT(c.size(), 50000u);
    points += c.size();
  }
  const auto& s = r.summary;
  ASSERT_TRUE(s.contains("points_per_class"));
  std::uint64_t sum = 0;
  for (const auto& [name, n] : s["points_per_class"].items()) sum += n.get<std::uint64_t>();
  EXPECT_EQ(sum, points);
  EXPECT_EQ(s["points_per_class"].size(), static_cast<std::size_t>(core::kNumFineClasses));
  for (const char* c : {"road", "sidewalk", "building", "other_ground", "car"}) {
    EXPECT_GT(s["points_per_class"][c].get<std::uint64_t>(), 0u) << c;
  }
  EXPECT_GT(s["timing_ms"]["lidar"].get<double>(), 0.0);
  EXPECT_EQ(s["lidar"]["rays_per_sweep"].get<int>(), 64 * 2650);
  const std::string inst = slurp(d.path / "a" / "instances.csv");
  EXPECT_EQ(inst.rfind("instance,id\n", 0), 0u);
  EXPECT_NE(inst.find("1," + r.ego_id + "\n"), std::string::npos) << inst;
  // On disk, the summary says the same.
  const auto on_disk = nlohmann::json::parse(slurp(d.path / "a" / "summary.json"));
  EXPECT_EQ(on_disk["points_per_class"], s["points_per_class"]);
}

TEST(SimulateLidar, SameScenarioSameSweeps) {
  TmpDir d;
  run(d.path / "a");
  run(d.path / "b");
  for (const char* f : {"velodyne/000000.bin", "velodyne/000003.bin", "labels/000003.label", "poses.txt"}) {
    const auto a = slurp(d.path / "a" / "kitti" / "sequences" / "00" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, slurp(d.path / "b" / "kitti" / "sequences" / "00" / f)) << f;
  }
}
