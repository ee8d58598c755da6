# Fleet: two vehicles whose routes cross at the same time. Both take off 45 m from a crossroads of
# 20 m wide streets and fly straight through it at 1 m/s: without the cloud they meet in the middle.
# uav1 has the right of way (the fleet's order), so uav2 yields.
name: fleet_crossing
description: two vehicles cross one intersection at the same time, west-east and south-north.
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-10, 110], y: [-10, 110]}
  buildings:
    - {name: sw, x: [0, 40], y: [0, 40], height: 40}
    - {name: se, x: [60, 100], y: [0, 40], height: 30}
    - {name: nw, x: [0, 40], y: [60, 100], height: 45}
    - {name: ne, x: [60, 100], y: [60, 100], height: 35}
landing_spots:
  - {name: south_west_lot, xy: [-5, -5]}
  - {name: north_east_lot, xy: [105, 105]}
wind: {nominal: [0.3, 0.2, 0.0], turbulence: 1.0}
timeout: 400
vehicles:
  - name: uav1
    seed: 11
    start: {xy: [5, 50], yaw_deg: 0}
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[95, 50]]}
  - name: uav2
    seed: 12
    start: {xy: [50, 5], yaw_deg: 90}
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[50, 95]]}
