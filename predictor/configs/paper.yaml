# paper.yaml: the paper's sizes (PAPER.md): PredNet (2, 48, 96, 192), R stacks equal,
# layer loss weights [1, 0, 0, 0], Adam 1e-4 then 1e-5 after epoch 75 of 80, batch 16.
# For a machine with a CUDA LibTorch (`--device cuda`); about 0.8 s per sample's
# inference on 2 CPU cores. Double-Prong: static (2, 48, 96), dynamic (2, 48).
frames: 20
extrap_start: 5
occupancy:
  stack_sizes: [2, 48, 96, 192]
  layer_loss_weights: [1, 0, 0, 0]
  pixel_max: 1.0
  gate_activation: hard_sigmoid
semantic:
  stack_sizes: [12, 48, 96, 192]  # first entry = K, set from `labels`
  layer_loss_weights: [1, 0, 0, 0]
double_prong:
  static:
    stack_sizes: [2, 48, 96]
  dynamic:
    stack_sizes: [2, 48]
  dynamic_loss_weight: 10
labels: full
train:
  batch_size: 16
  val_samples: 100
  seed: 1
  # samples per epoch as the ref code (500 sequences per epoch, 100 validation).
  stage1: {epochs: 80, samples_per_epoch: 500, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 75}
  stage2: {epochs: 80, samples_per_epoch: 500, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 75}
