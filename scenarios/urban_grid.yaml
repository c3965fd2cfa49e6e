# Dense urban grid with many pedestrians: 4 x 4 blocks of 100 m, one lane each way with a
# bike lane and sidewalks, crosswalks and signals at every junction; nodes perturbed up to
# 1.5 m in height so streets climb and dip.
name: urban_grid
description: Dense 4x4 urban grid, signalised, bike lanes, many pedestrians, hilly (perturbed z)
seed: 3
warmup: 60
duration: 20
sensor: waymo-top
grid: default
network:
  type: grid
  grid: {x: 4, y: 4, length: 100, attach_length: 60}
  lanes: 1
  speed: 13.89
  perturb_z: 1.5       # [m] random node elevation
  sidewalks: true
  crossings: true
  bike_lanes: true
  traffic_lights: true
demand:
  flows:
    - {class: car, rate: 1800, origins: fringe, destinations: fringe}
    - {class: car, rate: 900}
    - {class: bicycle, rate: 300}
    - {class: pedestrian, rate: 4000}
    - {class: delivery, rate: 60}
ego: auto
