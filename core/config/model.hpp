#pragma once
// Predictor settings (predictor/model/): PredNet architecture per module, the
// Double-Prong prongs, the label variant, and the two training stages. Plain
// aggregates with defaults; YAML parsing in io/model_yaml.cpp. PAPER.md "Model" and
// "Training" give the method; the defaults are cpu.yaml's sizes.
#include <cstdint>
#include <string>
#include <vector>

namespace ogm::core {

/// One PredNet (Lotter et al., coxlab reference code). Layer l has an A/Â stack of
/// stack_sizes[l] channels and a ConvLSTM R_l of r_stack_sizes[l] channels. The first
/// entry of both is the input's channel count: it is set by the module (2 for eOGMs,
/// K for the semantic module's one-hot SMGMs) and any value in a file is checked.
struct PredNetConfig {
  std::vector<int> stack_sizes = {2, 16, 32, 64};        ///< A_l / Â_l channels per layer [-]
  std::vector<int> r_stack_sizes = {2, 16, 32, 64};      ///< R_l channels per layer [-]
  std::vector<int> a_filt_sizes = {3, 3, 3};             ///< kernel of conv(E_{l-1}) -> A_l, l >= 1 [cells]
  std::vector<int> ahat_filt_sizes = {3, 3, 3, 3};       ///< kernel of conv(R_l) -> Â_l [cells]
  std::vector<int> r_filt_sizes = {3, 3, 3, 3};          ///< kernel of the ConvLSTM gates [cells]
  std::vector<float> layer_loss_weights = {1, 0, 0, 0};  ///< weight of mean(E_l) in the stage-1 loss [-]
  float pixel_max = 1.0f;                                ///< Â_0 clipped to this (occupancy masses) [-]
  std::string gate_activation = "hard_sigmoid";          ///< "hard_sigmoid" (Keras, ref code) or "sigmoid"
  /// Initial weights of R_0's gates on the semantic input (the occupancy module of ours
  /// only): "glorot" (Keras' default, as every other weight) or "zero" (the semantic
  /// pathway starts silent, so the module starts as a PredNet and learns to use the
  /// input; docs/RESULTS.md, "Where ours loses its occupied cells").
  std::string semantic_input_init = "glorot";

  int layers() const { return static_cast<int>(stack_sizes.size()); }
};

/// One training stage (PAPER.md "Training"): stage 1 next-frame prediction (error
/// mode), stage 2 recursive fine-tuning from stage 1's best weights.
struct TrainStageConfig {
  int epochs = 10;              ///< epochs of this stage; 0 skips the stage
  int samples_per_epoch = 500;  ///< training sequences drawn per epoch [sequences]
  double lr = 1e-4;             ///< Adam learning rate [-]
  double lr_late = 1e-5;        ///< learning rate from epoch lr_late_epoch on [-]
  int lr_late_epoch = 1 << 30;  ///< first epoch (0-based) at lr_late
};

struct TrainConfig {
  int batch_size = 4;       ///< sequences per optimisation step
  double grad_clip = 0.0;   ///< clip the global gradient norm to this before each step; 0 = off [-]
  int val_samples = 64;     ///< validation sequences per epoch (the first ones of 'val'; 0 = all)
  std::uint64_t seed = 1;   ///< weight initialisation and data order
  TrainStageConfig stage1;  ///< next-frame, loss = weighted MAE of the E units
  TrainStageConfig stage2;  ///< recursive 15-step, loss = 0.5 * MAE of predicted frames
  /// Train only on sequences whose predicted frames (extrap_start .. frames-1) hold at
  /// least this many dynamic-mask cells in all [cells]; 0 = every training sequence.
  /// The original Double-Prong's subsampling to sequences with moving objects.
  int min_dynamic_cells = 0;
  /// Semantic module's cross-entropy: "none" (the paper's plain categorical CE) or
  /// "median_frequency" (each class weighted by median class frequency / its frequency
  /// over the training split's SMGM cells, Eigen & Fergus 2015; a class-weighted mean).
  std::string class_weights = "none";
  /// Per-frame loss weights of stage 1, one per frame; empty = ref code's default
  /// (0 on the first frame, 1/(frames-1) on the others).
  std::vector<float> time_loss_weights;
};

/// The motion-aware forecaster (model types ours-motion / prednet-motion,
/// predictor/model/motion_net.cpp): a U-Net over the observed grids brought into the
/// last observed ego frame, whose heads give a per-cell velocity (the flow that warps
/// the last eOGM forward) and a per-step completion of the warped masses; the forecast
/// is carried into each future ego frame by the ego motion extrapolated from the
/// observed poses. The switches exist for the ablations of docs/RESULTS.md.
struct MotionNetConfig {
  std::vector<int> channels = {16, 32, 64, 64};  ///< U-Net widths at full, 1/2, 1/4, ... resolution [-]
  float max_flow = 3.0f;                         ///< bound of the per-cell velocity [cells/frame]
  bool ego_motion = true;                        ///< align the observed grids and carry the forecast by the ego motion
  bool flow = true;             ///< the flow head (false: the last eOGM is only completed, never moved)
  std::string loss = "brier";   ///< "brier": (p(O) error)^2 + 0.5 (mass errors)^2; "l1": 0.5 MAE of the masses
  float dynamic_weight = 4.0f;  ///< cells of the future dynamic mask weigh 1 + this in the loss [-]
  /// Run the U-Net in channels-last memory layout (oneDNN's fast path for few channels);
  /// the same function, a performance setting only, not recorded in checkpoints.
  bool channels_last = true;
};

struct ModelConfig {
  int frames = 20;          ///< sequence length [frames]
  int extrap_start = 5;     ///< observed frames; from this step on the input is the previous prediction
  PredNetConfig occupancy;  ///< the occupancy module ("ours") and the PredNet baseline
  PredNetConfig semantic;   ///< the semantic module (stack_sizes[0] = K)
  PredNetConfig static_prong{{2, 16, 32}, {2, 16, 32}, {3, 3}, {3, 3, 3}, {3, 3, 3}, {1, 0, 0}};  ///< Double-Prong
  PredNetConfig dynamic_prong{{2, 16}, {2, 16}, {3}, {3, 3}, {3, 3}, {1, 0}};                     ///< Double-Prong
  float dynamic_loss_weight = 10.0f;   ///< Double-Prong loss = static + this x dynamic [-]
  std::string label_variant = "full";  ///< "full" | "4-label" | "6-label" | "binary" (core/labels.hpp)
  MotionNetConfig motion;              ///< ours-motion and prednet-motion
  TrainConfig train;

  int predicted() const { return frames - extrap_start; }
};

}  // namespace ogm::core
