# The motion experiment's variant of predictor/configs/motion.yaml: no ego-motion step (ablation); nothing else differs.
# motion.yaml: the motion-aware forecaster (model types ours-motion and prednet-motion;
# docs/MODEL.md "Motion-aware models"), sized for a 2-core CPU: one U-Net pass per
# forecast instead of a 20-step recurrence. The training budget and schedule were chosen
# on the validation split (docs/RESULTS.md "Motion-aware models").
frames: 20
extrap_start: 5
labels: full
motion:
  channels: [16, 32, 64, 64]   # U-Net widths at 128, 64, 32, 16 cells a side
  max_flow: 3.0                # cells/frame: 10 m/s at 0.33 m cells and 10 Hz
  ego_motion: false
  flow: true
  loss: brier
  dynamic_weight: 4
train:
  batch_size: 8
  val_samples: 128
  seed: 1
  grad_clip: 1.0
  # one stage: the forecast itself is the loss (no error mode, no recursion)
  stage1: {epochs: 5, samples_per_epoch: 1000, lr: 1.0e-3, lr_late: 2.0e-4, lr_late_epoch: 4}
  stage2: {epochs: 0, samples_per_epoch: 1}
