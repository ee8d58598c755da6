# A cell going bad in the air (the battery fault study, uav_studies/battery_fault_study.py): alone the vehicle
# completes its loop with 63 % left, so the cloud must not divert it.
name: bad_cell
description: A healthy vehicle on a 418 m loop through nominal's city; the pack holds 55 % of its rated
  capacity, charged full, and its internal resistance ramps to x4 between 60 s and 120 s.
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
  waypoints: [[94, 48], [94, 100], [48, 100], [48, 0], [-8, 0], [-8, 44]]
wind: {nominal: [0.5, 0.3, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
degradation:
  battery: {capacity: 0.55}
faults:
  - {time: 60.0, component: battery, parameter: r0, factor: 4.0, kind: ramp, duration: 60.0}
timeout: 900
