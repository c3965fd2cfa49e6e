// The motion-aware forecaster (motion_net.hpp gives the method and its references).
#include "predictor/model/motion_net.hpp"

#include <cmath>

#include "core/error.hpp"

namespace ogm::model {
namespace {
using torch::Tensor;
namespace F = torch::nn::functional;

torch::nn::Conv2d conv3(int in, int out) { return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).padding(1)); }

Tensor sample(const Tensor& img, const Tensor& grid, bool zeros) {
  auto o = F::GridSampleFuncOptions().mode(torch::kBilinear).align_corners(false);
  if (zeros)
    o.padding_mode(torch::kZeros);
  else
    o.padding_mode(torch::kBorder);
  return F::grid_sample(img, grid, o);
}

Tensor gridFor(const Tensor& theta, int64_t B, int64_t H, int64_t W, const torch::TensorOptions& opts) {
  return F::affine_grid(theta.to(opts), {B, 1, H, W}, /*align_corners=*/false);
}
}  // namespace

Tensor egoWarpTheta(const Tensor& from, const Tensor& to, int rows, int cols, double res) {
  // rel = from^-1 o to: a point q of frame `to` is R q + t in frame `from`.
  const Tensor f = from.to(torch::kFloat64), g = to.to(torch::kFloat64);
  const Tensor fyaw = f.select(1, 2), c0 = torch::cos(fyaw), s0 = torch::sin(fyaw);
  const Tensor dx = g.select(1, 0) - f.select(1, 0), dy = g.select(1, 1) - f.select(1, 1);
  const Tensor tx = c0 * dx + s0 * dy, ty = -s0 * dx + c0 * dy;
  const Tensor yaw = g.select(1, 2) - fyaw, c = torch::cos(yaw), s = torch::sin(yaw);
  // Normalised grid coordinates n = (u, v) are metric (x, y) = S n with S = diag(a, -b)
  // (x forward = +column, y left = -row): theta = [S^-1 R S | S^-1 t].
  const double a = cols * res / 2.0, b = rows * res / 2.0;
  const Tensor r0 = torch::stack({c, s * (b / a), tx / a}, 1);
  const Tensor r1 = torch::stack({-s * (a / b), c, -ty / b}, 1);
  return torch::stack({r0, r1}, 1);  // [B, 2, 3]
}

Tensor extrapolatePoses(const Tensor& poses, int k) {
  const Tensor p = poses.to(torch::kCPU, torch::kFloat64).contiguous();
  const int64_t B = p.size(0), T = p.size(1);
  Tensor out = torch::empty({B, 3}, torch::kFloat64);
  auto P = p.accessor<double, 3>();
  auto O = out.accessor<double, 2>();
  for (int64_t b = 0; b < B; ++b) {
    double x = P[b][T - 1][0], y = P[b][T - 1][1], yaw = P[b][T - 1][2];
    double mx = 0, my = 0, myaw = 0;  // the last step's motion in the frame of its start
    if (T >= 2) {
      const double px = P[b][T - 2][0], py = P[b][T - 2][1], pyaw = P[b][T - 2][2];
      const double c = std::cos(pyaw), s = std::sin(pyaw);
      mx = c * (x - px) + s * (y - py);
      my = -s * (x - px) + c * (y - py);
      myaw = std::remainder(yaw - pyaw, 2.0 * M_PI);
    }
    for (int i = 0; i < k; ++i) {  // pose o motion, k times
      const double c = std::cos(yaw), s = std::sin(yaw);
      x += c * mx - s * my;
      y += s * mx + c * my;
      yaw += myaw;
    }
    O[b][0] = x;
    O[b][1] = y;
    O[b][2] = yaw;
  }
  return out;
}

