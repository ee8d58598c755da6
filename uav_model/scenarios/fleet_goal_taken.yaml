# Fleet: a goal taken by a vehicle at rest. uav1 flies 45 m east to the crossroads and lands there; uav2,
# at half the speed, flies 45 m north to the same point and arrives when uav1 is parked on it. Without
# the cloud uav2 lands on uav1; with it, uav2 sees uav1 at rest on its goal and lands at a spot instead.
name: fleet_goal_taken
description: two vehicles to one goal; the first lands on it and stays, the second must land elsewhere.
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
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[50, 50]]}
  - name: uav2
    seed: 12
    start: {xy: [50, 5], yaw_deg: 90}
    mission: {altitude: 10, cruise_speed: 0.5, waypoints: [[50, 50]]}
