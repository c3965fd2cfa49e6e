#include "io/kitti.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "core/pose.hpp"
#include "io/atomic.hpp"
#include "io/sensor_yaml.hpp"
#include "io/yaml.hpp"

namespace ogm::io {
namespace fs = std::filesystem;
using core::FineClass;

namespace {

std::string frameName(std::size_t i, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu%s", i, ext);
  return buf;
}

std::string row12(const Eigen::Isometry3d& t) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(12);
  const Eigen::Matrix4d m = t.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) s << (r || c ? " " : "") << m(r, c);
  }
  return s.str();
}

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw core::Error(file.string() + ": cannot write file");
}

template <typename T>
void writeBinary(const fs::path& file, const std::vector<T>& data) {
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(T)));
  out.close();
  if (!out) throw core::Error(file.string() + ": cannot write file");
}

std::uintmax_t fileSize(const fs::path& file) {
  std::error_code ec;
  const auto n = fs::file_size(file, ec);
  if (ec) throw core::Error(file.string() + ": cannot read file: " + ec.message());
  return n;
}

template <typename T>
std::vector<T> readBinary(const fs::path& file, std::size_t n) {
  std::vector<T> v(n);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw core::Error(file.string() + ": cannot open file");
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw core::Error(file.string() + ": short read");
  return v;
}

/// "KEY: 12 numbers" lines (calib.txt) or bare 12-number lines (poses.txt).
std::vector<double> parseNumbers(const std::string& line, const fs::path& file, int lineno) {
  std::istringstream s(line);
  std::vector<double> v;
  std::string tok;
  while (s >> tok) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw core::Error(file.string() + ":" + std::to_string(lineno) + ": not a number: '" + tok + "'");
    }
  }
  return v;
}

Eigen::Isometry3d fromRow12(const std::vector<double>& v, const fs::path& file, int lineno) {
  if (v.size() != 12) {
    throw core::Error(file.string() + ":" + std::to_string(lineno) + ": expected 12 numbers (3 x 4 matrix), got " +
                      std::to_string(v.size()));
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  }
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

}  // namespace

Eigen::Isometry3d kittiVeloToCam() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return t;
}

Eigen::Isometry3d egoPose3(const core::Pose2& pose, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.x, pose.y, z);
  return t;
}

std::array<int, 3> fineClassColorBgr(FineClass c) {
  switch (c) {
    case FineClass::kUndefined:
      return {0, 0, 0};
    case FineClass::kCar:
      return {245, 150, 100};
    case FineClass::kTruck:
      return {180, 30, 80};
    case FineClass::kBus:
      return {250, 80, 100};
    case FineClass::kOtherVehicle:
      return {255, 0, 0};
    case FineClass::kMotorcyclist:
      return {90, 30, 150};
    case FineClass::kBicyclist:
      return {200, 40, 255};
    case FineClass::kPedestrian:
      return {30, 30, 255};
    case FineClass::kSign:
      return {0, 0, 255};
    case FineClass::kTrafficLight:
      return {0, 255, 255};
    case FineClass::kPole:
      return {150, 240, 255};
    case FineClass::kConstructionCone:
      return {0, 128, 255};
    case FineClass::kBicycle:
      return {245, 230, 100};
    case FineClass::kMotorcycle:
      return {150, 60, 30};
    case FineClass::kBuilding:
      return {0, 200, 255};
    case FineClass::kVegetation:
      return {0, 175, 0};
    case FineClass::kTreeTrunk:
      return {0, 60, 135};
    case FineClass::kCurb:
      return {170, 255, 150};
    case FineClass::kRoad:
      return {255, 0, 255};
    case FineClass::kLaneMarker:
      return {255, 255, 255};
    case FineClass::kOtherGround:
      return {75, 0, 175};
    case FineClass::kWalkable:
      return {80, 240, 150};
    case FineClass::kSidewalk:
      return {75, 0, 75};
    case FineClass::kEgo:
      return {128, 128, 128};
  }
  return {0, 0, 0};
}

