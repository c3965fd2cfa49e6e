# Highway on-ramp merge: a three-lane motorway (120 km/h) gains a 250 m acceleration lane
# from a one-lane ramp that climbs 6 m to the motorway. The ego comes up the ramp and merges.
name: highway_merge
description: Motorway on-ramp merge with an acceleration lane; the ego merges from a climbing ramp
seed: 17
warmup: 60
duration: 20
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: ../assets/networks/highway_merge.nod.xml
  edges: ../assets/networks/highway_merge.edg.xml
  connections: ../assets/networks/highway_merge.con.xml
  sidewalks: false
  crossings: false
  traffic_lights: false
demand:
  flows:
    - {class: car, rate: 2600, from: [main_in], to: [main_out]}
    - {class: truck, rate: 350, from: [main_in], to: [main_out]}
    - {class: bus, rate: 30, from: [main_in], to: [main_out]}
    - {class: car, rate: 600, from: [ramp], to: [main_out]}
    - {class: motorcycle, rate: 60, from: [main_in], to: [main_out]}
ego:
  route: [ramp, main_out]
  class: car
  depart: 48            # [s] about 300 m up the ramp when recording starts; merges mid-recording
