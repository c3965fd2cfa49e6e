#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iterator>

#include "core/error.hpp"
#include "io/kitti.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

core::LabeledCloud makeCloud(int frame, std::size_t n) {
  core::LabeledCloud c;
  c.timestamp = 0.1 * frame;
  for (std::size_t i = 0; i < n; ++i) {
    core::LabeledPoint p;
    p.x = static_cast<float>(std::sin(0.1 * i + frame) * 20.0);
    p.y = static_cast<float>(std::cos(0.07 * i) * 15.0);
    p.z = static_cast<float>(0.01 * (i % 300));
    p.intensity = static_cast<float>((i % 100) / 100.0);
    p.label = static_cast<std::uint16_t>(i % core::kNumFineClasses);  // ego (23) included
    p.instance = static_cast<std::uint32_t>(i % 7 == 0 ? 1 + i % 500 : 0);
    c.push_back(p);
  }
  return c;
}

using ogm_test::slurp;

core::SensorConfig sensor() {
  core::SensorConfig s = core::sensorPreset("waymo-top");
  s.mount.x = 0.5;
  s.mount.z = 2.1;
  return s;
}

const core::Pose2 kPoses[3] = {{100.0, 50.0, 0.3}, {101.5, 50.4, 0.35}, {103.0, 51.0, 0.4}};

void writeSequence(const fs::path& dir) {
  io::KittiWriter w(dir, sensor(), nlohmann::json{{"ogmsim", "test"}});
  for (int f = 0; f < 3; ++f) w.write(makeCloud(f, 1000 + 10 * f), kPoses[f], 0.2 * f, 10.0 + 0.1 * f);
  EXPECT_EQ(w.frames(), 3u);
  w.finish();
}

}  // namespace

TEST(Kitti, RoundTripWriteReadIdentical) {
  const fs::path root = freshDir("ogm_kitti_rt");
  const fs::path seq = root / "kitti" / "sequences" / "00";
  writeSequence(seq);
  for (const char* f : {"poses.txt", "calib.txt", "times.txt", "labels.yaml", "ogmsim.yaml", "velodyne/000002.bin",
                        "labels/000002.label"}) {
    EXPECT_TRUE(fs::exists(seq / f)) << f;
  }
  const io::KittiReader r(seq);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r.hasLabels());
  ASSERT_TRUE(r.sensor().has_value());
  EXPECT_DOUBLE_EQ(r.sensor()->mount.x, 0.5);
  for (int f = 0; f < 3; ++f) {
    const auto orig = makeCloud(f, 1000 + 10 * f);
    const auto back = r.read(static_cast<std::size_t>(f));
    ASSERT_EQ(back.size(), orig.size());
    for (std::size_t i = 0; i < orig.size(); ++i) {
      EXPECT_NEAR(back.x[i], orig.x[i], 1e-5);
      EXPECT_NEAR(back.y[i], orig.y[i], 1e-5);
      EXPECT_NEAR(back.z[i], orig.z[i], 1e-5);
      EXPECT_EQ(back.intensity[i], orig.intensity[i]);
      EXPECT_EQ(back.label[i], orig.label[i]);
      EXPECT_EQ(back.instance[i], orig.instance[i]);
    }
    EXPECT_NEAR(r.time(static_cast<std::size_t>(f)), 0.1 * f, 1e-6);
    // Ego poses come back relative to frame 0.
    const core::Pose2 rel = kPoses[0].between(kPoses[f]);
    const core::Pose2 got = r.egoPose(static_cast<std::size_t>(f));
    EXPECT_NEAR(got.x, rel.x, 1e-6);
    EXPECT_NEAR(got.y, rel.y, 1e-6);
    EXPECT_NEAR(got.yaw, rel.yaw, 1e-9);
    EXPECT_NEAR(r.veloPose(static_cast<std::size_t>(f)).translation().z(), 0.2 * f, 1e-9);
  }
  // Writing what was read gives the same bytes.
  const fs::path seq2 = root / "again";
  {
    io::KittiWriter w(seq2, sensor());
    for (int f = 0; f < 3; ++f) w.write(r.read(static_cast<std::size_t>(f)), kPoses[f], 0.2 * f, 10.0 + 0.1 * f);
    w.finish();
  }
  for (const char* f : {"velodyne/000000.bin", "velodyne/000002.bin", "labels/000001.label", "poses.txt", "calib.txt",
                        "times.txt", "labels.yaml"}) {
    EXPECT_EQ(slurp(seq / f), slurp(seq2 / f)) << f;
  }
  fs::remove_all(root);
}