std::string kittiLabelsYaml(const std::array<std::uint64_t, core::kNumFineClasses>& counts) {
  std::uint64_t total = 0;
  for (auto n : counts) total += n;
  std::ostringstream y;
  y << "# ogmsim fine classes (Waymo Open Dataset v1.4 segmentation types, ego = 23) in the form of\n"
       "# SemanticKITTI's label configuration (semantic-kitti.yaml). learning_map: the SMGM label map.\n";
  y << "name: \"ogmsim\"\nlabels:\n";
  for (int i = 0; i < core::kNumFineClasses; ++i)
    y << "  " << i << ": \"" << core::fineClassName(static_cast<FineClass>(i)) << "\"\n";
  y << "color_map: # bgr\n";
  for (int i = 0; i < core::kNumFineClasses; ++i) {
    const auto c = fineClassColorBgr(static_cast<FineClass>(i));
    y << "  " << i << ": [" << c[0] << ", " << c[1] << ", " << c[2] << "]\n";
  }
  y << "content: # as a ratio with the total number of points\n";
  for (int i = 0; i < core::kNumFineClasses; ++i) {
    const double f =
        total ? static_cast<double>(counts[static_cast<std::size_t>(i)]) / static_cast<double>(total) : 0.0;
    y << "  " << i << ": " << std::setprecision(10) << f << "\n";
  }
  y << "# classes that are indistinguishable from single scan or inconsistent in\n"
       "# ground truth are mapped to their closest equivalent\n"
       "learning_map:\n";
  for (int i = 0; i < core::kNumFineClasses; ++i) {
    y << "  " << i << ": " << static_cast<int>(core::toSmgm(static_cast<FineClass>(i))) << "     # \""
      << core::fineClassName(static_cast<FineClass>(i)) << "\" -> \""
      << core::smgmClassName(core::toSmgm(static_cast<FineClass>(i))) << "\"\n";
  }
  y << "learning_map_inv: # inverse of previous map\n";
  const FineClass inv[core::kNumSmgmClasses] = {FineClass::kUndefined, FineClass::kCar,        FineClass::kTruck,
                                                FineClass::kBicyclist, FineClass::kPedestrian, FineClass::kSign,
                                                FineClass::kBuilding,  FineClass::kVegetation, FineClass::kRoad,
                                                FineClass::kSidewalk,  FineClass::kEgo,        FineClass::kUndefined};
  for (int i = 0; i < core::kNumSmgmClasses; ++i) {
    y << "  " << i << ": " << static_cast<int>(inv[i]) << "     # \""
      << core::smgmClassName(static_cast<core::SmgmClass>(i)) << "\"\n";
  }
  y << "learning_ignore: # Ignore classes\n";
  for (int i = 0; i < core::kNumSmgmClasses; ++i) y << "  " << i << ": " << (i == 0 ? "True" : "False") << "\n";
  y << "split: # sequence numbers\n  train:\n    - 0\n  valid: []\n  test: []\n";
  return y.str();
}

// ---- writer ---------------------------------------------------------------------------

KittiWriter::KittiWriter(fs::path dir, const core::SensorConfig& sensor, nlohmann::json provenance)
    : dir_(std::move(dir)), sensor_(sensor), provenance_(std::move(provenance)) {
  ensureWritableDir(dir_.parent_path().empty() ? fs::path(".") : dir_.parent_path());
  tmp_ = std::make_unique<AtomicPath>(dir_);
  std::error_code ec;
  fs::create_directories(tmp_->tmp() / "velodyne", ec);
  fs::create_directories(tmp_->tmp() / "labels", ec);
  if (ec) throw core::Error(tmp_->tmp().string() + ": cannot create folder: " + ec.message());
}

KittiWriter::~KittiWriter() = default;

void KittiWriter::write(const core::LabeledCloud& cloud, const core::Pose2& ego_pose, double ego_z, double time) {
  if (finished_) throw core::Error("KittiWriter::write(...) : " + dir_.string() + " is already finished");
  const Eigen::Isometry3d ego_to_sensor = core::mountTransform(sensor_.mount).inverse();
  const std::size_t n = cloud.size();
  std::vector<float> pts(4 * n);
  std::vector<std::uint32_t> labels(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = ego_to_sensor * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    pts[4 * i + 0] = static_cast<float>(p.x());
    pts[4 * i + 1] = static_cast<float>(p.y());
    pts[4 * i + 2] = static_cast<float>(p.z());
    pts[4 * i + 3] = cloud.intensity[i];
    if (cloud.instance[i] > 0xFFFFu) {
      throw core::Error("KittiWriter::write(...) : instance id " + std::to_string(cloud.instance[i]) +
                        " does not fit the 16 bits of a SemanticKITTI label");
    }
    labels[i] = static_cast<std::uint32_t>(cloud.label[i]) | (cloud.instance[i] << 16);
    if (cloud.label[i] < core::kNumFineClasses) ++counts_[cloud.label[i]];
  }
  const std::size_t idx = times_.size();
  writeBinary(tmp_->tmp() / "velodyne" / frameName(idx, ".bin"), pts);
  writeBinary(tmp_->tmp() / "labels" / frameName(idx, ".label"), labels);
  const Eigen::Isometry3d cam =
      egoPose3(ego_pose, ego_z) * core::mountTransform(sensor_.mount) * kittiVeloToCam().inverse();
  if (idx == 0) first_cam_ = cam;
  poses_.push_back(first_cam_.inverse() * cam);
  times_.push_back(time);
}

