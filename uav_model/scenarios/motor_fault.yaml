# Paper Fig. 8-12: the coil resistance of motor 2 rises shortly after take-off; later the route passes
# 1.3 m from b2, tighter than the paper's 2 m: flying on a 3 m GPS the predicted risk there is about
# 0.35 even before the fault, and the degraded vehicle, drifting a further 1-2 m east, collides with b2
# at 73 s unless the cloud replans.
name: motor_fault
description: motor 2 winding resistance triples at 25 s; the north leg passes 1.3 m from block b2.
seed: 2
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-20, 120], y: [-10, 110]}
  buildings:
    - {name: b0, x: [10, 40], y: [10, 40], height: 40}
    - {name: b1, x: [10, 40], y: [48, 78], height: 45}
    - {name: b2, x: [57.3, 94], y: [48, 78], height: 35}
    - {name: b3, x: [48, 78], y: [0, 40], height: 30}
landing_spots:
  - {name: south_lot, xy: [0, 0]}
  - {name: north_park, xy: [60, 100]}
start: {xy: [0, 44], yaw_deg: 0}
mission:
  altitude: 10
  cruise_speed: 1.0
  waypoints: [[44, 44], [56, 44], [56, 100]]
wind: {nominal: [0.0, 1.0, 0.0], turbulence: 2.0}
battery: {initial_soc: 1.0}
faults:
  - {time: 25.0, component: motor, motor: 2, parameter: resistance, factor: 3.0, kind: step}
timeout: 600
