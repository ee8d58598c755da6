# The check before take-off: the goal lies at the end of a 3 m slot closed to the north, so every way to it
# passes 1.5 m from a wall. No route keeps a budget of 0.01: the cloud holds the vehicle on the pad.
name: dead_end
description: a goal at the end of a 3 m dead-end slot between two blocks; a healthy vehicle
seed: 4
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [0, 100], y: [-20, 110]}
  buildings:
    - {name: b_west, x: [20, 45], y: [10, 90], height: 40}
    - {name: b_east, x: [48, 80], y: [10, 90], height: 40}
    - {name: b_north, x: [20, 80], y: [90, 100], height: 40}
landing_spots:
  - {name: south_lot, xy: [10, -10]}
start: {xy: [46.5, -10], yaw_deg: 90}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[46.5, 0], [46.5, 80]]
wind: {nominal: [0.5, 0.0, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
timeout: 600
