# Paper Fig. 13-14: a worn pack that cannot finish the route; a landing spot is still in reach.
name: low_battery
description: 340 m route around six blocks with a pack at 14 % charge and 90 % of its capacity.
seed: 3
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-20, 170], y: [-20, 120]}
  buildings:
    - {name: b0, x: [10, 40], y: [10, 40], height: 40}
    - {name: b1, x: [56, 86], y: [10, 40], height: 30}
    - {name: b2, x: [10, 40], y: [56, 86], height: 50}
    - {name: b3, x: [56, 86], y: [56, 86], height: 35}
    - {name: b4, x: [102, 132], y: [10, 40], height: 25}
    - {name: b5, x: [102, 132], y: [56, 86], height: 45}
landing_spots:
  - {name: west_plaza, xy: [0, 0]}
  - {name: mid_street, xy: [94, 0]}
  - {name: east_lot, xy: [160, 110]}
  - {name: north_park, xy: [48, 110]}
start: {xy: [0, 48], yaw_deg: 0}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[148, 48], [148, 96], [0, 96]]
wind: {nominal: [-0.5, 0.0, 0.0], turbulence: 2.0}
battery: {initial_soc: 0.14}
degradation:
  battery: {capacity: 0.9, r0: 1.3}
timeout: 900
