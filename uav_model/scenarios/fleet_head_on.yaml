# Fleet: two vehicles head-on in one street. Each takes off at the other's goal and flies the 20 m wide
# street's centre line at 1 m/s: without the cloud they meet at x = 70. uav2 yields to uav1.
name: fleet_head_on
description: two vehicles fly towards each other along one street.
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-10, 150], y: [-10, 110]}
  buildings:
    - {name: south_row, x: [0, 140], y: [0, 40], height: 40}
    - {name: north_row, x: [0, 140], y: [60, 100], height: 35}
landing_spots:
  - {name: west_lot, xy: [-5, 105]}
  - {name: east_lot, xy: [145, -5]}
wind: {nominal: [0.4, 0.0, 0.0], turbulence: 1.0}
timeout: 400
vehicles:
  - name: uav1
    seed: 21
    start: {xy: [5, 50], yaw_deg: 0}
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[135, 50]]}
  - name: uav2
    seed: 22
    start: {xy: [135, 50], yaw_deg: 180}
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[5, 50]]}
