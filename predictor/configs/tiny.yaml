# tiny.yaml: trains in seconds on 2 cores, for tests (the `tiny_model` CTest fixture,
# 32 x 32 synthetic grids). Not a useful predictor.
frames: 20
extrap_start: 5
occupancy:
  stack_sizes: [2, 8, 16]
semantic:
  stack_sizes: [12, 8, 16]   # first entry = K, set from `labels`
double_prong:
  static:
    stack_sizes: [2, 8, 16]
  dynamic:
    stack_sizes: [2, 8]
  dynamic_loss_weight: 10
labels: full
train:
  batch_size: 4
  val_samples: 4
  seed: 1
  stage1: {epochs: 2, samples_per_epoch: 8, lr: 1.0e-3, lr_late: 1.0e-4, lr_late_epoch: 1}
  stage2: {epochs: 1, samples_per_epoch: 4, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 1}
motion:
  channels: [8, 16, 16]
