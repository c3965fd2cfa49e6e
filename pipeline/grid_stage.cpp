#include "pipeline/grid_stage.hpp"

#include "io/grid_builder_yaml.hpp"
#include "pipeline/provenance.hpp"
#include "predictor/grid/dynamic_mask.hpp"
#include "predictor/grid/ground_removal.hpp"

namespace ogm::pipeline {
namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
}  // namespace

GridStage::GridStage(const core::GridBuilderConfig& cfg, const std::filesystem::path& file, const std::string& source,
                     bool score_ground)
    : builder_(cfg), score_(score_ground) {
  io::GridsAttributes a;
  a.grid = cfg.grid;
  a.conflict = cfg.keep_conflict;
  a.grid_config = io::gridBuilderToJson(cfg).dump();
  a.provenance = provenance().dump();
  a.source = source;
  writer_ = std::make_unique<io::GridsWriter>(file, a);
}

GridStage::~GridStage() = default;

void GridStage::record(const core::LabeledCloud& cloud) {
  const auto t0 = Clock::now();
  const grid::SweepStats& st = builder_.stats();
  non_finite_ += st.non_finite;
  above_ += st.above_limit;
  outside_ += st.outside_grid;
  ++frames_;
  if (score_) {
    in_grid_ += grid::groundMetrics(cloud, builder_.groundMask(), &builder_.spec());
    all_ += grid::groundMetrics(cloud, builder_.groundMask());
  }
  writer_->append(frame_, builder_.config().keep_conflict ? &builder_.conflict() : nullptr);
  last_write_ms_ = msSince(t0);
}

const core::Frame& GridStage::add(const core::LabeledCloud& cloud, const core::WorldState& ws) {
  const auto t0 = Clock::now();
  frame_ = grid::buildFrame(builder_, cloud, ws);
  last_ms_ = msSince(t0);
  record(cloud);
  return frame_;
}

const core::Frame& GridStage::add(const core::LabeledCloud& cloud, const core::Pose2& ego_pose, int step, double time,
                                  const std::vector<std::uint8_t>& moving) {
  const auto t0 = Clock::now();
  builder_.addSweep(cloud, ego_pose, static_cast<std::uint64_t>(step));
  frame_ = core::Frame{};
  frame_.step = step;
  frame_.time = time;
  frame_.ego_pose = ego_pose;
  frame_.eogm = builder_.eogm();
  frame_.smgm = builder_.smgm();
  frame_.dynamic_mask = moving.empty()
                            ? std::vector<std::uint8_t>(builder_.spec().cellCount(), 0)
                            : grid::dynamicMaskFromPoints(builder_.spec(), cloud, moving, builder_.config().dynamic);
  last_ms_ = msSince(t0);
  record(cloud);
  return frame_;
}

void GridStage::finish() { writer_->close(); }

nlohmann::json GridStage::summary() const {
  nlohmann::json g;
  g["method"] = std::string(core::groundMethodName(builder_.config().ground.method));
  if (score_) {
    g["precision"] = in_grid_.precision();
    g["recall"] = in_grid_.recall();
    g["points_scored"] = in_grid_.tp + in_grid_.fp + in_grid_.fn + in_grid_.tn;
    g["precision_all_points"] = all_.precision();
    g["recall_all_points"] = all_.recall();
    g["curb_points_ignored"] = all_.ignored - non_finite_;
    g["scope"] = "points inside the grid; curb points excluded (docs/GRID.md)";
  }
  return {{"ground_removal", g},
          {"non_finite_points", non_finite_},
          {"above_height_limit_points", above_},
          {"outside_grid_points", outside_},
          {"frames", frames_}};
}

}  // namespace ogm::pipeline
