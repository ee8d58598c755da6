# The route search's case: the direct street has a narrow pass, a wide street runs parallel one block east.
# The DE cannot leave the street; the roadmap finds the other one. The blocks reach the map's bounds east and west.
name: two_streets
description: a 6 m street whose west face of b_jut leaves a 1.6 m pass, beside a 16 m street one block east; a healthy vehicle
seed: 5
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [5, 104], y: [-20, 140]}
  buildings:
    - {name: b_west, x: [5, 40], y: [10, 110], height: 40}
    - {name: b_jut, x: [44.6, 46], y: [55, 65], height: 40}
    - {name: b_mid, x: [46, 66], y: [10, 110], height: 40}
    - {name: b_east, x: [82, 104], y: [10, 110], height: 40}
landing_spots:
  - {name: south_lot, xy: [15, -10]}
  - {name: north_park, xy: [90, 125]}
start: {xy: [43, -10], yaw_deg: 90}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[43, 0], [43, 120]]
wind: {nominal: [0.5, 0.0, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
timeout: 600
