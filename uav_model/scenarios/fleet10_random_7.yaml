name: fleet10_random_7
description: 10 vehicles on random routes in a generated city of 23 buildings
map:
  origin:
    lat: 36.1447
    lon: -86.8027
    alt: 180.0
  bounds:
    x:
    - -20.0
    - 287.49
    y:
    - -20.0
    - 287.49
  buildings:
  - name: b0_0
    x:
    - 17.83
    - 51.16
    y:
    - 19.13
    - 51.75
    height: 52.8
  - name: b0_1
    x:
    - 18.32
    - 51.15
    y:
    - 69.7
    - 103.01
    height: 37.8
  - name: b0_2
    x:
    - 18.49
    - 49.77
    y:
    - 122.49
    - 154.03
    height: 59.6
  - name: b0_3
    x:
    - 17.7
    - 50.53
    y:
    - 172.75
    - 206.97
    height: 40.6
  - name: b0_4
    x:
    - 19.22
    - 50.5
    y:
    - 225.45
    - 257.8
    height: 29.9
  - name: b1_1
    x:
    - 70.53
    - 103.12
    y:
    - 69.88
    - 103.51
    height: 53.2
  - name: b1_2
    x:
    - 69.68
    - 101.76
    y:
    - 121.92
    - 153.58
    height: 45.6
  - name: b1_3
    x:
    - 69.33
    - 102.44
    y:
    - 173.68
    - 205.3
    height: 34.5
  - name: b1_4
    x:
    - 69.26
    - 102.74
    y:
    - 225.07
    - 258.5
    height: 52.7
  - name: b2_0
    x:
    - 122.86
    - 154.1
    y:
    - 18.59
    - 50.48
    height: 47.1
  - name: b2_1
    x:
    - 121.78
    - 154.8
    y:
    - 69.95
    - 103.33
    height: 58.7
  - name: b2_2
    x:
    - 122.25
    - 154.68
    y:
    - 122.65
    - 153.95
    height: 25.3
  - name: b2_3
    x:
    - 122.79
    - 153.47
    y:
    - 173.8
    - 206.75
    height: 27.7
  - name: b2_4
    x:
    - 122.01
    - 154.92
    y:
    - 226.19
    - 257.52
    height: 42.8
  - name: b3_0
    x:
    - 173.48
    - 206.56
    y:
    - 17.46
    - 50.01
    height: 38.7
  - name: b3_1
    x:
    - 173.31
    - 205.54
    y:
    - 69.19
    - 102.78
    height: 21.2
  - name: b3_3
    x:
    - 173.98
    - 206.18
    y:
    - 173.71
    - 205.29
    height: 33.8
  - name: b3_4
    x:
    - 174.03
    - 206.33
    y:
    - 225.46
    - 257.27
    height: 56.4
  - name: b4_0
    x:
    - 226.29
    - 258.79
    y:
    - 18.89
    - 50.14
    height: 25.5
  - name: b4_1
    x:
    - 226.05
    - 258.77
    y:
    - 70.4
    - 101.93
    height: 40.5
  - name: b4_2
    x:
    - 224.87
    - 258.4
    y:
    - 121.63
    - 154.92
    height: 33.8
  - name: b4_3
    x:
    - 225.57
    - 258.12
    y:
    - 173.21
    - 205.13
    height: 37.8
  - name: b4_4
    x:
    - 225.45
    - 257.76
    y:
    - 226.22
    - 257.31
    height: 43.2
landing_spots:
- name: plaza_1_0
  xy:
  - 86.33
  - 34.57
- name: plaza_3_2
  xy:
  - 189.85
  - 138.09
wind:
  nominal:
  - -0.5
  - -0.62
  - 0.0
  turbulence: 1.7
timeout: 741.0
vehicles:
- name: uav1
  seed: 700
  start:
    xy:
    - 8.69
    - 112.21
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 8.69
      - 60.45
    - - 267.49
      - 60.45
  faults:
  - time: 197.5
    component: motor
    motor: 8
    parameter: resistance
    factor: 2.46
    kind: step
- name: uav2
  seed: 701
  start:
    xy:
    - 163.97
    - 112.21
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 163.97
      - 215.73
- name: uav3
  seed: 702
  start:
    xy:
    - 112.21
    - 112.21
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 267.49
      - 112.21
    - - 267.49
      - 8.69
- name: uav4
  seed: 703
  start:
    xy:
    - 60.45
    - 60.45
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 60.45
      - 112.21
- name: uav5
  seed: 704
  start:
    xy:
    - 60.45
    - 8.69
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 60.45
      - 215.73
    - - 112.21
      - 215.73
  faults:
  - time: 26.0
    component: motor
    motor: 6
    parameter: resistance
    factor: 3.03
    kind: step
- name: uav6
  seed: 705
  start:
    xy:
    - 112.21
    - 8.69
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 112.21
      - 60.45
    - - 163.97
      - 60.45
- name: uav7
  seed: 706
  start:
    xy:
    - 215.73
    - 267.49
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 215.73
      - 8.69
- name: uav8
  seed: 707
  start:
    xy:
    - 8.69
    - 60.45
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 8.69
      - 267.49
    - - 112.21
      - 267.49
- name: uav9
  seed: 708
  start:
    xy:
    - 215.73
    - 163.97
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 60.45
      - 163.97
- name: uav10
  seed: 709
  start:
    xy:
    - 8.69
    - 215.73
    yaw_deg: 0.0
  mission:
    altitude: 10.0
    cruise_speed: 1.0
    waypoints:
    - - 112.21
      - 215.73
    - - 112.21
      - 163.97
  faults:
  - time: 13.1
    component: motor
    motor: 4
    parameter: resistance
    factor: 2.01
    kind: step