void KittiWriter::finish() {
  if (finished_) return;
  std::ostringstream poses, times, calib;
  for (const auto& p : poses_) poses << row12(p) << "\n";
  times << std::scientific << std::setprecision(6);
  for (double t : times_) times << (t - (times_.empty() ? 0.0 : times_.front())) << "\n";
  // A nominal camera (KITTI sequence 00's P0) so tools that expect P0..P3 find them.
  const char* P =
      "7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
      "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
      "1.000000000000e+00 0.000000000000e+00";
  for (int i = 0; i < 4; ++i) calib << "P" << i << ": " << P << "\n";
  calib << "Tr: " << row12(kittiVeloToCam()) << "\n";
  writeText(tmp_->tmp() / "poses.txt", poses.str());
  writeText(tmp_->tmp() / "times.txt", times.str());
  writeText(tmp_->tmp() / "calib.txt", calib.str());
  writeText(tmp_->tmp() / "labels.yaml", kittiLabelsYaml(counts_));
  YAML::Node meta;
  meta["sensor"] = sensorConfigToYaml(sensor_);
  meta["frames"] = static_cast<unsigned long long>(times_.size());
  meta["provenance"] = provenance_.dump();
  YAML::Emitter em;
  em << meta;
  writeText(tmp_->tmp() / "ogmsim.yaml",
            std::string("# ogmsim export: sensor configuration and provenance\n") + em.c_str() + "\n");
  tmp_->commit();
  finished_ = true;
}

// ---- reader ---------------------------------------------------------------------------

KittiReader::KittiReader(fs::path dir, std::optional<core::SensorMount> mount) : dir_(std::move(dir)) {
  const fs::path velo = dir_ / "velodyne";
  std::error_code ec;
  if (!fs::is_directory(velo, ec)) throw core::Error(velo.string() + ": no such folder (not a SemanticKITTI sequence)");
  for (const auto& e : fs::directory_iterator(velo)) {
    if (e.path().extension() == ".bin") bins_.push_back(e.path());
  }
  std::sort(bins_.begin(), bins_.end());
  has_labels_ = fs::is_directory(dir_ / "labels", ec);

  core::SensorMount m;
  m.z = 1.73;  // KITTI's Velodyne HDL-64E height above the ground
  if (fs::exists(dir_ / "ogmsim.yaml")) {
    const fs::path f = dir_ / "ogmsim.yaml";
    const YAML::Node root = loadYamlFile(f);
    checkKeys(f, root, "root", {"sensor", "frames", "provenance"});
    sensor_ = parseSensorConfig(root["sensor"], f);
    m = sensor_->mount;
    columns_ = sensor_->columns;
  }
  if (mount) m = *mount;
  sensor_to_ego_ = core::mountTransform(m);

  tr_ = kittiVeloToCam();
  if (fs::exists(dir_ / "calib.txt")) {
    std::ifstream in(dir_ / "calib.txt");
    std::string line;
    int no = 0;
    bool found = false;
    while (std::getline(in, line)) {
      ++no;
      if (line.rfind("Tr:", 0) == 0) {
        tr_ = fromRow12(parseNumbers(line.substr(3), dir_ / "calib.txt", no), dir_ / "calib.txt", no);
        found = true;
      }
    }
    if (!found) throw core::Error((dir_ / "calib.txt").string() + ": no 'Tr:' line");
  }
  if (fs::exists(dir_ / "poses.txt")) {
    std::ifstream in(dir_ / "poses.txt");
    std::string line;
    int no = 0;
    while (std::getline(in, line)) {
      ++no;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      cam_poses_.push_back(fromRow12(parseNumbers(line, dir_ / "poses.txt", no), dir_ / "poses.txt", no));
    }
    if (cam_poses_.size() != bins_.size()) {
      throw core::Error((dir_ / "poses.txt").string() + ": " + std::to_string(cam_poses_.size()) + " poses for " +
                        std::to_string(bins_.size()) + " sweeps");
    }
  }
  if (fs::exists(dir_ / "times.txt")) {
    std::ifstream in(dir_ / "times.txt");
    std::string line;
    int no = 0;
    while (std::getline(in, line)) {
      ++no;
      const auto v = parseNumbers(line, dir_ / "times.txt", no);
      if (v.empty()) continue;
      if (v.size() != 1)
        throw core::Error((dir_ / "times.txt").string() + ":" + std::to_string(no) + ": expected one number");
      times_.push_back(v[0]);
    }
    if (times_.size() != bins_.size()) {
      throw core::Error((dir_ / "times.txt").string() + ": " + std::to_string(times_.size()) + " times for " +
                        std::to_string(bins_.size()) + " sweeps");
    }
  }
}

