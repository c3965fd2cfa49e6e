# The default regression suite (docs/REGRESSION.md): every bundled scenario through
# SUMO -> LiDAR -> grid builder -> predictor, with pipeline, predictor, golden and
# determinism checks. Bounds were set from the values over 5 seeds (`ogmsim regress --seed-offset
# 0..4`, docs/REGRESSION.md "Margins and spreads") with room to spare, so reruns with
# other seeds pass; the planted faults (scripts/regression-power) move their checks far
# outside them.
name: default
description: Bundled scenarios through the whole pipeline; pipeline, predictor, golden and determinism checks
models:
  # Until the cpu.yaml models of the results run (issue 9) ship as assets/models/ours.h5,
  # the suite's model is the committed interim assets/models/suite/ours.h5: ours at
  # predictor/configs/suite.yaml size (tiny.yaml's layers), trained for real (1,000 +
  # 250 sequence passes per module on the results run's training split). Its MSE is
  # 0.79-1.38 x persistence on the two predictor cases over 5 seeds; an untrained model
  # of the same configuration scores 3-10 x persistence, which the ratio bounds catch.
  # Its object-persistence bounds are one step ahead only (case intersection_objects):
  # this small model loses most moving objects by 0.5 s (as the paper's PredNet baseline
  # does); longer horizons come with the shipped models (docs/REGRESSION.md).
  ours: ${OGM_REGRESSION_MODELS:-../../assets/models/suite}/ours.h5
  # The results run's PredNet (assets/models/prednet.h5, docs/MODELS.md: cpu.yaml, its
  # full budget of 10,000 + 2,500 sequence passes), the first shipped checkpoint.
  prednet: ../../assets/models/prednet.h5
  # The results run's Double-Prong (assets/models/double-prong.h5, docs/MODELS.md: cpu.yaml,
  # 10,000 + 2,500 sequence passes), the second shipped checkpoint.
  double_prong: ../../assets/models/double-prong.h5
defaults:
  frames: 60
  stride: 20      # 60 frames = 3 windows of 20 for the cases with predictor checks
  timeout: 300
