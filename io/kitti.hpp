#pragma once
// SemanticKITTI sequence layout (Behley et al., "SemanticKITTI", ICCV 2019; KITTI
// odometry conventions, Geiger et al. 2012):
//
//   DIR/velodyne/NNNNNN.bin   float32 x, y, z, remission per point, sensor frame
//   DIR/labels/NNNNNN.label   uint32 per point: class id (low 16 bits) | instance << 16
//   DIR/poses.txt             cam0 pose of each frame relative to frame 0, 3 x 4 row-major
//   DIR/calib.txt             P0..P3 and Tr (velodyne -> cam0)
//   DIR/times.txt             seconds since frame 0
//   DIR/labels.yaml           class ids in SemanticKITTI's label-config form
//   DIR/ogmsim.yaml           (ogmsim only) sensor configuration + provenance
//
// Class ids are ogmsim's fine classes (core::FineClass, Waymo v1.4 + ego = 23).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config/sensor.hpp"
#include "core/labeled_cloud.hpp"
#include "core/pose.hpp"

namespace ogm::io {

class AtomicPath;

/// Tr of calib.txt: velodyne (x fwd, y left, z up) -> cam0 (x right, y down, z fwd).
Eigen::Isometry3d kittiVeloToCam();
/// World <- ego as a 3-D isometry from the SE(2) pose and the ground height.
Eigen::Isometry3d egoPose3(const core::Pose2& pose, double z);

/// Writes one sequence folder atomically: frames go to a temporary folder beside `dir`,
/// finish() writes the text files and renames it into place; destroying an unfinished
/// writer leaves nothing behind.
class KittiWriter {
 public:
  /// Throws core::Error if the parent of `dir` cannot be created or written.
  KittiWriter(std::filesystem::path dir, const core::SensorConfig& sensor, nlohmann::json provenance = {});
  ~KittiWriter();
  KittiWriter(const KittiWriter&) = delete;
  KittiWriter& operator=(const KittiWriter&) = delete;

  /// Append one sweep (ego frame) taken at `time` with the ego at (pose, z). Points go to
  /// the sensor frame through the mount pose. Throws core::Error on a write failure or an
  /// instance id above 65535.
  void write(const core::LabeledCloud& cloud, const core::Pose2& ego_pose, double ego_z, double time);
  std::size_t frames() const { return times_.size(); }
  /// Points per fine class over all frames written.
  const std::array<std::uint64_t, core::kNumFineClasses>& pointsPerClass() const { return counts_; }
  /// Write poses/calib/times/labels.yaml/ogmsim.yaml and move the folder into place.
  void finish();

 private:
  std::filesystem::path dir_;
  std::unique_ptr<AtomicPath> tmp_;
  core::SensorConfig sensor_;
  nlohmann::json provenance_;
  Eigen::Isometry3d first_cam_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> poses_;  // cam0 relative to frame 0
  std::vector<double> times_;
  std::array<std::uint64_t, core::kNumFineClasses> counts_{};
  bool finished_ = false;
};

/// Reads a sequence folder of this layout, SemanticKITTI's own included.
class KittiReader {
 public:
  /// Lists the frames (velodyne/*.bin) and reads poses.txt, calib.txt and times.txt where
  /// present. `mount` is the sensor pose on the ego used to bring points into the ego
  /// frame; without it, ogmsim.yaml's mount is used if present, else KITTI's Velodyne
  /// (1.73 m above the ground, centred). Throws core::Error naming the file for a missing
  /// folder, a malformed text file, or a poses/times count that differs from the frames.
  explicit KittiReader(std::filesystem::path dir, std::optional<core::SensorMount> mount = std::nullopt);

  std::size_t size() const { return bins_.size(); }
  bool hasLabels() const { return has_labels_; }
  /// Frame i in the ego frame: x, y, z, intensity (remission), label and instance (from
  /// the .label file if present, else 0; the label is the raw low 16 bits), range from the
  /// sensor; ring 0, column from the azimuth (the sensor's column convention), time 0.
  /// Throws core::Error naming the file if its size is not a multiple of 16 bytes or the
  /// label count differs from the point count.
  core::LabeledCloud read(std::size_t i) const;
  /// Raw sensor-frame points (x, y, z, remission interleaved) of frame i.
  std::vector<float> readRaw(std::size_t i) const;
  /// Raw uint32 labels of frame i (empty without a label file).
  std::vector<std::uint32_t> readLabels(std::size_t i) const;

  /// Velodyne pose of frame i relative to frame 0 (inv(Tr) * pose_cam * Tr); identity
  /// without poses.txt.
  Eigen::Isometry3d veloPose(std::size_t i) const;
  /// Ego pose of frame i relative to the ego at frame 0 (planar part of veloPose through
  /// the mount).
  core::Pose2 egoPose(std::size_t i) const;
  double time(std::size_t i) const { return i < times_.size() ? times_[i] : 0.1 * static_cast<double>(i); }
  const Eigen::Isometry3d& tr() const { return tr_; }
  const Eigen::Isometry3d& sensorToEgo() const { return sensor_to_ego_; }
  /// The sensor configuration of an ogmsim export (ogmsim.yaml), if any.
  const std::optional<core::SensorConfig>& sensor() const { return sensor_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> bins_;
  bool has_labels_ = false;
  std::vector<Eigen::Isometry3d> cam_poses_;
  std::vector<double> times_;
  Eigen::Isometry3d tr_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d sensor_to_ego_ = Eigen::Isometry3d::Identity();
  std::optional<core::SensorConfig> sensor_;
  int columns_ = 2048;
};

/// The labels.yaml text (SemanticKITTI's label-config form: name, labels, color_map
/// (BGR), content, learning_map (fine class -> SMGM id), learning_map_inv,
/// learning_ignore, split) for every fine class, ego (23) included. `counts` gives the
/// content fractions (uniform zero if all zero).
std::string kittiLabelsYaml(const std::array<std::uint64_t, core::kNumFineClasses>& counts);
/// BGR colour of a fine class in labels.yaml.
std::array<int, 3> fineClassColorBgr(core::FineClass c);

}  // namespace ogm::io
