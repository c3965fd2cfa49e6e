// The grid stage inside `ogmsim simulate`: grids.h5 and the ground-removal summary on
// bundled scenarios, and the SemanticKITTI export read back through `ogmsim grid --kitti`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/grids_h5.hpp"
#include "pipeline/grid_kitti.hpp"
#include "pipeline/grid_stage.hpp"
#include "pipeline/scenario_run.hpp"

namespace fs = std::filesystem;
using namespace ogm;

namespace {

const fs::path kScenarios = fs::path(OGM_SOURCE_DIR) / "scenarios";

struct TmpDir {
  fs::path path = fs::temp_directory_path() / ("ogm-grid-stage-" + std::to_string(::getpid()));
  TmpDir() { fs::create_directories(path); }
  ~TmpDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

pipeline::SimulateResult simulate(const fs::path& out, const std::string& scenario, int frames, bool kitti) {
  pipeline::SimulateOptions o;
  o.scenario = kScenarios / (scenario + ".yaml");
  o.out = out;
  o.frames = frames;
  o.export_kitti = kitti;
  return pipeline::runSimulate(o);
}

std::size_t differing(const std::vector<float>& a, const std::vector<float>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += std::abs(a[i] - b[i]) > 1e-5f;
  return n;
}

}  // namespace

// Ground removal against the simulator's labels: >= 0.95 precision and recall on the
// flat intersection and on urban_grid, the bundled scenario with elevation (the fixed
// height threshold fails there: tests/grid/test_ground_removal.cpp shows the same on an
// analytic ramp, and docs/GRID.md lists every scenario's figures).
class GroundOnScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(GroundOnScenario, PrecisionAndRecallAtLeast095) {
  TmpDir tmp;
  const auto r = simulate(tmp.path / "run", GetParam(), 5, false);
  const auto& g = r.summary["ground_removal"];
  EXPECT_EQ(g["method"], "region_growing");
  EXPECT_GE(g["precision"].get<double>(), 0.95) << r.summary.dump(2);
  EXPECT_GE(g["recall"].get<double>(), 0.95) << r.summary.dump(2);
  EXPECT_GT(g["points_scored"].get<double>(), 1e5);
  EXPECT_EQ(r.summary["grid"]["non_finite_points"], 0);
  EXPECT_TRUE(r.summary["timing_ms"].contains("grid"));
  const io::GridsFile grids = io::readGrids(tmp.path / "run" / "grids.h5");
  ASSERT_EQ(grids.frames.size(), 5u);
  EXPECT_EQ(grids.attributes.grid, core::GridSpec{});
  // The ego is at the centre: ego mass 1 and label ego there; some cells are free and
  // some occupied; moving agents, when any, carry agent records.
  const core::Frame& f = grids.frames.back();
  const core::GridSpec s = grids.attributes.grid;
  const std::size_t centre = s.index(s.rows / 2, s.cols / 2);
  EXPECT_FLOAT_EQ(f.eogm.occ[centre], 1.f);
  EXPECT_EQ(f.smgm.ids[centre], static_cast<int>(core::SmgmClass::kEgo));
  std::size_t free = 0, occ = 0;
  for (std::size_t i = 0; i < s.cellCount(); ++i) {
    free += f.eogm.free[i] > 0.5f;
    occ += f.eogm.occ[i] > 0.5f;
  }
  EXPECT_GT(free, 2000u);
  EXPECT_GT(occ, 100u);
}

INSTANTIATE_TEST_SUITE_P(Bundled, GroundOnScenario, ::testing::Values("intersection", "urban_grid"));

// `ogmsim simulate --export-kitti` then `ogmsim grid --kitti` on the export: the grids
// match those built in memory during the run.
TEST(GridStage, GridFromTheKittiExportEqualsTheInMemoryGrid) {
  TmpDir tmp;
  simulate(tmp.path / "run", "intersection", 6, true);
  // The export does not carry the ego's box: give its footprint through a grid file.
  std::ifstream tracks(tmp.path / "run" / "tracks.csv");
  std::string line, length, width;
  while (std::getline(tracks, line)) {
    if (line.size() < 2 || line.substr(line.size() - 2) != ",1") continue;  // is_ego
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    length = f[8];
    width = f[9];
    break;
  }
  ASSERT_FALSE(length.empty());
  std::ofstream(tmp.path / "grid.yaml") << "measurement:\n  ego_length: " << length << "\n  ego_width: " << width
                                        << "\n";
  pipeline::GridKittiOptions o;
  o.kitti = tmp.path / "run" / "kitti" / "sequences" / "00";
  o.out = tmp.path / "from_kitti.h5";
  o.grid = (tmp.path / "grid.yaml").string();
  const auto r = pipeline::runGridKitti(o);
  EXPECT_EQ(r.summary["labels"], "ogmsim");
  const io::GridsFile mem = io::readGrids(tmp.path / "run" / "grids.h5");
  const io::GridsFile disk = io::readGrids(o.out);
  ASSERT_EQ(mem.frames.size(), 6u);
  ASSERT_EQ(disk.frames.size(), 6u);
  for (std::size_t t = 0; t < 6; ++t) {
    const core::Frame &a = mem.frames[t], &b = disk.frames[t];
    // Points go through float32 in the sensor frame and back (and poses through the
    // KITTI cam0 chain), so a point on a cell boundary may land one cell over: allow a
    // few dozen of 16384 cells.
    EXPECT_LE(differing(a.eogm.occ, b.eogm.occ), 40u) << t;
    EXPECT_LE(differing(a.eogm.free, b.eogm.free), 40u) << t;
    std::size_t smgm = 0;
    for (std::size_t i = 0; i < a.smgm.ids.size(); ++i) smgm += a.smgm.ids[i] != b.smgm.ids[i];
    EXPECT_LE(smgm, 40u) << t;
  }
}

// urban_grid is the bundled scenario with elevation (nodes perturbed by up to 1.5 m): a
// fixed height threshold misses the 0.95 bar there, the region growing holds it.
TEST(GridStage, FixedThresholdFailsOnTheElevatedScenarioWhereRegionGrowingHolds) {
  TmpDir tmp;
  simulate(tmp.path / "run", "urban_grid", 5, true);
  std::ofstream(tmp.path / "fixed.yaml") << "ground:\n  method: fixed_height\n";
  pipeline::GridKittiOptions o;
  o.kitti = tmp.path / "run" / "kitti" / "sequences" / "00";
  o.out = tmp.path / "fixed.h5";
  o.grid = (tmp.path / "fixed.yaml").string();
  const auto fixed = pipeline::runGridKitti(o).summary["ground_removal"];
  o.out = tmp.path / "rg.h5";
  o.grid = "default";
  const auto rg = pipeline::runGridKitti(o).summary["ground_removal"];
  EXPECT_EQ(fixed["method"], "fixed_height");
  EXPECT_LT(std::min(fixed["precision"].get<double>(), fixed["recall"].get<double>()), 0.95) << fixed.dump();
  EXPECT_GE(rg["precision"].get<double>(), 0.95) << rg.dump();
  EXPECT_GE(rg["recall"].get<double>(), 0.95) << rg.dump();
}