cases:
  - name: intersection
    scenario: ../intersection.yaml
    sequences: 3
    model: ours
    checks:
      - {type: metric, metric: mse, max: 0.08, max_ratio: 2.0}
      - {type: agent_count, class: all, min: 1.5, max: 15}
      - {type: agent_count, class: pedestrian, min: 0.2}
      - {type: points, class: pedestrian, min: 0.0005}
      - {type: points, class: road, min: 0.18, max: 0.45}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.08, max: 0.35}
      - {type: cells, class: unobserved, min: 0.35, max: 0.8}
      - {type: cells, class: others, max: 0.0001}
      - {type: cells, class: certain, min: 0.85}
      - {type: ground_removal, quantity: precision, min: 0.9}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: ground_removal, quantity: height, min: -0.2, max: 0.2}
      - {type: agent_occupancy, class: all, min: 0.6}
  - name: roundabout
    scenario: ../roundabout.yaml
    sequences: 3
    model: ours
    checks:
      - {type: metric, metric: mse, max: 0.08, max_ratio: 1.6}
      - {type: agent_count, class: all, min: 0.5, max: 15}
      - {type: points, class: road, min: 0.18, max: 0.45}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.08, max: 0.3}
      - {type: cells, class: unobserved, min: 0.35, max: 0.8}
      - {type: cells, class: certain, min: 0.8}
      - {type: ground_removal, quantity: precision, min: 0.9}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: agent_occupancy, class: all, min: 0.55}
  - name: arterial
    scenario: ../arterial.yaml
    checks:
      - {type: agent_count, class: car, min: 3, max: 20}
      - {type: points, class: car, min: 0.03}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.07, max: 0.25}
      - {type: cells, class: unobserved, min: 0.4, max: 0.85}
      - {type: cells, class: certain, min: 0.85}
      - {type: ground_removal, quantity: precision, min: 0.88}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: agent_occupancy, class: all, min: 0.75}
  - name: highway_merge
    scenario: ../highway_merge.yaml
    checks:
      - {type: agent_count, class: all, min: 0.1, max: 6}
      - {type: points, class: road, min: 0.04, max: 0.12}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.025, max: 0.08}
      - {type: cells, class: unobserved, min: 0.4, max: 0.85}
      - {type: cells, class: certain, min: 0.65}
      - {type: ground_removal, quantity: precision, min: 0.9}
      - {type: ground_removal, quantity: recall, min: 0.72}
      - {type: agent_occupancy, class: all, min: 0.15}
  - name: urban_grid
    scenario: ../urban_grid.yaml
    sequences: 3
    model: ours
    checks:
      - {type: metric, metric: mse, max: 0.24}
      - {type: agent_count, class: pedestrian, min: 0.2}
      - {type: points, class: pedestrian, min: 0.0003}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.07, max: 0.22}
      - {type: cells, class: unobserved, min: 0.45, max: 0.85}
      - {type: cells, class: certain, min: 0.65}
      - {type: ground_removal, quantity: precision, min: 0.9}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: agent_occupancy, class: all, min: 0.5}
  - name: bus_truck_intersection
    scenario: ../bus_truck_intersection.yaml
    checks:
      - {type: agent_count, class: other_vehicle, min: 0.2}
      - {type: points, class: other_vehicle, min: 0.03}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.1, max: 0.35}
      - {type: cells, class: unobserved, min: 0.35, max: 0.8}
      - {type: cells, class: certain, min: 0.75}
      - {type: ground_removal, quantity: precision, min: 0.88}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: agent_occupancy, class: all, min: 0.3}
  # Moving objects held by the predictor. 160 frames = 15 overlapping windows (stride 10),
  # so 12-43 moving cars and 24-76 moving objects are seen per run (counted per window);
  # fewer windows leave too few objects for a bound (docs/REGRESSION.md "Object
  # persistence"). Over 10 seeds the interim model holds 0.46-0.86 of the cars and
  # 0.37-0.76 of all moving objects one step (0.1 s) ahead; an untrained model holds none.
  # Longer horizons are too noisy at this model size (cars at 0.2 s: 0.08-0.58).
  - name: intersection_objects
    scenario: ../intersection.yaml
    frames: 160
    stride: 10
    sequences: 15
    model: ours
    checks:
      - {type: metric, metric: mse, max_ratio: 2.0}
      - {type: object_persistence, class: car, horizon: 0.1, min: 0.3, min_seen: 5}
      - {type: object_persistence, class: all, horizon: 0.1, min: 0.25, min_seen: 10}
  # The shipped PredNet on the same situation. Over 10 seeds: MSE 0.78-0.98 x persistence
  # (untrained: 9.9 x); cars held at 0.1 s 0.46-0.92, all moving objects 0.51-0.92
  # (untrained: 0). At 0.5 s it holds 0.00-0.50 of the cars, too wide for a bound.
  - name: intersection_prednet
    scenario: ../intersection.yaml
    frames: 160
    stride: 10
    sequences: 15
    model: prednet
    checks:
      - {type: metric, metric: mse, max_ratio: 1.25}
      - {type: object_persistence, class: car, horizon: 0.1, min: 0.3, min_seen: 5}
      - {type: object_persistence, class: all, horizon: 0.1, min: 0.3, min_seen: 10}
  # The shipped Double-Prong on the same situation. Over 10 seeds: MSE 0.87-1.26 x
  # persistence (untrained: 9.8 x); IS 9.2-17 x persistence's (untrained: 330 x: it hedges,
  # so its frames often lack an occupied cell, docs/RESULTS.md); cars held at 0.1 s
  # 0.73-1.00, all moving objects 0.56-0.93 (untrained: 0). At 0.2 s cars 0.08-0.67: no bound.
  - name: intersection_double_prong
    scenario: ../intersection.yaml
    frames: 160
    stride: 10
    sequences: 15
    model: double_prong
    checks:
      - {type: metric, metric: mse, max_ratio: 1.6}
      - {type: metric, metric: is, max_ratio: 30}
      - {type: object_persistence, class: car, horizon: 0.1, min: 0.4, min_seen: 5}
      - {type: object_persistence, class: all, horizon: 0.1, min: 0.35, min_seen: 10}
  - name: determinism
    scenario: ../roundabout.yaml
    frames: 30
    checks:
      - {type: determinism}
  - name: golden
    checks:
      - {type: golden_grid, scene: street, file: ../../assets/golden/regression/street_eogm.npy, tolerance: 1.0e-5}
      - {type: golden_render, input: ../../assets/golden/regression/inputs/street_eogm_last.npy, cell_px: 2,
         file: ../../assets/golden/regression/street_eogm_last.png}
