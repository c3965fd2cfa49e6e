# suite.yaml: the regression suite's interim model (docs/REGRESSION.md "Models"), used
# until the cpu.yaml models of the results run ship in assets/models/. tiny.yaml's sizes
# (3 layers, so 128 x 128 pools to 32 x 32 at the top), trained for real: 1,000 stage-1 +
# 250 stage-2 sequence passes per module on the results run's training split. Small
# enough to commit (≈ 60 kB exported) and to train in well under an hour on 2 cores.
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
  val_samples: 32
  seed: 1
  stage1: {epochs: 5, samples_per_epoch: 200, lr: 1.0e-3, lr_late: 1.0e-4, lr_late_epoch: 4}
  stage2: {epochs: 5, samples_per_epoch: 50, lr: 1.0e-4, lr_late: 1.0e-5, lr_late_epoch: 4}
