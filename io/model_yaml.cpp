#include "io/model_yaml.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/yaml.hpp"

namespace ogm::io {
namespace {

void readPredNet(const std::filesystem::path& file, const YAML::Node& n, const std::string& ctx,
                 core::PredNetConfig& p) {
  if (!n.IsDefined() || n.IsNull()) return;
  checkKeys(file, n, ctx,
            {"stack_sizes", "r_stack_sizes", "a_filt_sizes", "ahat_filt_sizes", "r_filt_sizes", "layer_loss_weights",
             "pixel_max", "gate_activation", "semantic_input_init"});
  const bool had_r = n["r_stack_sizes"].IsDefined();
  read(file, n, "stack_sizes", p.stack_sizes);
  if (!had_r) p.r_stack_sizes = p.stack_sizes;  // ref code: R stack sizes equal the stack sizes
  read(file, n, "r_stack_sizes", p.r_stack_sizes);
  const int L = p.layers();
  // Filter sizes default to 3 x 3 everywhere (ref code); layer loss weights to [1, 0, ...].
  if (!n["a_filt_sizes"].IsDefined()) p.a_filt_sizes.assign(static_cast<std::size_t>(std::max(0, L - 1)), 3);
  if (!n["ahat_filt_sizes"].IsDefined()) p.ahat_filt_sizes.assign(static_cast<std::size_t>(L), 3);
  if (!n["r_filt_sizes"].IsDefined()) p.r_filt_sizes.assign(static_cast<std::size_t>(L), 3);
  if (!n["layer_loss_weights"].IsDefined()) {
    p.layer_loss_weights.assign(static_cast<std::size_t>(L), 0.0f);
    if (L > 0) p.layer_loss_weights[0] = 1.0f;
  }
  read(file, n, "a_filt_sizes", p.a_filt_sizes);
  read(file, n, "ahat_filt_sizes", p.ahat_filt_sizes);
  read(file, n, "r_filt_sizes", p.r_filt_sizes);
  read(file, n, "layer_loss_weights", p.layer_loss_weights);
  read(file, n, "pixel_max", p.pixel_max);
  read(file, n, "gate_activation", p.gate_activation);
  read(file, n, "semantic_input_init", p.semantic_input_init);
}

void readStage(const std::filesystem::path& file, const YAML::Node& n, const std::string& ctx,
               core::TrainStageConfig& s) {
  if (!n.IsDefined() || n.IsNull()) return;
  checkKeys(file, n, ctx, {"epochs", "samples_per_epoch", "lr", "lr_late", "lr_late_epoch"});
  read(file, n, "epochs", s.epochs);
  read(file, n, "samples_per_epoch", s.samples_per_epoch);
  read(file, n, "lr", s.lr);
  read(file, n, "lr_late", s.lr_late);
  read(file, n, "lr_late_epoch", s.lr_late_epoch);
}

void checkPredNet(const core::PredNetConfig& p, const std::string& w) {
  const auto L = static_cast<std::size_t>(p.layers());
  auto fail = [&](const std::string& m) { throw core::Error(w + ": " + m); };
  if (L < 1) fail("stack_sizes must list at least one layer");
  if (p.r_stack_sizes.size() != L)
    fail("r_stack_sizes has " + std::to_string(p.r_stack_sizes.size()) + " entries, stack_sizes " + std::to_string(L));
  if (p.a_filt_sizes.size() != L - 1)
    fail("a_filt_sizes has " + std::to_string(p.a_filt_sizes.size()) +
         " entries, expected layers - 1 = " + std::to_string(L - 1));
  if (p.ahat_filt_sizes.size() != L) fail("ahat_filt_sizes must have one entry per layer (" + std::to_string(L) + ")");
  if (p.r_filt_sizes.size() != L) fail("r_filt_sizes must have one entry per layer (" + std::to_string(L) + ")");
  if (p.layer_loss_weights.size() != L)
    fail("layer_loss_weights must have one entry per layer (" + std::to_string(L) + ")");
  for (std::size_t l = 0; l < L; ++l) {
    if (p.stack_sizes[l] < 1 || p.r_stack_sizes[l] < 1) fail("stack sizes must be positive");
    if (p.ahat_filt_sizes[l] < 1 || p.ahat_filt_sizes[l] % 2 == 0 || p.r_filt_sizes[l] < 1 ||
        p.r_filt_sizes[l] % 2 == 0)
      fail("filter sizes must be odd and positive");
  }
  for (int k : p.a_filt_sizes)
    if (k < 1 || k % 2 == 0) fail("a_filt_sizes must be odd and positive, got " + std::to_string(k));
  if (!(p.pixel_max > 0)) fail("pixel_max must be positive");
  if (p.gate_activation != "hard_sigmoid" && p.gate_activation != "sigmoid")
    fail("gate_activation must be 'hard_sigmoid' or 'sigmoid', got '" + p.gate_activation + "'");
  if (p.semantic_input_init != "glorot" && p.semantic_input_init != "zero")
    fail("semantic_input_init must be 'glorot' or 'zero', got '" + p.semantic_input_init + "'");
}

void readMotion(const std::filesystem::path& file, const YAML::Node& n, core::MotionNetConfig& m) {
  if (!n.IsDefined() || n.IsNull()) return;
  checkKeys(file, n, "motion",
            {"channels", "max_flow", "ego_motion", "flow", "loss", "dynamic_weight", "channels_last"});
  read(file, n, "channels", m.channels);
  read(file, n, "max_flow", m.max_flow);
  read(file, n, "ego_motion", m.ego_motion);
  read(file, n, "flow", m.flow);
  read(file, n, "loss", m.loss);
  read(file, n, "dynamic_weight", m.dynamic_weight);
  read(file, n, "channels_last", m.channels_last);
}

void checkMotion(const core::MotionNetConfig& m, const std::string& w) {
  if (m.channels.size() < 2 || m.channels.size() > 6)
    throw core::Error(w + ": motion.channels must list 2 to 6 widths, got " + std::to_string(m.channels.size()));
  for (int c : m.channels)
    if (c < 1 || c > 1024) throw core::Error(w + ": motion.channels must be in [1, 1024], got " + std::to_string(c));
  if (!(m.max_flow > 0) || !(m.max_flow <= 64))
    throw core::Error(w + ": motion.max_flow must be in (0, 64] cells/frame, got " + std::to_string(m.max_flow));
  if (m.loss != "brier" && m.loss != "l1")
    throw core::Error(w + ": motion.loss must be 'brier' or 'l1', got '" + m.loss + "'");
  if (!(m.dynamic_weight >= 0) || !(m.dynamic_weight <= 1000))
    throw core::Error(w + ": motion.dynamic_weight must be in [0, 1000], got " + std::to_string(m.dynamic_weight));
}

// channels_last is a performance setting (the same function): not part of the recorded config
nlohmann::json toJson(const core::MotionNetConfig& m) {
  return {{"channels", m.channels}, {"max_flow", m.max_flow}, {"ego_motion", m.ego_motion},
          {"flow", m.flow},         {"loss", m.loss},         {"dynamic_weight", m.dynamic_weight}};
}

void checkStage(const core::TrainStageConfig& s, const std::string& w) {
  if (s.epochs < 0) throw core::Error(w + ": epochs must be >= 0");
  if (s.samples_per_epoch < 1) throw core::Error(w + ": samples_per_epoch must be >= 1");
  if (!(s.lr > 0) || !(s.lr_late > 0)) throw core::Error(w + ": learning rates must be positive");
}

nlohmann::json toJson(const core::PredNetConfig& p) {
  nlohmann::json j = {{"stack_sizes", p.stack_sizes},   {"r_stack_sizes", p.r_stack_sizes},
                      {"a_filt_sizes", p.a_filt_sizes}, {"ahat_filt_sizes", p.ahat_filt_sizes},
                      {"r_filt_sizes", p.r_filt_sizes}, {"layer_loss_weights", p.layer_loss_weights},
                      {"pixel_max", p.pixel_max},       {"gate_activation", p.gate_activation}};
  // written only when not the default, so the configuration of a checkpoint made before the
  // key existed still equals today's (train --resume compares them)
  if (p.semantic_input_init != "glorot") j["semantic_input_init"] = p.semantic_input_init;
  return j;
}
nlohmann::json toJson(const core::TrainStageConfig& s) {
  return {{"epochs", s.epochs},
          {"samples_per_epoch", s.samples_per_epoch},
          {"lr", s.lr},
          {"lr_late", s.lr_late},
          {"lr_late_epoch", s.lr_late_epoch}};
}

template <typename T>
void get(const nlohmann::json& j, const char* key, T& out) {
  if (!j.contains(key)) throw core::Error("model config JSON: missing key '" + std::string(key) + "'");
  try {
    out = j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw core::Error("model config JSON: bad value for '" + std::string(key) + "': " + e.what());
  }
}
core::PredNetConfig prednetFromJson(const nlohmann::json& j) {
  core::PredNetConfig p;
  get(j, "stack_sizes", p.stack_sizes);
  get(j, "r_stack_sizes", p.r_stack_sizes);
  get(j, "a_filt_sizes", p.a_filt_sizes);
  get(j, "ahat_filt_sizes", p.ahat_filt_sizes);
  get(j, "r_filt_sizes", p.r_filt_sizes);
  get(j, "layer_loss_weights", p.layer_loss_weights);
  get(j, "pixel_max", p.pixel_max);
  get(j, "gate_activation", p.gate_activation);
  if (j.contains("semantic_input_init")) get(j, "semantic_input_init", p.semantic_input_init);
  return p;
}
core::MotionNetConfig motionFromJson(const nlohmann::json& j) {
  core::MotionNetConfig m;
  get(j, "channels", m.channels);
  get(j, "max_flow", m.max_flow);
  get(j, "ego_motion", m.ego_motion);
  get(j, "flow", m.flow);
  get(j, "loss", m.loss);
  get(j, "dynamic_weight", m.dynamic_weight);
  if (j.contains("channels_last")) get(j, "channels_last", m.channels_last);
  return m;
}
core::TrainStageConfig stageFromJson(const nlohmann::json& j) {
  core::TrainStageConfig s;
  get(j, "epochs", s.epochs);
  get(j, "samples_per_epoch", s.samples_per_epoch);
  get(j, "lr", s.lr);
  get(j, "lr_late", s.lr_late);
  get(j, "lr_late_epoch", s.lr_late_epoch);
  return s;
}

}  // namespace

void validateModelConfig(const core::ModelConfig& c, const std::string& w) {
  if (c.frames < 2) throw core::Error(w + ": frames must be >= 2");
  if (c.extrap_start < 1 || c.extrap_start >= c.frames)
    throw core::Error(w + ": extrap_start must be in [1, frames), got " + std::to_string(c.extrap_start));
  checkPredNet(c.occupancy, w + ": occupancy");
  checkPredNet(c.semantic, w + ": semantic");
  checkPredNet(c.static_prong, w + ": double_prong.static");
  checkPredNet(c.dynamic_prong, w + ": double_prong.dynamic");
  for (const auto* p : {&c.occupancy, &c.static_prong, &c.dynamic_prong})
    if (p->stack_sizes[0] != 2 || p->r_stack_sizes[0] != 2)
      throw core::Error(w +
                        ": occupancy PredNets take 2 input channels (m(O), m(E)); stack_sizes[0] and "
                        "r_stack_sizes[0] must be 2");
  checkMotion(c.motion, w);
  core::variantFromName(c.label_variant);
  if (!(c.train.grad_clip >= 0) || !std::isfinite(c.train.grad_clip))
    throw core::Error(w + ": train.grad_clip must be >= 0 (0 = off), got " + std::to_string(c.train.grad_clip));
  if (c.train.batch_size < 1) throw core::Error(w + ": train.batch_size must be >= 1");
  if (c.train.val_samples < 0) throw core::Error(w + ": train.val_samples must be >= 0");
  if (c.train.class_weights != "none" && c.train.class_weights != "median_frequency")
    throw core::Error(w + ": train.class_weights must be 'none' or 'median_frequency', got '" + c.train.class_weights +
                      "'");
  if (c.train.min_dynamic_cells < 0)
    throw core::Error(w + ": train.min_dynamic_cells must be >= 0, got " + std::to_string(c.train.min_dynamic_cells));
  checkStage(c.train.stage1, w + ": train.stage1");
  checkStage(c.train.stage2, w + ": train.stage2");
  if (!c.train.time_loss_weights.empty() && static_cast<int>(c.train.time_loss_weights.size()) != c.frames)
    throw core::Error(w + ": train.time_loss_weights has " + std::to_string(c.train.time_loss_weights.size()) +
                      " entries, expected one per frame (" + std::to_string(c.frames) + ")");
}

core::ModelConfig loadModelConfig(const std::filesystem::path& file) {
  const YAML::Node root = loadYamlFile(file);
  core::ModelConfig c;
  checkKeys(file, root, "root",
            {"frames", "extrap_start", "occupancy", "semantic", "double_prong", "motion", "labels", "train"});
  read(file, root, "frames", c.frames);
  read(file, root, "extrap_start", c.extrap_start);
  readPredNet(file, root["occupancy"], "occupancy", c.occupancy);
  readPredNet(file, root["semantic"], "semantic", c.semantic);
  if (const YAML::Node dp = root["double_prong"]; dp.IsDefined() && !dp.IsNull()) {
    checkKeys(file, dp, "double_prong", {"static", "dynamic", "dynamic_loss_weight"});
    readPredNet(file, dp["static"], "double_prong.static", c.static_prong);
    readPredNet(file, dp["dynamic"], "double_prong.dynamic", c.dynamic_prong);
    read(file, dp, "dynamic_loss_weight", c.dynamic_loss_weight);
  }
  readMotion(file, root["motion"], c.motion);
  read(file, root, "labels", c.label_variant);
  if (const YAML::Node t = root["train"]; t.IsDefined() && !t.IsNull()) {
    checkKeys(file, t, "train",
              {"batch_size", "val_samples", "seed", "stage1", "stage2", "time_loss_weights", "min_dynamic_cells",
               "class_weights", "grad_clip"});
    read(file, t, "batch_size", c.train.batch_size);
    read(file, t, "val_samples", c.train.val_samples);
    read(file, t, "seed", c.train.seed);
    read(file, t, "time_loss_weights", c.train.time_loss_weights);
    read(file, t, "min_dynamic_cells", c.train.min_dynamic_cells);
    read(file, t, "class_weights", c.train.class_weights);
    read(file, t, "grad_clip", c.train.grad_clip);
    readStage(file, t["stage1"], "train.stage1", c.train.stage1);
    readStage(file, t["stage2"], "train.stage2", c.train.stage2);
  }
  // The semantic module's input width is K (set from the label variant); accept any
  // first entry in the file and let the model set it.
  validateModelConfig(c, file.string());
  return c;
}

nlohmann::json toJson(const core::ModelConfig& c) {
  nlohmann::json j = {{"frames", c.frames},
                      {"extrap_start", c.extrap_start},
                      {"occupancy", toJson(c.occupancy)},
                      {"semantic", toJson(c.semantic)},
                      {"double_prong",
                       {{"static", toJson(c.static_prong)},
                        {"dynamic", toJson(c.dynamic_prong)},
                        {"dynamic_loss_weight", c.dynamic_loss_weight}}},
                      {"labels", c.label_variant},
                      {"train",
                       {{"batch_size", c.train.batch_size},
                        {"val_samples", c.train.val_samples},
                        {"seed", c.train.seed},
                        {"time_loss_weights", c.train.time_loss_weights},
                        {"stage1", toJson(c.train.stage1)},
                        {"stage2", toJson(c.train.stage2)}}}};
  // only when set: the configs of checkpoints written before the key existed stay equal
  if (c.train.min_dynamic_cells != 0) j["train"]["min_dynamic_cells"] = c.train.min_dynamic_cells;
  if (c.train.class_weights != "none") j["train"]["class_weights"] = c.train.class_weights;
  if (c.train.grad_clip != 0) j["train"]["grad_clip"] = c.train.grad_clip;
  j["motion"] = toJson(c.motion);
  return j;
}

core::ModelConfig modelConfigFromJson(const nlohmann::json& j) {
  core::ModelConfig c;
  get(j, "frames", c.frames);
  get(j, "extrap_start", c.extrap_start);
  c.occupancy = prednetFromJson(j.at("occupancy"));
  c.semantic = prednetFromJson(j.at("semantic"));
  const auto& dp = j.at("double_prong");
  c.static_prong = prednetFromJson(dp.at("static"));
  c.dynamic_prong = prednetFromJson(dp.at("dynamic"));
  get(dp, "dynamic_loss_weight", c.dynamic_loss_weight);
  get(j, "labels", c.label_variant);
  const auto& t = j.at("train");
  get(t, "batch_size", c.train.batch_size);
  get(t, "val_samples", c.train.val_samples);
  get(t, "seed", c.train.seed);
  get(t, "time_loss_weights", c.train.time_loss_weights);
  if (t.contains("min_dynamic_cells")) get(t, "min_dynamic_cells", c.train.min_dynamic_cells);
  if (t.contains("class_weights")) get(t, "class_weights", c.train.class_weights);
  if (t.contains("grad_clip")) get(t, "grad_clip", c.train.grad_clip);
  // checkpoints written before the motion models existed have no section: the defaults
  if (j.contains("motion")) c.motion = motionFromJson(j.at("motion"));
  c.train.stage1 = stageFromJson(t.at("stage1"));
  c.train.stage2 = stageFromJson(t.at("stage2"));
  validateModelConfig(c, "model config JSON");
  return c;
}

}  // namespace ogm::io
