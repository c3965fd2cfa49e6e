# Signalised 4-way intersection: cars turn right, left and go straight; pedestrians use
# the crosswalks; cyclists share the road (no bike lanes). The ego turns left (west -> north).
name: intersection
description: Signalised 4-way intersection with turning traffic, pedestrians on the crosswalks and cyclists on the road
seed: 7
warmup: 40      # [s] fill the approaches before recording
duration: 20    # [s] 200 frames
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: ../assets/networks/intersection.nod.xml
  edges: ../assets/networks/intersection.edg.xml
  sidewalks: true
  crossings: true
  bike_lanes: false
  traffic_lights: true
demand:
  flows:
    - {class: car, rate: 1500, origins: fringe, destinations: fringe}
    - {class: bicycle, rate: 300, origins: fringe, destinations: fringe}
    - {class: pedestrian, rate: 1200}
    - {class: truck, rate: 40, origins: fringe, destinations: fringe}
ego:
  route: [w_in, n_out]   # left turn
  class: car
  depart: 30            # [s] reaches the stop line around the start of recording
