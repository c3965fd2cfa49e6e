#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/config/sensor.hpp"
#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/grids_h5.hpp"
#include "io/kitti.hpp"
#include "pipeline/grid_kitti.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir(const std::string& name) {
  const fs::path d = fs::path(OGM_BINARY_DIR) / "test_tmp" / "grid_kitti" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

// A short drive down a synthetic street, with a car crossing ahead.
std::vector<core::LabeledCloud> drive(int frames, std::vector<core::Pose2>& poses) {
  std::vector<core::LabeledCloud> clouds;
  for (int t = 0; t < frames; ++t) {
    grid::SyntheticScene sc = grid::syntheticStreet();
    sc.columns = 900;
    const double ego_x = 0.83 * t;
    for (auto& b : sc.boxes) b.x -= ego_x;  // the world moves back as the ego drives along +x
    sc.boxes.push_back({12.0 - ego_x, -6.0 + 1.1 * t, 1.57, 4.4, 1.8, 0.25, 1.4,
                        static_cast<std::uint16_t>(core::FineClass::kCar), 40});
    clouds.push_back(grid::syntheticSweep(sc));
    poses.push_back({100.0 + ego_x, 50.0, 0.0});
  }
  return clouds;
}

fs::path exportKitti(const std::string& name, const std::vector<core::LabeledCloud>& clouds,
                     const std::vector<core::Pose2>& poses) {
  const fs::path dir = tmpDir(name);
  io::KittiWriter w(dir, core::SensorConfig{});
  for (std::size_t t = 0; t < clouds.size(); ++t) w.write(clouds[t], poses[t], 0.0, 0.1 * static_cast<double>(t));
  w.finish();
  return dir;
}

std::size_t differing(const std::vector<float>& a, const std::vector<float>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += std::abs(a[i] - b[i]) > 1e-5f;
  return n;
}

}  // namespace

TEST(GridKitti, GridFromTheExportEqualsTheInMemoryGrid) {
  std::vector<core::Pose2> poses;
  const auto clouds = drive(6, poses);
  const fs::path dir = exportKitti("roundtrip", clouds, poses);
  const fs::path out = dir.parent_path() / "roundtrip.h5";
  pipeline::GridKittiOptions o;
  o.kitti = dir;
  o.out = out;
  const auto r = pipeline::runGridKitti(o);
  EXPECT_EQ(r.frames, 6u);
  EXPECT_EQ(r.summary["labels"], "ogmsim");  // picked from the export's labels.yaml
  const io::GridsFile g = io::readGrids(out);
  ASSERT_EQ(g.frames.size(), 6u);

  grid::GridBuilder b(core::GridBuilderConfig{});
  for (std::size_t t = 0; t < clouds.size(); ++t) {
    b.addSweep(clouds[t], poses[t], t);
    const core::Frame& f = g.frames[t];
    // Points pass through float32 in the sensor frame and back: a point on a cell
    // boundary may land one cell over, so allow a handful of cells (of 16384).
    EXPECT_LE(differing(f.eogm.occ, b.eogm().occ), 8u) << t;
    EXPECT_LE(differing(f.eogm.free, b.eogm().free), 8u) << t;
    std::size_t smgm = 0;
    for (std::size_t i = 0; i < f.smgm.ids.size(); ++i) smgm += f.smgm.ids[i] != b.smgm().ids[i];
    EXPECT_LE(smgm, 8u) << t;
    // Poses are relative to frame 0 in the export.
    EXPECT_NEAR(f.ego_pose.x, poses[t].x - poses[0].x, 1e-4);
  }
  EXPECT_GE(r.summary["ground_removal"]["precision"].get<double>(), 0.95);
  EXPECT_GE(r.summary["ground_removal"]["recall"].get<double>(), 0.95);
}

