# Bus and truck traffic at a signalised intersection: a three-lane main road crossing a
# two-lane street, with buses, trucks and delivery vans among the cars.
name: bus_truck_intersection
description: Signalised intersection of a 3-lane main road and a 2-lane street with heavy bus and truck traffic
seed: 13
warmup: 50
duration: 20
sensor: waymo-top
grid: default
network:
  type: plain
  nodes: ../assets/networks/bus_truck_intersection.nod.xml
  edges: ../assets/networks/bus_truck_intersection.edg.xml
  sidewalks: true
  crossings: true
  traffic_lights: false   # the centre node is a traffic_light node in the plain file
demand:
  flows:
    - {class: car, rate: 900, origins: fringe, destinations: fringe}
    - {class: bus, rate: 200, from: [w_in, e_in], to: [e_out, w_out]}
    - {class: bus, rate: 80, origins: fringe, destinations: fringe}
    - {class: truck, rate: 320, origins: fringe, destinations: fringe}
    - {class: delivery, rate: 150, origins: fringe, destinations: fringe}
    - {class: pedestrian, rate: 300}
ego: auto
