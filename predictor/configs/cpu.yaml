# cpu.yaml: the paper's method sized for a 2-core CPU box (docs/MODEL.md "Configs").
# Budget per module: 10,000 stage-1 + 2,500 stage-2 sequence passes in <= 3 h on 2
# cores. Occupancy stack sizes (2, 16, 32, 64) (the paper's (2, 48, 96, 192) divided by 3) keep
# 4 layers, so the top layer still sees 16 x 16 cells (5.3 m) of a 128 x 128 grid;
# measured sizes and times are in docs/PERFORMANCE.md (model section).
frames: 20
extrap_start: 5
occupancy:
  stack_sizes: [2, 16, 32, 64]
  layer_loss_weights: [1, 0, 0, 0]
  pixel_max: 1.0
  gate_activation: hard_sigmoid
semantic:
  # first entry = K, set from `labels`. Narrower than the occupancy module: its layer 0
  # is fixed by K (R_0 = K, E_0 = 2K channels at 128 x 128), and at (K, 16, 32, 64) it
  # measured 1.78 s CPU per training sequence, over the 3-hour budget on 2 cores.
  stack_sizes: [12, 12, 24, 48]
  layer_loss_weights: [1, 0, 0, 0]
double_prong:
  static:
    stack_sizes: [2, 16, 32]       # the paper's 3-layer static prong (2, 48, 96), / 3
  dynamic:
    stack_sizes: [2, 16]           # the paper's 2-layer dynamic prong (2, 48), / 3
  dynamic_loss_weight: 10
labels: full
train:
  batch_size: 4
  val_samples: 64
  seed: 1
  # 20 x 500 = 10,000 stage-1 passes; 10 x 250 = 2,500 stage-2 passes.
  stage1: {epochs: 20, samples_per_epoch: 500, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 18}
  stage2: {epochs: 10, samples_per_epoch: 250, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 8}