std::vector<float> KittiReader::readRaw(std::size_t i) const {
  if (i >= bins_.size()) {
    throw core::Error("KittiReader::read(...) : frame " + std::to_string(i) + " out of range (" +
                      std::to_string(bins_.size()) + " sweeps in " + dir_.string() + ")");
  }
  const fs::path& f = bins_[i];
  const auto bytes = fileSize(f);
  if (bytes % 16 != 0) {
    throw core::Error(f.string() + ": size " + std::to_string(bytes) +
                      " bytes is not a multiple of 16 (float32 x, y, z, remission per point)");
  }
  return readBinary<float>(f, bytes / 4);
}

std::vector<std::uint32_t> KittiReader::readLabels(std::size_t i) const {
  if (!has_labels_ || i >= bins_.size()) return {};
  const fs::path f = dir_ / "labels" / (bins_[i].stem().string() + ".label");
  if (!fs::exists(f)) return {};
  const auto bytes = fileSize(f);
  if (bytes % 4 != 0)
    throw core::Error(f.string() + ": size " + std::to_string(bytes) + " bytes is not a multiple of 4");
  return readBinary<std::uint32_t>(f, bytes / 4);
}

core::LabeledCloud KittiReader::read(std::size_t i) const {
  const auto raw = readRaw(i);
  const std::size_t n = raw.size() / 4;
  std::vector<std::uint32_t> labels;
  if (has_labels_) {
    const fs::path f = dir_ / "labels" / (bins_[i].stem().string() + ".label");
    if (fs::exists(f)) {
      labels = readLabels(i);
      if (labels.size() != n) {
        throw core::Error(f.string() + ": " + std::to_string(labels.size()) + " labels for " + std::to_string(n) +
                          " points in " + bins_[i].string());
      }
    }
  }
  core::LabeledCloud c;
  c.timestamp = time(i);
  c.reserve(n);
  const Eigen::Matrix3d R = sensor_to_ego_.linear();
  const Eigen::Vector3d t = sensor_to_ego_.translation();
  const bool identity_rot = R.isIdentity(0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d ps(raw[4 * k], raw[4 * k + 1], raw[4 * k + 2]);
    const Eigen::Vector3d pe = identity_rot ? Eigen::Vector3d(ps + t) : Eigen::Vector3d(R * ps + t);
    core::LabeledPoint p;
    p.x = static_cast<float>(pe.x());
    p.y = static_cast<float>(pe.y());
    p.z = static_cast<float>(pe.z());
    p.intensity = raw[4 * k + 3];
    p.range = static_cast<float>(ps.norm());
    const double az = std::atan2(ps.y(), ps.x());
    int col = static_cast<int>(std::floor((core::kPi - az) / (2.0 * core::kPi) * columns_));
    p.column = static_cast<std::uint16_t>(((col % columns_) + columns_) % columns_);
    if (!labels.empty()) {
      p.label = static_cast<std::uint16_t>(labels[k] & 0xFFFFu);
      p.instance = labels[k] >> 16;
    }
    c.push_back(p);
  }
  return c;
}

Eigen::Isometry3d KittiReader::veloPose(std::size_t i) const {
  if (i >= cam_poses_.size()) return Eigen::Isometry3d::Identity();
  return tr_.inverse() * cam_poses_[i] * tr_;
}

core::Pose2 KittiReader::egoPose(std::size_t i) const {
  const Eigen::Isometry3d ego = sensor_to_ego_ * veloPose(i) * sensor_to_ego_.inverse();
  const Eigen::Vector3d x = ego.linear().col(0);
  return {ego.translation().x(), ego.translation().y(), std::atan2(x.y(), x.x())};
}

}  // namespace ogm::io
