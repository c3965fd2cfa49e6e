#pragma once
// The motion-aware forecaster behind the model types ours-motion and prednet-motion
// (internal to predictor/model/: includes LibTorch). One pass, not a recurrence:
//   1. ego-motion compensation (Mohajerin & Rohani 2019; MotionNet, Wu et al. 2020):
//      the observed eOGMs are resampled into the last observed ego frame with the
//      observed ego poses;
//   2. a U-Net (Ronneberger et al. 2015) over the aligned eOGMs and, for ours-motion,
//      the one-hot of the last observed SMGM, which also enters every decoder level
//      and both heads (semantics decide where things move);
//   3. a flow head: a per-cell velocity v [cells/frame] in the last observed frame;
//      future step k samples the last eOGM at x - k v(x) (backward warping of the
//      occupancy, as the flow-warped occupancy of the Waymo Occupancy Flow challenge);
//   4. a completion head: per step and cell, logits added to the log of the warped
//      masses {O, E, unknown}, then a softmax (so m(O), m(E) >= 0 and m(O) + m(E) <= 1
//      by construction), plus a learned per-step bias for cells that come into the
//      grid from outside it;
//   5. the forecast of step k is read in the ego frame of step k, extrapolated with
//      the last observed step's rigid motion repeated (constant speed and yaw rate);
//      the future poses are never an input.
// The heads' last convolutions start at zero, so an untrained model is ego-motion
// persistence with edge continuation: the last eOGM carried by the extrapolated ego
// motion, cells entering the grid taking the masses of the nearest edge cell.
#include <torch/torch.h>

#include "core/config/model.hpp"

namespace ogm::model {

struct MotionNetImpl : torch::nn::Module {
  /// `classes` = K of the one-hot semantic input; 0 = no semantic input (prednet-motion).
  MotionNetImpl(const core::MotionNetConfig& cfg, int classes, int observed, int predicted);

  /// eogm [B, T_obs, 2, H, W]; onehot [B, K, H, W] of the last observed SMGM or undefined;
  /// poses [B, T_obs, 3] float64 (world x, y, yaw) on the CPU; resolution [m/cell].
  /// Returns the forecast masses [B, T_pred, 2, H, W] (m(O), m(E)).
  torch::Tensor forward(const torch::Tensor& eogm, const torch::Tensor& onehot, const torch::Tensor& poses,
                        double resolution);

  /// The loss of `forecast` against the true future masses `target` [B, P, 2, H, W]
  /// with cells of the future dynamic mask `mask` [B, P, H, W] (float 0/1) weighted
  /// 1 + dynamic_weight: a weighted mean of the Brier term or the L1 term (config.loss).
  torch::Tensor loss(const torch::Tensor& forecast, const torch::Tensor& target, const torch::Tensor& mask) const;

  /// Multiply-add FLOPs (2 per MAC) of the convolutions of one sample on rows x cols.
  double flops(int rows, int cols) const;
  /// The grid sides must be divisible by this (the U-Net's poolings).
  int sideMultiple() const { return 1 << (static_cast<int>(cfg.channels.size()) - 1); }

  core::MotionNetConfig cfg;
  int classes, observed, predicted;
  std::vector<torch::nn::Conv2d> enc_a, enc_b, dec_a, dec_b;
  torch::nn::Conv2d flow_hidden{nullptr}, flow_out{nullptr}, comp_out{nullptr};
  torch::Tensor outside_bias;  // [P, 3] logits added where step k samples outside the last grid
};
TORCH_MODULE(MotionNet);

/// theta [B, 2, 3] of F::affine_grid (align_corners = false) that maps each cell of a
/// rows x cols ego-centred grid of frame `to` to its position in frame `from`, for
/// world poses (x, y, yaw) of both: the DESIGN grid convention (x forward = +column,
/// y left = -row). poses_from / poses_to: [B, 3] float64.
torch::Tensor egoWarpTheta(const torch::Tensor& poses_from, const torch::Tensor& poses_to, int rows, int cols,
                           double resolution);

/// The observed poses' last step repeated k times: world poses [B, 3] of future step k
/// (k >= 1) from poses [B, T_obs, 3] (constant speed and yaw rate, the last interval).
torch::Tensor extrapolatePoses(const torch::Tensor& poses, int k);

}  // namespace ogm::model
