# The cloud once sent DE plans here that the vehicle had to refuse: the DE moved the waypoint at the
# street's mouth 3.6 m east, and its straight leg to the goal cut the corner of b_mid, which the smoothed curve
# the assessment flies clears. Every plan the cloud sends must pass the vehicle's route rules.
name: narrow_street
description: a 6 m street between two blocks, and a motor fault (x3.5 on motor 2) at 5 s, before its mouth; without the cloud it crashes at 26 s
seed: 3
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [0, 100], y: [-20, 130]}
  buildings:
    - {name: b_west, x: [20, 41], y: [10, 100], height: 40}
    - {name: b_mid, x: [47, 60], y: [10, 100], height: 40}
    - {name: b_east, x: [70, 90], y: [10, 100], height: 40}
landing_spots:
  - {name: south_lot, xy: [10, -10]}
  - {name: north_park, xy: [60, 120]}
start: {xy: [44, -10], yaw_deg: 90}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[44, 0], [44, 115]]
wind: {nominal: [1.0, 0.0, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
faults:
  - {time: 5.0, component: motor, motor: 2, parameter: resistance, factor: 3.5, kind: step}
timeout: 600
