# Multi-lane arterial with traffic in both directions: 1.2 km, three lanes each way, side
# streets at three junctions (the middle one signalised). The road climbs 6 m to a crest
# at the middle junction and falls again (about 2 % grade), so ground removal is tested on
# more than a flat plane.
name: arterial
description: Three-lane arterial, both directions, over a crest; side streets and one signalised junction
seed: 11
warmup: 60      # [s] traffic fills the whole corridor
duration: 20    # [s] 200 frames
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: ../assets/networks/arterial.nod.xml
  edges: ../assets/networks/arterial.edg.xml
  sidewalks: true      # side streets (<= 13.89 m/s) get sidewalks
  crossings: true
  traffic_lights: false  # the middle junction is a traffic_light node in the plain file
demand:
  flows:
    - {class: car, rate: 1500, from: [W_J1], to: [J3_E]}
    - {class: car, rate: 1500, from: [E_J3], to: [J1_W]}
    - {class: car, rate: 400, origins: fringe, destinations: fringe}
    - {class: truck, rate: 120, from: [W_J1, E_J3], to: [J3_E, J1_W]}
    - {class: bus, rate: 40, from: [W_J1, E_J3], to: [J3_E, J1_W]}
    - {class: motorcycle, rate: 80, origins: fringe, destinations: fringe}
    - {class: delivery, rate: 60, origins: fringe, destinations: fringe}
ego: auto
