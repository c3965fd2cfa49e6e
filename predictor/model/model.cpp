// PredNet and the paper's modules in LibTorch (the only place Torch is included,
// with version.cpp). References:
//  - PredNet: Lotter, Kreiman & Cox 2017, coxlab/prednet `prednet.py` (step order,
//    error units, extrapolation).
//  - OGM PredNet: Itkina, Driggs-Campbell & Kochenderfer 2019.
//  - Double-Prong: Toyungyernsub et al. 2021 (mask split, Dempster fusion, loss
//    static + 10 x dynamic).
//  - Semantics into R_0: Toyungyernsub, Yel, Li & Kochenderfer (PAPER.md).
#include "predictor/model/model.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "predictor/model/motion_net.hpp"

namespace ogm::model {

std::string modelTypeName(ModelType t) {
  switch (t) {
    case ModelType::kSemantic:
      return "semantic";
    case ModelType::kPrednet:
      return "prednet";
    case ModelType::kOurs:
      return "ours";
    case ModelType::kDoubleProng:
      return "double-prong";
    case ModelType::kOursMotion:
      return "ours-motion";
    case ModelType::kPrednetMotion:
      return "prednet-motion";
  }
  return "?";
}

ModelType modelTypeFromName(const std::string& n) {
  if (n == "semantic") return ModelType::kSemantic;
  if (n == "prednet") return ModelType::kPrednet;
  if (n == "ours") return ModelType::kOurs;
  if (n == "double-prong") return ModelType::kDoubleProng;
  if (n == "ours-motion") return ModelType::kOursMotion;
  if (n == "prednet-motion") return ModelType::kPrednetMotion;
  throw core::Error("unknown model type '" + n +
                    "' (expected ours, semantic, prednet, double-prong, ours-motion or prednet-motion)");
}

namespace {
using torch::Tensor;
namespace F = torch::nn::functional;

std::string shapeStr(at::IntArrayRef s) {
  std::ostringstream o;
  o << "[";
  for (std::size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << "]";
  return o.str();
}

// ---------------------------------------------------------------------------------
// PredNet (coxlab prednet.py). Per step t:
//   top-down, l = L-1 .. 0:  R_l, C_l = ConvLSTM([R_l(t-1), E_l(t-1), up2(R_{l+1}(t))])
//   bottom-up, l = 0 .. L-1: Â_l = ReLU(conv(R_l)) (Â_0 clipped to pixel_max; softmax
//                            for the semantic module), E_l = [ReLU(Â_l - A_l), ReLU(A_l - Â_l)],
//                            A_{l+1} = maxpool2(ReLU(conv(E_l)))
// Extrapolation: for t >= extrap_start, A_0(t) = Â_0(t-1) (the previous step's
// prediction, exactly as the ref code's `K.switch(t >= t_extrap, states[-2], a)`).
// ConvLSTM: i, f, o = gate(conv_*(x)), c = f*c + i*tanh(conv_c(x)), R = o*tanh(c), no
// peepholes, zero initial states. The four gate convs are one conv with 4*R_l outputs
// (the same function; Glorot-uniform weights and zero biases as Keras' defaults).
// Gates use Keras' hard sigmoid clip(0.2x + 0.5, 0, 1) as the ref code does (config
// `gate_activation: sigmoid` for the smooth one).
// ---------------------------------------------------------------------------------
struct PredNetSpec {
  core::PredNetConfig cfg;
  int extra_r0 = 0;      // channels concatenated into R_0's input (ours: K)
  bool softmax = false;  // semantic module: Â_0 = softmax(conv(R_0))
};

struct PredNetOut {
  Tensor pred;  // [B, T, C, H, W] Â_0 per step (probabilities for softmax)
  Tensor logp;  // [B, T, C, H, W] log-softmax of Â_0 (softmax only)
  Tensor err;   // [B, T] sum_l w_l mean(E_l) (the ref code's error mode)
};

struct PredNetImpl : torch::nn::Module {
  PredNetSpec spec;
  std::vector<torch::nn::Conv2d> lstm, ahat, aconv;

  explicit PredNetImpl(PredNetSpec s) : spec(std::move(s)) {
    const auto& c = spec.cfg;
    const int L = c.layers();
    for (int l = 0; l < L; ++l) {
      const auto ul = static_cast<std::size_t>(l);
      int in = c.r_stack_sizes[ul] + 2 * c.stack_sizes[ul];
      if (l < L - 1) in += c.r_stack_sizes[ul + 1];
      if (l == 0) in += spec.extra_r0;
      const int k = c.r_filt_sizes[ul];
      lstm.push_back(
          register_module("lstm" + std::to_string(l),
                          torch::nn::Conv2d(torch::nn::Conv2dOptions(in, 4 * c.r_stack_sizes[ul], k).padding(k / 2))));
      const int ka = c.ahat_filt_sizes[ul];
      ahat.push_back(register_module(
          "ahat" + std::to_string(l),
          torch::nn::Conv2d(torch::nn::Conv2dOptions(c.r_stack_sizes[ul], c.stack_sizes[ul], ka).padding(ka / 2))));
      if (l > 0) {
        const int kc = c.a_filt_sizes[ul - 1];
        aconv.push_back(register_module(
            "a" + std::to_string(l),
            torch::nn::Conv2d(
                torch::nn::Conv2dOptions(2 * c.stack_sizes[ul - 1], c.stack_sizes[ul], kc).padding(kc / 2))));
      }
    }
    torch::NoGradGuard ng;
    for (auto& p : named_parameters()) {
      if (p.key().find("bias") != std::string::npos)
        p.value().zero_();
      else
        torch::nn::init::xavier_uniform_(p.value());
    }
    // R_0's input is [R_0, E_0, up(R_1), extra]: zeroing the extra columns' weights makes
    // the semantic pathway start silent (the module starts as a PredNet); their gradients
    // are not zero, so it learns to use the input.
    if (spec.extra_r0 > 0 && c.semantic_input_init == "zero") {
      Tensor& w = lstm[0]->weight;
      w.narrow(1, w.size(1) - spec.extra_r0, spec.extra_r0).zero_();
    }
  }

  Tensor gate(const Tensor& x) const {
    if (spec.cfg.gate_activation == "sigmoid") return torch::sigmoid(x);
    return torch::clamp(x * 0.2 + 0.5, 0.0, 1.0);
  }

  /// x: [B, T, C, H, W] input frames (only frames < extrap_start are read when
  /// extrapolating); extra: [B, T, K, H, W] or undefined; steps = T to run.
  PredNetOut forward(const Tensor& x, const Tensor& extra, int steps, int extrap_start, bool need_err) {
    const auto& c = spec.cfg;
    const int L = c.layers();
    const int64_t B = x.size(0), H = x.size(3), W = x.size(4);
    auto opts = x.options();
    std::vector<Tensor> R(L), C(L), E(L);
    for (int l = 0; l < L; ++l) {
      const auto ul = static_cast<std::size_t>(l);
      const int64_t h = H >> l, w = W >> l;
      R[ul] = torch::zeros({B, c.r_stack_sizes[ul], h, w}, opts);
      C[ul] = torch::zeros({B, c.r_stack_sizes[ul], h, w}, opts);
      E[ul] = torch::zeros({B, 2 * c.stack_sizes[ul], h, w}, opts);
    }
    std::vector<Tensor> preds, logps, errs;
    Tensor prev;
    for (int t = 0; t < steps; ++t) {
      // Top-down ConvLSTM update.
      for (int l = L - 1; l >= 0; --l) {
        const auto ul = static_cast<std::size_t>(l);
        std::vector<Tensor> in{R[ul], E[ul]};
        if (l < L - 1)
          in.push_back(F::interpolate(
              R[ul + 1],
              F::InterpolateFuncOptions().scale_factor(std::vector<double>{2.0, 2.0}).mode(torch::kNearest)));
        if (l == 0 && extra.defined()) in.push_back(extra.select(1, t));
        auto z = lstm[ul]->forward(torch::cat(in, 1)).chunk(4, 1);
        const Tensor i = gate(z[0]), f = gate(z[1]), o = gate(z[2]);
        C[ul] = f * C[ul] + i * torch::tanh(z[3]);
        R[ul] = o * torch::tanh(C[ul]);
      }
      // Bottom-up predictions and errors.
      Tensor a = (extrap_start >= 0 && t >= extrap_start && prev.defined()) ? prev : x.select(1, t);
      Tensor err_t;
      for (int l = 0; l < L; ++l) {
        const auto ul = static_cast<std::size_t>(l);
        Tensor ah = ahat[ul]->forward(R[ul]);
        if (l == 0) {
          if (spec.softmax) {
            logps.push_back(torch::log_softmax(ah, 1));
            ah = logps.back().exp();
          } else {
            ah = torch::clamp(torch::relu(ah), 0.0, c.pixel_max);
          }
          preds.push_back(ah);
          prev = ah;
        } else {
          ah = torch::relu(ah);
        }
        E[ul] = torch::cat({torch::relu(ah - a), torch::relu(a - ah)}, 1);
        if (need_err && c.layer_loss_weights[ul] != 0.0f) {
          Tensor e = E[ul].mean({1, 2, 3}) * c.layer_loss_weights[ul];
          err_t = err_t.defined() ? err_t + e : e;
        }
        if (l < L - 1) a = F::max_pool2d(torch::relu(aconv[ul]->forward(E[ul])), F::MaxPool2dFuncOptions(2));
      }
      if (need_err) errs.push_back(err_t.defined() ? err_t : torch::zeros({B}, opts));
    }
    PredNetOut out;
    out.pred = torch::stack(preds, 1);
    if (spec.softmax) out.logp = torch::stack(logps, 1);
    if (need_err) out.err = torch::stack(errs, 1);
    return out;
  }

  double flops(int rows, int cols, int steps) const {
    const auto& c = spec.cfg;
    double f = 0;
    for (int l = 0; l < c.layers(); ++l) {
      const double hw = static_cast<double>(rows >> l) * static_cast<double>(cols >> l);
      auto conv = [&](const torch::nn::Conv2d& m, double area) {
        const auto& o = m->options;
        const double k = static_cast<double>(o.kernel_size()->at(0) * o.kernel_size()->at(1));
        f += 2.0 * k * static_cast<double>(o.in_channels()) * static_cast<double>(o.out_channels()) * area;
      };
      const auto ul = static_cast<std::size_t>(l);
      conv(lstm[ul], hw);
      conv(ahat[ul], hw);
      if (l > 0) conv(aconv[ul - 1], static_cast<double>(rows >> (l - 1)) * static_cast<double>(cols >> (l - 1)));
    }
    return f * steps;
  }
};
TORCH_MODULE(PredNet);

/// Dempster's rule for two mass pairs on {O, E} (PAPER.md): K = mO1*mE2 + mE1*mO2,
/// mO = (mO1*mU2 + mU1*mO2 + mO1*mO2)/(1-K), likewise mE. Input/out [..., 2, H, W] on dim `d`.
Tensor dempster(const Tensor& a, const Tensor& b, int64_t d) {
  const Tensor aO = a.select(d, 0), aE = a.select(d, 1), bO = b.select(d, 0), bE = b.select(d, 1);
  const Tensor aU = 1 - aO - aE, bU = 1 - bO - bE;
  const Tensor k = aO * bE + aE * bO;
  const Tensor norm = torch::clamp_min(1 - k, 1e-6);
  const Tensor mO = (aO * bU + aU * bO + aO * bO) / norm;
  const Tensor mE = (aE * bU + aU * bE + aE * bE) / norm;
  return torch::stack({mO, mE}, d);
}

core::PredNetConfig withInput(core::PredNetConfig c, int channels) {
  c.stack_sizes[0] = channels;
  c.r_stack_sizes[0] = channels;  // ref code: R_0 has as many channels as A_0
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------------
struct Model::Impl {
  ModelType type;
  core::ModelConfig cfg;
  int K = 0;
  torch::Device device{torch::kCPU};
  std::shared_ptr<torch::nn::Module> root = std::make_shared<torch::nn::Module>("Model");
  PredNet semantic{nullptr}, occupancy{nullptr}, stat{nullptr}, dyn{nullptr};
  MotionNet motion{nullptr};
  // Adam (Kingma & Ba; PyTorch's formulation), kept here so its state is plain tensors.
  std::vector<std::pair<std::string, Tensor>> trainable;
  std::map<std::string, Tensor> m1, m2;
  int64_t step = 0;
  double lr = 1e-4;
  static constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-8;
  std::vector<float> time_w;  // stage-1 time loss weights
  Tensor class_w;             // [K] cross-entropy class weights (semantic; undefined = none)

  Tensor eogm(const Batch& b, int frames) const {
    check(b, frames);
    auto t = torch::from_blob(const_cast<float*>(b.eogm.data()), {b.n, b.frames, 2, b.rows, b.cols}, torch::kFloat32);
    return t.narrow(1, 0, frames).to(device, /*non_blocking=*/false, /*copy=*/true);
  }
  Tensor onehot(const Batch& b, int frames) const {
    if (b.smgm.size() != static_cast<std::size_t>(b.n) * b.frames * b.rows * b.cols)
      throw core::Error("Model: batch has " + std::to_string(b.smgm.size()) +
                        " SMGM values, expected n*frames*rows*cols = " +
                        std::to_string(static_cast<std::size_t>(b.n) * b.frames * b.rows * b.cols));
    auto ids =
        torch::from_blob(const_cast<std::uint8_t*>(b.smgm.data()), {b.n, b.frames, b.rows, b.cols}, torch::kUInt8)
            .narrow(1, 0, frames)
            .to(torch::kLong);
    const int64_t mx = ids.max().item<int64_t>();
    if (mx >= K)
      throw core::Error("Model: SMGM class id " + std::to_string(mx) + " outside the model's " + std::to_string(K) +
                        " classes (class count differs)");
    return F::one_hot(ids, K).permute({0, 1, 4, 2, 3}).to(torch::kFloat32).contiguous().to(device);
  }
  Tensor mask(const Batch& b, int frames) const {
    if (b.mask.size() != static_cast<std::size_t>(b.n) * b.frames * b.rows * b.cols)
      throw core::Error("Model: Double-Prong needs the dynamic mask; batch has " + std::to_string(b.mask.size()) +
                        " mask values");
    return torch::from_blob(const_cast<std::uint8_t*>(b.mask.data()), {b.n, b.frames, 1, b.rows, b.cols}, torch::kUInt8)
        .narrow(1, 0, frames)
        .to(torch::kFloat32)
        .clamp_max(1.0)
        .to(device);
  }
  void check(const Batch& b, int frames) const {
    if (b.n < 1 || b.frames < frames)
      throw core::Error("Model: batch of " + std::to_string(b.n) + " sequences x " + std::to_string(b.frames) +
                        " frames; need >= 1 x " + std::to_string(frames));
    if (type != ModelType::kSemantic && b.eogm.size() != static_cast<std::size_t>(b.n) * b.frames * 2 * b.rows * b.cols)
      throw core::Error("Model: batch has " + std::to_string(b.eogm.size()) +
                        " eOGM values, expected n*frames*2*rows*cols (2 channels m(O), m(E))");
  }

  const std::vector<float>& timeWeights() {
    if (time_w.empty()) {
      time_w = cfg.train.time_loss_weights;
      if (time_w.empty()) {  // ref code: 0 on the first frame, 1/(T-1) elsewhere
        time_w.assign(static_cast<std::size_t>(cfg.frames), 1.0f / static_cast<float>(cfg.frames - 1));
        time_w[0] = 0.0f;
      }
    }
    return time_w;
  }
  Tensor timeWeightTensor() {
    const auto& w = timeWeights();
    return torch::from_blob(const_cast<float*>(w.data()), {static_cast<int64_t>(w.size())}, torch::kFloat32)
        .clone()
        .to(device);
  }

  /// Occupancy loss of one PredNet: stage 1 sum_t w_t mean_b err; stage 2 0.5 * MAE of
  /// the predicted frames (ref code `extrap_loss`).
  Tensor occLoss(const PredNetOut& o, const Tensor& target, Stage s) {
    if (s == Stage::kNextFrame) return (o.err.mean(0) * timeWeightTensor()).sum();
    const int e = cfg.extrap_start;
    return 0.5 * (o.pred.narrow(1, e, cfg.frames - e) - target.narrow(1, e, cfg.frames - e)).abs().mean();
  }
  /// Semantic loss: categorical cross-entropy of Â_0, time-weighted in stage 1, mean
  /// over the predicted frames in stage 2.
  Tensor semLoss(const PredNetOut& o, const Tensor& onehot_t, Stage s) {
    Tensor ce;                // [T]
    if (class_w.defined()) {  // class-weighted mean, as torch's CrossEntropyLoss(weight)
      const Tensor w = (onehot_t * class_w.view({1, 1, -1, 1, 1})).sum(2);  // [B, T, H, W]
      ce = -(w * (onehot_t * o.logp).sum(2)).sum({0, 2, 3}) / w.sum({0, 2, 3}).clamp_min(1e-12);
    } else {
      ce = -(onehot_t * o.logp).sum(2).mean({0, 2, 3});
    }
    if (s == Stage::kNextFrame) return (ce * timeWeightTensor()).sum();
    const int e = cfg.extrap_start;
    return ce.narrow(0, e, cfg.frames - e).mean();
  }

  int extrapFor(Stage s) const { return s == Stage::kRecursive ? cfg.extrap_start : -1; }

  /// The motion models' forecast of frames extrap_start .. frames-1 from the observed ones.
  Tensor motionForecast(const Batch& b) {
    const int e = cfg.extrap_start;
    if (b.ego_pose.size() != static_cast<std::size_t>(b.n) * b.frames * 3)
      throw core::Error("Model: the motion models need ego_pose [n, frames, 3]; batch has " +
                        std::to_string(b.ego_pose.size()) + " values");
    const Tensor poses =
        torch::from_blob(const_cast<double*>(b.ego_pose.data()), {b.n, b.frames, 3}, torch::kFloat64).narrow(1, 0, e);
    Tensor oh;
    if (type == ModelType::kOursMotion) oh = onehot(b, e).select(1, e - 1);
    return motion->forward(eogm(b, e), oh, poses, b.resolution);
  }

  Tensor lossOf(const Batch& b, Stage s) {
    const int T = cfg.frames;
    const int ex = extrapFor(s);
    switch (type) {
      case ModelType::kSemantic: {
        const Tensor y = onehot(b, T);
        return semLoss(semantic->forward(y, {}, T, ex, false), y, s);
      }
      case ModelType::kPrednet: {
        const Tensor x = eogm(b, T);
        return occLoss(occupancy->forward(x, {}, T, ex, s == Stage::kNextFrame), x, s);
      }
      case ModelType::kOurs: {
        const Tensor x = eogm(b, T);
        Tensor sem;
        {
          torch::NoGradGuard ng;  // frozen: no gradient reaches the semantic module
          sem = semantic->forward(onehot(b, T), {}, T, ex, false).pred;
        }
        return occLoss(occupancy->forward(x, sem, T, ex, s == Stage::kNextFrame), x, s);
      }
      case ModelType::kOursMotion:
      case ModelType::kPrednetMotion: {
        // one loss for both stages: the forecast of the predicted frames (no error mode)
        const int e = cfg.extrap_start;
        const Tensor x = eogm(b, T);
        const Tensor f = motionForecast(b);
        return motion->loss(f, x.narrow(1, e, T - e), mask(b, T).narrow(1, e, T - e).squeeze(2));
      }
      case ModelType::kDoubleProng: {
        const Tensor x = eogm(b, T), m = mask(b, T);
        const Tensor xs = x * (1 - m), xd = x * m;
        const bool ne = s == Stage::kNextFrame;
        return occLoss(stat->forward(xs, {}, T, ex, ne), xs, s) +
               cfg.dynamic_loss_weight * occLoss(dyn->forward(xd, {}, T, ex, ne), xd, s);
      }
    }
    throw core::Error("Model: unknown type");
  }
};

Model::Model(ModelType type, const core::ModelConfig& cfg, int num_classes, const std::string& device)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.type = type;
  m.cfg = cfg;
  m.K = num_classes;
  if (device == "cuda") {
    if (!torch::cuda::is_available())
      throw core::Error("--device cuda: the linked LibTorch has no CUDA (or no GPU is visible); use --device cpu");
    m.device = torch::Device(torch::kCUDA);
  } else if (device != "cpu") {
    throw core::Error("unknown device '" + device + "' (expected cpu or cuda)");
  }
  torch::manual_seed(cfg.train.seed);
  const bool sem = type == ModelType::kSemantic || type == ModelType::kOurs;
  if ((sem || type == ModelType::kOursMotion) && num_classes < 2)
    throw core::Error("Model: the semantic module needs >= 2 classes, got " + std::to_string(num_classes));
  m.cfg.semantic = withInput(cfg.semantic, sem ? num_classes : cfg.semantic.stack_sizes[0]);
  if (sem) m.semantic = m.root->register_module("semantic", PredNet(PredNetSpec{m.cfg.semantic, 0, true}));
  if (type == ModelType::kPrednet || type == ModelType::kOurs)
    m.occupancy = m.root->register_module(
        "occupancy", PredNet(PredNetSpec{cfg.occupancy, type == ModelType::kOurs ? num_classes : 0, false}));
  if (type == ModelType::kOursMotion || type == ModelType::kPrednetMotion)
    m.motion = m.root->register_module("motion", MotionNet(cfg.motion, type == ModelType::kOursMotion ? num_classes : 0,
                                                           cfg.extrap_start, cfg.predicted()));
  if (type == ModelType::kDoubleProng) {
    m.stat = m.root->register_module("static", PredNet(PredNetSpec{cfg.static_prong, 0, false}));
    m.dyn = m.root->register_module("dynamic", PredNet(PredNetSpec{cfg.dynamic_prong, 0, false}));
  }
  m.root->to(m.device);
  for (auto& p : m.root->named_parameters()) {
    const bool frozen = type == ModelType::kOurs && p.key().rfind("semantic.", 0) == 0;
    p.value().set_requires_grad(!frozen);
    if (!frozen) m.trainable.emplace_back(p.key(), p.value());
  }
  m.lr = cfg.train.stage1.lr;
  resetOptimizer();
}

Model::~Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;

ModelType Model::type() const { return impl_->type; }
int Model::numClasses() const { return hasSemantics() ? impl_->K : 0; }
bool Model::forecastsSemantics() const {
  return impl_->type == ModelType::kSemantic || impl_->type == ModelType::kOurs;
}
bool Model::isMotion() const {
  return impl_->type == ModelType::kOursMotion || impl_->type == ModelType::kPrednetMotion;
}
const core::ModelConfig& Model::config() const { return impl_->cfg; }
bool Model::hasSemantics() const { return forecastsSemantics() || impl_->type == ModelType::kOursMotion; }
bool Model::hasOccupancy() const { return impl_->type != ModelType::kSemantic; }
bool Model::needsMask() const { return impl_->type == ModelType::kDoubleProng; }

void Model::checkGrid(int rows, int cols) const {
  for (const PredNet* p : {&impl_->semantic, &impl_->occupancy, &impl_->stat, &impl_->dyn}) {
    if (!*p) continue;
    const int L = (*p)->spec.cfg.layers();
    const int f = 1 << (L - 1);
    if (rows % f != 0 || cols % f != 0)
      throw core::Error("grid " + std::to_string(rows) + "x" + std::to_string(cols) + " cannot be pooled by a " +
                        std::to_string(L) +
                        "-layer PredNet: each side must be divisible by 2^(layers-1) = " + std::to_string(f));
  }
  if (impl_->motion) {
    const int f = impl_->motion->sideMultiple();
    if (rows % f != 0 || cols % f != 0)
      throw core::Error("grid " + std::to_string(rows) + "x" + std::to_string(cols) + " cannot be pooled by the " +
                        std::to_string(impl_->cfg.motion.channels.size()) +
                        "-level motion U-Net: each side must be divisible by " + std::to_string(f));
  }
}

double Model::trainStep(const Batch& b, Stage s) {
  auto& m = *impl_;
  m.root->train();
  for (auto& [n, p] : m.trainable) p.mutable_grad() = Tensor();
  Tensor loss = m.lossOf(b, s);
  const double v = loss.item<double>();
  if (!std::isfinite(v)) throw core::Error("training loss is not finite (" + std::to_string(v) + "); stopping");
  loss.backward();
  torch::NoGradGuard ng;
  if (m.cfg.train.grad_clip > 0) {  // global-norm clipping (Pascanu et al. 2013)
    double sq = 0;
    for (auto& [n, p] : m.trainable)
      if (p.grad().defined()) sq += p.grad().square().sum().item<double>();
    const double norm = std::sqrt(sq), clip = m.cfg.train.grad_clip;
    if (norm > clip)
      for (auto& [n, p] : m.trainable)
        if (p.grad().defined()) p.mutable_grad().mul_(clip / (norm + 1e-12));
  }
  ++m.step;
  const double bc1 = 1 - std::pow(Impl::kBeta1, static_cast<double>(m.step));
  const double bc2 = 1 - std::pow(Impl::kBeta2, static_cast<double>(m.step));
  for (auto& [n, p] : m.trainable) {
    if (!p.grad().defined()) continue;
    const Tensor& g = p.grad();
    Tensor& a = m.m1[n];
    Tensor& q = m.m2[n];
    a.mul_(Impl::kBeta1).add_(g, 1 - Impl::kBeta1);
    q.mul_(Impl::kBeta2).addcmul_(g, g, 1 - Impl::kBeta2);
    const Tensor denom = (q.sqrt() / std::sqrt(bc2)).add_(Impl::kEps);
    p.addcdiv_(a, denom, -m.lr / bc1);
  }
  return v;
}

double Model::loss(const Batch& b, Stage s) {
  torch::NoGradGuard ng;
  return impl_->lossOf(b, s).item<double>();
}

std::string semanticInputName(SemanticInput s) {
  switch (s) {
    case SemanticInput::kModel:
      return "model";
    case SemanticInput::kPersistence:
      return "persistence";
    case SemanticInput::kOracle:
      return "oracle";
  }
  return "model";
}

SemanticInput semanticInputFromName(const std::string& name) {
  for (SemanticInput s : {SemanticInput::kModel, SemanticInput::kPersistence, SemanticInput::kOracle})
    if (semanticInputName(s) == name) return s;
  throw core::Error("unknown semantic input '" + name + "' (expected model, persistence or oracle)");
}

Forecast Model::predict(const Batch& b, SemanticInput semantic_input) {
  auto& m = *impl_;
  torch::InferenceMode im;
  const int T = m.cfg.frames, e = m.cfg.extrap_start, P = T - e;
  if (semantic_input != SemanticInput::kModel && m.type != ModelType::kOurs)
    throw core::Error("predict: semantic input '" + semanticInputName(semantic_input) +
                      "' replaces the semantic module of an 'ours' model; this model is '" + modelTypeName(m.type) +
                      "'");
  if (semantic_input == SemanticInput::kOracle && b.frames < T)
    throw core::Error("predict: semantic input 'oracle' needs all " + std::to_string(T) + " frames of the batch, got " +
                      std::to_string(b.frames));
  Forecast out;
  out.n = b.n;
  out.frames = P;
  out.rows = b.rows;
  out.cols = b.cols;
  out.classes = forecastsSemantics() ? numClasses() : 0;
  auto toVec = [](const Tensor& t) {
    const Tensor c = t.to(torch::kCPU).contiguous();
    return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  };
  // Only the observed frames are given; later inputs are the models' own predictions.
  Tensor sem;
  if (semantic_input == SemanticInput::kOracle) {
    sem = m.onehot(b, T);
  } else if (semantic_input == SemanticInput::kPersistence) {
    // step t: each cell's latest observed class of frames 0 .. min(t, e) - 1
    const std::size_t cells = static_cast<std::size_t>(b.rows) * b.cols;
    Batch held;
    held.n = b.n;
    held.frames = T;
    held.rows = b.rows;
    held.cols = b.cols;
    held.smgm.resize(static_cast<std::size_t>(b.n) * T * cells);
    for (int s = 0; s < b.n; ++s)
      for (int t = 0; t < T; ++t) {
        const auto l = core::latestObservedLabels(b.smgm.data() + static_cast<std::size_t>(s) * b.frames * cells,
                                                  std::min(t, e), cells);
        std::copy(l.begin(), l.end(), held.smgm.begin() + static_cast<std::ptrdiff_t>((s * T + t) * cells));
      }
    sem = m.onehot(held, T);
  } else if (forecastsSemantics()) {
    sem = m.semantic->forward(m.onehot(b, e), {}, T, e, false).pred;
  }
  if (sem.defined()) out.smgm = toVec(sem.narrow(1, e, P));
  auto pad = [&](const Tensor& x) {  // frames >= e are never read (extrapolation); shape only
    return torch::cat({x, torch::zeros({x.size(0), T - e, x.size(2), x.size(3), x.size(4)}, x.options())}, 1);
  };
  if (isMotion()) {
    out.eogm = toVec(m.motionForecast(b));
  } else if (m.type == ModelType::kPrednet || m.type == ModelType::kOurs) {
    const Tensor x = pad(m.eogm(b, e));
    out.eogm = toVec(m.occupancy->forward(x, sem, T, e, false).pred.narrow(1, e, P));
  } else if (m.type == ModelType::kDoubleProng) {
    const Tensor x = m.eogm(b, e), mk = m.mask(b, e);
    const Tensor ps = m.stat->forward(pad(x * (1 - mk)), {}, T, e, false).pred;
    const Tensor pd = m.dyn->forward(pad(x * mk), {}, T, e, false).pred;
    out.eogm = toVec(dempster(ps, pd, 2).narrow(1, e, P));
  }
  return out;
}

void Model::setLearningRate(double lr) { impl_->lr = lr; }

void Model::setClassWeights(const std::vector<float>& w) {
  if (impl_->type != ModelType::kSemantic)
    throw core::Error("setClassWeights: only a 'semantic' model has a cross-entropy");
  if (w.empty()) {
    impl_->class_w = Tensor();
    return;
  }
  if (static_cast<int>(w.size()) != impl_->K)
    throw core::Error("setClassWeights: " + std::to_string(w.size()) + " weights for " + std::to_string(impl_->K) +
                      " classes");
  for (float v : w)
    if (!(v >= 0.0f) || !std::isfinite(v)) throw core::Error("setClassWeights: weight " + std::to_string(v));
  impl_->class_w = torch::tensor(w, torch::kFloat32).to(impl_->device);
}
double Model::learningRate() const { return impl_->lr; }

namespace {
io::NamedTensor toNamed(const std::string& name, const Tensor& t) {
  const Tensor c = t.detach().to(torch::kCPU).to(torch::kFloat32).contiguous();
  io::NamedTensor n;
  n.name = name;
  n.shape.assign(c.sizes().begin(), c.sizes().end());
  n.data.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  return n;
}
Tensor fromNamed(const io::NamedTensor& n) {
  return torch::from_blob(const_cast<float*>(n.data.data()), n.shape, torch::kFloat32).clone();
}
}  // namespace

std::vector<io::NamedTensor> Model::parameters() const {
  std::vector<io::NamedTensor> out;
  for (const auto& p : impl_->root->named_parameters()) out.push_back(toNamed(p.key(), p.value()));
  return out;
}

void Model::loadParameters(const std::vector<io::NamedTensor>& params) {
  std::map<std::string, const io::NamedTensor*> by;
  for (const auto& p : params) by[p.name] = &p;
  auto named = impl_->root->named_parameters();
  for (const auto& p : named) {
    auto it = by.find(p.key());
    if (it == by.end())
      throw core::Error("checkpoint lacks parameter '" + p.key() + "' (a different model type or architecture)");
    const auto& t = *it->second;
    if (std::vector<int64_t>(p.value().sizes().begin(), p.value().sizes().end()) != t.shape)
      throw core::Error("parameter '" + p.key() + "' has shape " + shapeStr(t.shape) +
                        " in the checkpoint, model expects " + shapeStr(p.value().sizes()) +
                        " (a different architecture or class count)");
  }
  if (by.size() != named.size())
    for (const auto& [n, t] : by)
      if (!named.contains(n)) throw core::Error("checkpoint has parameter '" + n + "' this model does not");
  torch::NoGradGuard ng;
  for (auto& p : named) p.value().copy_(fromNamed(*by[p.key()]).to(impl_->device));
}

std::vector<io::NamedTensor> Model::optimizerState() const {
  std::vector<io::NamedTensor> out;
  for (const auto& [n, p] : impl_->trainable) {
    out.push_back(toNamed(n + ".exp_avg", impl_->m1.at(n)));
    out.push_back(toNamed(n + ".exp_avg_sq", impl_->m2.at(n)));
  }
  // The step count as two exact float halves (float holds integers < 2^24 exactly).
  const auto s = impl_->step;
  out.push_back({"adam.step", {2}, {static_cast<float>(s >> 24), static_cast<float>(s & 0xFFFFFF)}});
  out.push_back({"adam.lr", {1}, {static_cast<float>(impl_->lr)}});
  return out;
}

void Model::loadOptimizerState(const std::vector<io::NamedTensor>& state) {
  std::map<std::string, const io::NamedTensor*> by;
  for (const auto& t : state) by[t.name] = &t;
  auto need = [&](const std::string& n) -> const io::NamedTensor& {
    auto it = by.find(n);
    if (it == by.end()) throw core::Error("optimizer state lacks '" + n + "'");
    return *it->second;
  };
  torch::NoGradGuard ng;
  for (const auto& [n, p] : impl_->trainable) {
    for (auto* pair : {&impl_->m1, &impl_->m2}) {
      const auto& t = need(n + (pair == &impl_->m1 ? ".exp_avg" : ".exp_avg_sq"));
      if (std::vector<int64_t>(p.sizes().begin(), p.sizes().end()) != t.shape)
        throw core::Error("optimizer state '" + t.name + "' has shape " + shapeStr(t.shape) + ", expected " +
                          shapeStr(p.sizes()));
      (*pair)[n] = fromNamed(t).to(impl_->device);
    }
  }
  const auto& s = need("adam.step");
  if (s.data.size() != 2)
    throw core::Error("optimizer state 'adam.step' must have 2 values, has " + std::to_string(s.data.size()));
  impl_->step = (static_cast<int64_t>(s.data[0]) << 24) + static_cast<int64_t>(s.data[1]);
}

void Model::resetOptimizer() {
  impl_->m1.clear();
  impl_->m2.clear();
  for (const auto& [n, p] : impl_->trainable) {
    impl_->m1[n] = torch::zeros_like(p).detach();
    impl_->m2[n] = torch::zeros_like(p).detach();
  }
  impl_->step = 0;
}

void Model::setSemanticModule(const Model& sem) {
  if (impl_->type != ModelType::kOurs)
    throw core::Error("setSemanticModule: only an 'ours' model has a semantic module");
  if (sem.type() != ModelType::kSemantic)
    throw core::Error("setSemanticModule: expected a 'semantic' model, got '" + modelTypeName(sem.type()) + "'");
  if (sem.numClasses() != impl_->K)
    throw core::Error("semantic module has " + std::to_string(sem.numClasses()) + " classes, this model " +
                      std::to_string(impl_->K) + " (class count differs)");
  std::vector<io::NamedTensor> all = parameters();
  std::map<std::string, io::NamedTensor> by;
  for (auto& t : all) by[t.name] = std::move(t);
  for (auto& t : sem.parameters()) {
    if (!by.count(t.name)) throw core::Error("semantic module parameter '" + t.name + "' unknown to this model");
    by[t.name] = std::move(t);
  }
  std::vector<io::NamedTensor> merged;
  for (auto& [n, t] : by) merged.push_back(std::move(t));
  loadParameters(merged);
}

std::size_t Model::trainableParameterCount() const {
  std::size_t n = 0;
  for (const auto& [k, p] : impl_->trainable) n += static_cast<std::size_t>(p.numel());
  return n;
}
std::size_t Model::parameterCount() const {
  std::size_t n = 0;
  for (const auto& p : impl_->root->parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

double Model::inferenceFlops(int rows, int cols) const {
  double f = 0;
  for (const PredNet* p : {&impl_->semantic, &impl_->occupancy, &impl_->stat, &impl_->dyn})
    if (*p) f += (*p)->flops(rows, cols, impl_->cfg.frames);
  if (impl_->motion) f += impl_->motion->flops(rows, cols);
  return f;
}

}  // namespace ogm::model
