# Paper Fig. 6-7: a flight through street canyons in nominal conditions; the risk stays low.
name: nominal
description: L-shaped route along 16 m wide streets between six blocks, light turbulence.
seed: 1
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-20, 150], y: [-20, 110]}
  buildings:
    - {name: b0, x: [10, 40], y: [10, 40], height: 40}
    - {name: b1, x: [56, 86], y: [10, 40], height: 30}
    - {name: b2, x: [10, 40], y: [56, 86], height: 50}
    - {name: b3, x: [56, 86], y: [56, 86], height: 35}
    - {name: b4, x: [102, 132], y: [10, 40], height: 25}
    - {name: b5, x: [102, 132], y: [56, 86], height: 45}
landing_spots:
  - {name: west_plaza, xy: [0, 0]}
  - {name: north_park, xy: [48, 100]}
  - {name: east_lot, xy: [140, 100]}
start: {xy: [0, 48], yaw_deg: 0}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[94, 48], [94, 0]]
wind: {nominal: [0.5, 0.3, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
timeout: 600
