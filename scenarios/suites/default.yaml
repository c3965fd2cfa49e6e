# The default regression suite (docs/REGRESSION.md): every bundled scenario through
# SUMO -> LiDAR -> grid builder -> predictor, with pipeline, predictor, golden and
# determinism checks. Bounds were set from the values over 5 seeds (`ogmsim regress --seed-offset
# 0..4`, docs/REGRESSION.md "Margins and spreads") with room to spare, so reruns with
# other seeds pass; the planted faults (scripts/regression-power) move their checks far
# outside them.
name: default
description: Bundled scenarios through the whole pipeline; pipeline, predictor, golden and determinism checks
models:
  # The motion-aware forecaster (assets/models/ours-motion.h5, docs/MODELS.md: motion.yaml,
  # 5,000 sequence passes on the noisy SMGMs), the suite's model on the scenario cases and
  # intersection_objects. OGM_REGRESSION_MODELS points the suite at another folder holding
  # an ours-motion.h5 (CTest and scripts/demo set it; docs/REGRESSION.md).
  ours_motion: ${OGM_REGRESSION_MODELS:-../../assets/models}/ours-motion.h5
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
    model: ours_motion
    checks:
      - {type: metric, metric: mse, max: 0.08, max_ratio: 1.0}   # 5 seeds: 0.0069-0.0139, 0.49-0.82 x persistence
      - {type: agent_count, class: all, min: 1.5, max: 15}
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
    model: ours_motion
    checks:
      - {type: metric, metric: mse, max: 0.08, max_ratio: 1.0}   # 5 seeds: 0.013-0.026, 0.27-0.80 x persistence
      - {type: agent_count, class: all, min: 0.2, max: 15}
      - {type: points, class: road, min: 0.12, max: 0.45}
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
  # 120 frames (12 s): the ego starts on the ramp, where in the first 6 s there is at
  # times no other agent in the grid (2 of 10 seeds); by 12 s it has merged into the
  # motorway traffic.
  - name: highway_merge
    scenario: ../highway_merge.yaml
    frames: 120
    checks:
      - {type: agent_count, class: all, min: 0.1, max: 6}
      - {type: points, class: road, min: 0.05, max: 0.32}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.03, max: 0.18}
      - {type: cells, class: unobserved, min: 0.4, max: 0.85}
      - {type: cells, class: certain, min: 0.65}
      - {type: ground_removal, quantity: precision, min: 0.9}
      - {type: ground_removal, quantity: recall, min: 0.72}
      - {type: agent_occupancy, class: all, min: 0.15}
  - name: urban_grid
    scenario: ../urban_grid.yaml
    sequences: 3
    model: ours_motion
    checks:
      - {type: metric, metric: mse, max: 0.12, max_ratio: 0.85}  # 5 seeds: 0.022-0.058, 0.32-0.63 x persistence
      - {type: points, class: pedestrian, min: 0.00005}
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
      - {type: points, class: other_vehicle, min: 0.007}
      - {type: points, class: others, max: 0.0001}
      - {type: cells, class: road, min: 0.1, max: 0.35}
      - {type: cells, class: unobserved, min: 0.35, max: 0.8}
      - {type: cells, class: certain, min: 0.75}
      - {type: ground_removal, quantity: precision, min: 0.88}
      - {type: ground_removal, quantity: recall, min: 0.9}
      - {type: agent_occupancy, class: all, min: 0.3}
  # Moving objects held by the predictor. 160 frames = 15 overlapping windows (stride 10),
  # so 12-36 moving cars and 24-57 moving objects are seen per run (counted per window);
  # fewer windows leave too few objects for a bound (docs/REGRESSION.md "Object
  # persistence"). Over 5 seeds ours-motion holds 0.885-1.00 of the cars and 0.93-1.00 of
  # all moving objects one step (0.1 s) ahead (a model that drops them holds 0); its MSE is
  # 0.48-0.81 x persistence and 0.675-0.838 x ego-motion persistence, where an untrained
  # ours-motion (its non-learned prior) scores 0.941-0.976 x, so the second bound catches it.
  # At 0.5-1.5 s the held share spreads 0-0.48 over seeds (persistence's 0-0.52): no bound.
  - name: intersection_objects
    scenario: ../intersection.yaml
    frames: 160
    stride: 10
    sequences: 15
    model: ours_motion
    checks:
      - {type: metric, metric: mse, max_ratio: 1.0}
      - {type: metric, metric: mse, max_ratio: 0.9, ratio_to: ego_motion_persistence, name: metric.mse.vs_ego_motion}
      - {type: object_persistence, class: car, horizon: 0.1, min: 0.7, min_seen: 5}
      - {type: object_persistence, class: all, horizon: 0.1, min: 0.75, min_seen: 10}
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
