# Fleet: a vehicle overtaking a slower one after a motor fault. uav1 flies ahead at 0.5 m/s; motor 2's
# winding resistance triples at 20 s and it drifts off the centre line. uav2 follows at 1 m/s on the same
# line and catches up near x = 75 after about 70 s; it gives way (the fleet's order) and passes aside.
name: fleet_overtaking
description: a fast vehicle catches up with a slow one whose motor 2 degrades at 20 s, in one street.
map:
  origin: {lat: 36.1447, lon: -86.8027, alt: 180.0}
  bounds: {x: [-10, 170], y: [-10, 110]}
  buildings:
    - {name: south_row, x: [0, 160], y: [0, 40], height: 40}
    - {name: north_row, x: [0, 160], y: [60, 100], height: 35}
landing_spots:
  - {name: west_lot, xy: [-5, 105]}
  - {name: east_lot, xy: [165, -5]}
wind: {nominal: [0.3, 0.3, 0.0], turbulence: 1.0}
timeout: 600
vehicles:
  - name: uav1
    seed: 31
    start: {xy: [40, 50], yaw_deg: 0}
    mission: {altitude: 10, cruise_speed: 0.5, waypoints: [[150, 50]]}
    faults:
      - {time: 20.0, component: motor, motor: 2, parameter: resistance, factor: 3.0, kind: step}
  - name: uav2
    seed: 32
    start: {xy: [5, 50], yaw_deg: 0}
    mission: {altitude: 10, cruise_speed: 1.0, waypoints: [[155, 50]]}
