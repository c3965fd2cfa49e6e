# The unseen scenario of the motion-aware models' experiment (docs/RESULTS.md
# "Motion-aware models"): a layout no training scenario has (a spider web of 7 arms and
# 3 rings, 2 lanes, signalised, unsignalised ring junctions), written as a new user would
# write one from docs/SCENARIOS.md. Never used for training or model choice.
name: spider_town
description: Spider-web town (7 arms, 3 rings, 2 lanes), mixed traffic, cyclists and pedestrians
seed: 21
warmup: 50
duration: 20
sensor: waymo-top
grid: default
network:
  type: spider
  spider: {arms: 7, circles: 3, radius: 60}
  lanes: 2
  speed: 13.89
  sidewalks: true
  crossings: true
  traffic_lights: true
demand:
  flows:
    - {class: car, rate: 2400}
    - {class: delivery, rate: 120}
    - {class: truck, rate: 120}
    - {class: bicycle, rate: 240}
    - {class: pedestrian, rate: 1800}
ego: auto