MotionNetImpl::MotionNetImpl(const core::MotionNetConfig& c, int K, int obs, int pred)
    : cfg(c), classes(K), observed(obs), predicted(pred) {
  const auto& ch = cfg.channels;
  const int L = static_cast<int>(ch.size());
  if (L < 2) throw core::Error("MotionNet: motion.channels needs >= 2 levels, got " + std::to_string(L));
  int in = 2 * obs + K;
  for (int l = 0; l < L; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    enc_a.push_back(register_module("enc" + std::to_string(l) + "a", conv3(in, ch[ul])));
    enc_b.push_back(register_module("enc" + std::to_string(l) + "b", conv3(ch[ul], ch[ul])));
    in = ch[ul];
  }
  // dec_a[l] takes up(level l + 1) + skip of level l + the pooled one-hot of level l
  for (int l = 0; l < L - 1; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    dec_a.push_back(register_module("dec" + std::to_string(l) + "a", conv3(ch[ul + 1] + ch[ul] + K, ch[ul])));
    dec_b.push_back(register_module("dec" + std::to_string(l) + "b", conv3(ch[ul], ch[ul])));
  }
  const int head_in = ch[0] + K;
  if (cfg.flow) {
    flow_hidden = register_module("flow_hidden", conv3(head_in, ch[0]));
    flow_out = register_module("flow_out", conv3(ch[0], 2));
  }
  comp_out = register_module("comp_out", conv3(head_in, 3 * pred));
  outside_bias = register_parameter("outside_bias", torch::zeros({pred, 3}));
  torch::NoGradGuard ng;
  for (auto& p : named_parameters()) {
    if (p.key().find("bias") != std::string::npos)
      p.value().zero_();
    else
      torch::nn::init::kaiming_uniform_(p.value(), 0.0, torch::kFanIn, torch::kReLU);
  }
  // Zero heads: the untrained model is its non-learned prior (header comment).
  comp_out->weight.zero_();
  if (flow_out) flow_out->weight.zero_();
  // channels-last weights, so oneDNN takes its fast path without reordering per call
  // (loadParameters copies into them and keeps the layout; saving reads them contiguous)
  if (cfg.channels_last)
    for (auto& p : parameters())
      if (p.dim() == 4) p.set_data(p.contiguous(at::MemoryFormat::ChannelsLast));
}

Tensor MotionNetImpl::forward(const Tensor& eogm, const Tensor& onehot, const Tensor& poses, double res) {
  const int64_t B = eogm.size(0), H = eogm.size(3), W = eogm.size(4);
  const int T = observed, L = static_cast<int>(cfg.channels.size());
  if (eogm.size(1) < T)
    throw core::Error("MotionNet: " + std::to_string(eogm.size(1)) + " observed frames, expected " + std::to_string(T));
  if (cfg.ego_motion && !(res > 0))
    throw core::Error("MotionNet: the grid resolution must be positive, got " + std::to_string(res));
  const auto opts = eogm.options();
  const Tensor p_last = poses.select(1, T - 1);
  // 1. The observed eOGMs in the last observed ego frame (unknown where they saw nothing).
  std::vector<Tensor> inputs;
  for (int j = 0; j < T; ++j) {
    Tensor f = eogm.select(1, j);
    if (cfg.ego_motion && j < T - 1)
      f = sample(f, gridFor(egoWarpTheta(poses.select(1, j), p_last, H, W, res), B, H, W, opts), true);
    inputs.push_back(f);
  }
  if (classes > 0) inputs.push_back(onehot);
  // 2. U-Net; the one-hot also enters every decoder level and the heads.
  std::vector<Tensor> skips, sem;
  Tensor x = torch::cat(inputs, 1);
  Tensor s = classes > 0 ? onehot : Tensor();
  if (cfg.channels_last) {
    x = x.contiguous(at::MemoryFormat::ChannelsLast);
    if (s.defined()) s = s.contiguous(at::MemoryFormat::ChannelsLast);
  }
  for (int l = 0; l < L; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    if (l > 0) {
      x = F::max_pool2d(x, F::MaxPool2dFuncOptions(2));
      if (s.defined()) s = F::avg_pool2d(s, F::AvgPool2dFuncOptions(2));
    }
    x = torch::relu(enc_b[ul]->forward(torch::relu(enc_a[ul]->forward(x))));
    skips.push_back(x);
    sem.push_back(s);
  }
  for (int l = L - 2; l >= 0; --l) {
    const auto ul = static_cast<std::size_t>(l);
    std::vector<Tensor> in{
        F::interpolate(x,
                       F::InterpolateFuncOptions().scale_factor(std::vector<double>{2.0, 2.0}).mode(torch::kNearest)),
        skips[ul]};
    if (sem[ul].defined()) in.push_back(sem[ul]);
    x = torch::relu(dec_b[ul]->forward(torch::relu(dec_a[ul]->forward(torch::cat(in, 1)))));
  }
  const Tensor h = classes > 0 ? torch::cat({x, sem[0]}, 1) : x;
  // 3./4. Heads: velocity [cells/frame] and per-step completion logits.
  Tensor vn;  // velocity in normalised grid units per frame, [B, 2, H, W] (u = column, v = row)
  if (cfg.flow) {
    const Tensor v = cfg.max_flow * torch::tanh(flow_out->forward(torch::relu(flow_hidden->forward(h)))).contiguous();
    vn = v * torch::tensor({2.0f / static_cast<float>(W), 2.0f / static_cast<float>(H)}, opts).view({1, 2, 1, 1});
  }
  const Tensor delta = comp_out->forward(h).contiguous().view({B, predicted, 3, H, W});
  const Tensor last = eogm.select(1, T - 1);
  const Tensor last3 = torch::cat({last, (1 - last.sum(1, true)).clamp_min(0)}, 1);
  const Tensor identity =
      torch::tensor({1.0, 0.0, 0.0, 0.0, 1.0, 0.0}, torch::kFloat64).view({1, 2, 3}).expand({B, 2, 3});
  std::vector<Tensor> out;
  for (int k = 1; k <= predicted; ++k) {
    // 5. cells of future frame k in the last observed frame
    const Tensor theta =
        cfg.ego_motion ? egoWarpTheta(p_last, extrapolatePoses(poses.narrow(1, 0, T), k), H, W, res) : identity;
    const Tensor g = gridFor(theta, B, H, W, opts);  // [B, H, W, 2]
    Tensor src = g;
    if (cfg.flow) src = g - static_cast<double>(k) * sample(vn, g, false).permute({0, 2, 3, 1});
    const Tensor warped = sample(last3, src, false);
    const Tensor d = cfg.ego_motion ? sample(delta.select(1, k - 1), g, false) : delta.select(1, k - 1);
    const Tensor outside = (g.abs() > 1.0).any(3, true).permute({0, 3, 1, 2}).to(opts.dtype());
    const Tensor logits =
        torch::log(warped.clamp_min(1e-4)) + d + outside * outside_bias.select(0, k - 1).view({1, 3, 1, 1});
    out.push_back(torch::softmax(logits, 1).narrow(1, 0, 2));
  }
  return torch::stack(out, 1);
}