TEST(Kitti, LabelsYamlIsInSemanticKittiFormWithEveryClass) {
  const fs::path root = freshDir("ogm_kitti_yaml");
  writeSequence(root / "00");
  const YAML::Node y = YAML::LoadFile((root / "00" / "labels.yaml").string());
  for (const char* k :
       {"labels", "color_map", "content", "learning_map", "learning_map_inv", "learning_ignore", "split"})
    EXPECT_TRUE(y[k].IsDefined()) << k;
  for (int i = 0; i < core::kNumFineClasses; ++i) {
    EXPECT_EQ(y["labels"][i].as<std::string>(), std::string(core::fineClassName(static_cast<core::FineClass>(i))));
    EXPECT_EQ(y["color_map"][i].size(), 3u);
    EXPECT_EQ(y["learning_map"][i].as<int>(), static_cast<int>(core::toSmgm(static_cast<core::FineClass>(i))));
  }
  EXPECT_EQ(y["labels"][23].as<std::string>(), "ego");
  double sum = 0;
  for (int i = 0; i < core::kNumFineClasses; ++i) sum += y["content"][i].as<double>();
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // calib.txt carries Tr (velodyne -> cam0) and P0..P3; poses are 3 x 4.
  const std::string calib = slurp(root / "00" / "calib.txt");
  for (const char* k : {"P0:", "P1:", "P2:", "P3:", "Tr:"}) EXPECT_NE(calib.find(k), std::string::npos) << k;
  std::ifstream poses(root / "00" / "poses.txt");
  std::string line;
  std::getline(poses, line);
  std::istringstream s(line);
  std::vector<double> v{std::istream_iterator<double>(s), std::istream_iterator<double>()};
  ASSERT_EQ(v.size(), 12u);
  EXPECT_DOUBLE_EQ(v[0], 1.0);  // frame 0 is the identity
  EXPECT_DOUBLE_EQ(v[3], 0.0);
  fs::remove_all(root);
}

TEST(Kitti, BadFilesAreErrorsNamingTheFile) {
  const fs::path root = freshDir("ogm_kitti_bad");
  writeSequence(root / "00");
  const fs::path bin = root / "00" / "velodyne" / "000001.bin";
  {
    std::ofstream out(bin, std::ios::binary | std::ios::app);
    out.write("abc", 3);  // no longer a multiple of 16 bytes
  }
  const io::KittiReader r(root / "00");
  try {
    r.read(1);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("000001.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("multiple of 16"), std::string::npos) << e.what();
  }
  const fs::path label = root / "00" / "labels" / "000002.label";
  fs::resize_file(label, fs::file_size(label) - 8);
  try {
    r.read(2);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("000002.label"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(r.read(0));
  EXPECT_THROW(io::KittiReader(root / "missing"), core::Error);
  // A poses.txt that does not match the sweeps.
  { std::ofstream(root / "00" / "poses.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n"; }
  EXPECT_THROW(io::KittiReader(root / "00"), core::Error);
  fs::remove_all(root);
}

TEST(Kitti, UnfinishedWriterLeavesNothingBehind) {
  const fs::path root = freshDir("ogm_kitti_tmp");
  {
    io::KittiWriter w(root / "00", sensor());
    w.write(makeCloud(0, 10), kPoses[0], 0.0, 0.0);
  }
  EXPECT_FALSE(fs::exists(root / "00"));
  EXPECT_TRUE(fs::is_empty(root));
  fs::remove_all(root);
}

TEST(Kitti, InstanceBeyond16BitsIsRejected) {
  const fs::path root = freshDir("ogm_kitti_inst");
  io::KittiWriter w(root / "00", sensor());
  auto c = makeCloud(0, 3);
  c.instance[1] = 70000;
  EXPECT_THROW(w.write(c, kPoses[0], 0.0, 0.0), core::Error);
  fs::remove_all(root);
}
