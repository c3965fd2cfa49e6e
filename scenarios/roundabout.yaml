# Single-lane roundabout (30 m radius) with four two-lane arms; cars, a few trucks and
# cyclists circulate, pedestrians cross the arms. The ego enters from the west and leaves north.
name: roundabout
description: Single-lane roundabout with four arms; cars, trucks, cyclists and pedestrians
seed: 5
warmup: 40
duration: 20
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: ../assets/networks/roundabout.nod.xml
  edges: ../assets/networks/roundabout.edg.xml
  sidewalks: true
  crossings: true
  traffic_lights: false
  roundabouts: true
demand:
  flows:
    - {class: car, rate: 1300, origins: fringe, destinations: fringe}
    - {class: truck, rate: 60, origins: fringe, destinations: fringe}
    - {class: bicycle, rate: 250, origins: fringe, destinations: fringe}
    - {class: pedestrian, rate: 500}
ego:
  route: [w_in, n_out]
  class: car
  depart: 32