Tensor MotionNetImpl::loss(const Tensor& f, const Tensor& target, const Tensor& mask) const {
  const Tensor w = 1 + cfg.dynamic_weight * mask;  // [B, P, H, W]
  const Tensor mO = f.select(2, 0), mE = f.select(2, 1), tO = target.select(2, 0), tE = target.select(2, 1);
  Tensor l;
  if (cfg.loss == "l1") {
    l = 0.25 * ((mO - tO).abs() + (mE - tE).abs());  // 0.5 x the mean over both masses
  } else {
    // Brier score of p(O) = 0.5 (1 - m(E)) + 0.5 m(O) (the metrics' pignistic p(O)) plus
    // half the squared mass errors: a proper scoring rule, minimised by the mean.
    const Tensor dp = 0.5 * ((mO - tO) - (mE - tE));
    l = dp * dp + 0.5 * ((mO - tO).square() + (mE - tE).square());
  }
  return (w * l).sum() / w.sum();
}

double MotionNetImpl::flops(int rows, int cols) const {
  double f = 0;
  auto conv = [&](const torch::nn::Conv2d& m, int level) {
    if (!m) return;
    const auto& o = m->options;
    const double area = static_cast<double>(rows >> level) * static_cast<double>(cols >> level);
    f += 2.0 * 9.0 * static_cast<double>(o.in_channels()) * static_cast<double>(o.out_channels()) * area;
  };
  for (std::size_t l = 0; l < enc_a.size(); ++l) {
    conv(enc_a[l], static_cast<int>(l));
    conv(enc_b[l], static_cast<int>(l));
  }
  for (std::size_t l = 0; l < dec_a.size(); ++l) {
    conv(dec_a[l], static_cast<int>(l));
    conv(dec_b[l], static_cast<int>(l));
  }
  conv(flow_hidden, 0);
  conv(flow_out, 0);
  conv(comp_out, 0);
  return f;
}

}  // namespace ogm::model