TEST(GridKitti, SemanticKittiIdsMovingLabelsAndDatasetWindows) {
  std::vector<core::Pose2> poses;
  auto clouds = drive(24, poses);
  // Relabel as SemanticKITTI: road 40, sidewalk 48, building 50, car 10, the crossing car
  // (instance 40) moving-car 252.
  for (auto& c : clouds) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      const auto f = static_cast<core::FineClass>(c.label[i]);
      std::uint16_t raw = 0;
      switch (f) {
        case core::FineClass::kRoad:
          raw = 40;
          break;
        case core::FineClass::kSidewalk:
          raw = 48;
          break;
        case core::FineClass::kCurb:
          raw = 48;
          break;
        case core::FineClass::kBuilding:
          raw = 50;
          break;
        case core::FineClass::kPole:
          raw = 80;
          break;
        case core::FineClass::kBus:
          raw = 13;
          break;
        case core::FineClass::kCar:
          raw = c.instance[i] == 40 ? 252 : 10;
          break;
        default:
          raw = 0;
      }
      c.label[i] = raw;
    }
  }
  const fs::path dir = exportKitti("semkitti", clouds, poses);
  fs::remove(dir / "labels.yaml");
  fs::remove(dir / "ogmsim.yaml");  // as a real SemanticKITTI sequence: no ogmsim files
  {
    std::ofstream y(dir / "labels.yaml");
    y << "name: \"semantic-kitti\"\nlabels:\n  0: \"unlabeled\"\n  10: \"car\"\n  40: \"road\"\n  252: "
         "\"moving-car\"\n";
  }
  pipeline::GridKittiOptions o;
  o.kitti = dir;
  o.out = dir.parent_path() / "semkitti.h5";
  o.mount_height = 2.1;  // the synthetic sensor's height (ogmsim.yaml removed)
  o.dataset = dir.parent_path() / "semkitti_dataset.h5";
  o.stride = 2;
  const auto r = pipeline::runGridKitti(o);
  EXPECT_EQ(r.summary["labels"], "semantickitti");
  EXPECT_EQ(r.windows, 3u);  // windows at 0, 2, 4 of 24 frames
  const io::GridsFile g = io::readGrids(o.out);
  ASSERT_EQ(g.frames.size(), 24u);
  // The moving car is in the dynamic mask; the parked ones are not.
  const core::Frame& f = g.frames[5];
  std::size_t dyn = 0;
  for (auto v : f.dynamic_mask) dyn += v;
  EXPECT_GT(dyn, 5u);
  const core::GridSpec& s = g.attributes.grid;
  const auto parked = s.cellOrThrow(-4.5 - 0.83 * 5 + 2.0, 5.6 - 0.9);  // a parked car's inner side
  EXPECT_EQ(f.dynamic_mask[s.index(parked.row, parked.col)], 0);
  // SMGM ids came through the SemanticKITTI map.
  std::size_t cars = 0, road = 0;
  for (auto v : f.smgm.ids) {
    cars += v == static_cast<int>(core::SmgmClass::kCar);
    road += v == static_cast<int>(core::SmgmClass::kRoad);
  }
  EXPECT_GT(cars, 10u);
  EXPECT_GT(road, 1000u);
  // Dataset layout for predict/evaluate.
  io::DatasetReader ds(o.dataset);
  EXPECT_EQ(ds.size(io::Split::kTest), 3u);
  const core::Sequence seq = ds.sequence(io::Split::kTest, 1);
  EXPECT_EQ(seq.start_step, 2);
  EXPECT_EQ(seq.frames[0].eogm.occ, g.frames[2].eogm.occ);
}

TEST(GridKitti, BadInput) {
  pipeline::GridKittiOptions o;
  o.kitti = tmpDir("missing");
  o.out = o.kitti.parent_path() / "missing.h5";
  EXPECT_THROW(pipeline::runGridKitti(o), core::Error);
  EXPECT_FALSE(fs::exists(o.out));
  EXPECT_THROW(pipeline::resolveLabelMap("nonsense", o.kitti), core::Error);
  std::vector<core::Pose2> poses;
  const fs::path dir = exportKitti("bad", drive(1, poses), poses);
  o.kitti = dir;
  o.mount_height = -1.0;
  EXPECT_THROW(pipeline::runGridKitti(o), core::Error);
  o.mount_height.reset();
  o.grid = "no_such_preset";
  EXPECT_THROW(pipeline::runGridKitti(o), core::Error);
  EXPECT_FALSE(fs::exists(o.out));
  // A label-map file with an unknown class names file and line.
  const fs::path map = dir.parent_path() / "bad_map.yaml";
  std::ofstream(map) << "map:\n  10: car\n  11: spaceship\n";
  try {
    pipeline::loadLabelMap(map);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_map.yaml:3"), std::string::npos) << e.what();
  }
  std::ofstream(map) << "map:\n  10: car\n  252: car\nmoving: [252]\n";
  const auto m = pipeline::loadLabelMap(map);
  EXPECT_EQ(m.fine[252], static_cast<int>(core::FineClass::kCar));
  EXPECT_EQ(m.moving[252], 1);
  EXPECT_EQ(m.moving[10], 0);
}
