#pragma once
// The predictors of the paper (PAPER.md "Model", "Baselines"), behind a Torch-free
// interface (plain arrays in and out; LibTorch stays inside predictor/model/*.cpp):
//   semantic      a PredNet on one-hot SMGMs with a softmax output (cross-entropy loss)
//   ours          a frozen semantic module whose prediction of frame t enters R_0 of
//                 an occupancy PredNet on eOGMs at step t
//   prednet       a PredNet on eOGMs alone (Itkina et al.)
//   double-prong  static and dynamic PredNets on mask-split eOGMs, fused with
//                 Dempster's rule (Toyungyernsub et al. 2021)
// and, beside the paper's models, the motion-aware forecaster (motion_net.hpp):
//   ours-motion     ego-motion compensation, a flow head and a completion head over the
//                   observed eOGMs, steered by the last observed SMGM
//   prednet-motion  the same architecture without semantic input
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config/model.hpp"
#include "io/checkpoint.hpp"

namespace ogm::model {

enum class ModelType { kSemantic, kPrednet, kOurs, kDoubleProng, kOursMotion, kPrednetMotion };
/// "semantic" | "prednet" | "ours" | "double-prong" | "ours-motion" | "prednet-motion".
std::string modelTypeName(ModelType t);
/// Inverse of modelTypeName; throws core::Error naming the value otherwise.
ModelType modelTypeFromName(const std::string& name);

/// What enters R_0 of ours' occupancy module at step t. kModel is the paper's model;
/// the others replace the semantic module's forecast to measure the pathway (how much
/// better semantics would change the eOGM forecast of the same occupancy module):
///   kModel        the frozen semantic module's forecast of frame t
///   kPersistence  one-hot of each cell's latest observed class in the observed frames
///                 before t (class 0, unobserved, where there is none)
///   kOracle       one-hot of the true SMGM of frame t (needs every frame of the batch)
enum class SemanticInput { kModel, kPersistence, kOracle };
/// "model" | "persistence" | "oracle".
std::string semanticInputName(SemanticInput s);
/// Inverse of semanticInputName; throws core::Error naming the value otherwise.
SemanticInput semanticInputFromName(const std::string& name);

/// Stage 1: next-frame prediction (the ref code's error mode; the input is always the
/// observed frame). Stage 2: recursive prediction (from extrap_start on the input is
/// the previous prediction), loss on the predicted frames only.
enum class Stage { kNextFrame = 1, kRecursive = 2 };

/// A batch of sequences as plain row-major arrays.
struct Batch {
  int n = 0, frames = 0, rows = 0, cols = 0;
  std::vector<float> eogm;         ///< [n, frames, 2, rows, cols]: m(O), m(E)
  std::vector<std::uint8_t> smgm;  ///< [n, frames, rows, cols]: class ids of the model's variant (< numClasses())
  std::vector<std::uint8_t> mask;  ///< [n, frames, rows, cols]: dynamic mask (Double-Prong; the motion models' loss)
  std::vector<double> ego_pose;    ///< [n, frames, 3]: world x, y, yaw (motion models; only observed frames are read)
  double resolution = 0;           ///< grid resolution [m/cell] (motion models)
};

/// Predicted frames extrap_start .. frames-1 (P = frames - extrap_start of them).
struct Forecast {
  int n = 0, frames = 0, rows = 0, cols = 0, classes = 0;
  std::vector<float> eogm;  ///< [n, P, 2, rows, cols]; empty for the semantic model
  std::vector<float> smgm;  ///< [n, P, classes, rows, cols] probabilities; empty without semantics
};

class Model {
 public:
  /// `num_classes` = K of the semantic module (core::numClasses of the label variant);
  /// ignored by prednet / double-prong. `device` "cpu" or "cuda" (throws core::Error
  /// when the linked LibTorch has no CUDA). Weights are initialised from cfg.train.seed.
  Model(ModelType type, const core::ModelConfig& cfg, int num_classes, const std::string& device = "cpu");
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  ModelType type() const;
  int numClasses() const;
  const core::ModelConfig& config() const;
  bool hasSemantics() const;        ///< takes SMGMs: semantic, ours, ours-motion
  bool forecastsSemantics() const;  ///< has a semantic module whose forecast Forecast::smgm holds: semantic, ours
  bool hasOccupancy() const;        ///< all but semantic
  bool needsMask() const;           ///< double-prong (an input); the motion models need it to train only
  bool isMotion() const;            ///< ours-motion, prednet-motion (need ego_pose and the resolution)

  /// Throws core::Error when a rows x cols grid cannot be pooled by every PredNet of
  /// the model (each side divisible by 2^(layers-1)).
  void checkGrid(int rows, int cols) const;

  /// One Adam step on the batch; returns the loss before the step. Throws core::Error
  /// on a non-finite loss (nothing is updated then).
  double trainStep(const Batch& b, Stage s);
  /// The loss without updating (validation).
  double loss(const Batch& b, Stage s);
  /// Predict from the first extrap_start frames of b (later frames unused, except the
  /// SMGMs by SemanticInput::kOracle). A semantic input other than kModel is for ours
  /// only (core::Error otherwise); the Forecast's smgm is then that input.
  Forecast predict(const Batch& b, SemanticInput semantic_input = SemanticInput::kModel);

  void setLearningRate(double lr);
  double learningRate() const;

  /// All weights, names prefixed by module ("semantic.", "occupancy.", "static.", "dynamic.").
  std::vector<io::NamedTensor> parameters() const;
  /// Strict: every name and shape must match; throws core::Error saying what differs.
  void loadParameters(const std::vector<io::NamedTensor>& params);
  /// Adam state (moments per trainable parameter and the step count).
  std::vector<io::NamedTensor> optimizerState() const;
  void loadOptimizerState(const std::vector<io::NamedTensor>& state);
  void resetOptimizer();

  /// semantic only: per-class weights [K] of the cross-entropy (a class-weighted mean over
  /// cells; empty = the plain mean). Training-only: not saved with the weights.
  void setClassWeights(const std::vector<float>& weights);
  /// ours only: copy a trained semantic model's weights into the frozen semantic
  /// module. Throws core::Error if `semantic` is not a semantic model of the same K/sizes.
  void setSemanticModule(const Model& semantic);
  /// Parameters that receive gradients (ours: the occupancy module only).
  std::size_t trainableParameterCount() const;
  std::size_t parameterCount() const;
  /// Multiply-add FLOPs (2 per MAC) of all convolutions of one sample's inference over
  /// cfg.frames steps on a rows x cols grid: sum over convs of 2*k*k*Cin*Cout*h*w*steps.
  double inferenceFlops(int rows, int cols) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogm::model
