# Tarot T18 octocopter: public figures of the authors' earlier testbed (docs/design.md).
# SI units throughout; body frame base_link is FLU (x forward, y left, z up), world frame map is ENU.
# The hover operating point and endurance that follow from these numbers are checked in
# uav_sim_node/README.md ("Hover check") and by tests/uav_sim_node/test_physics.py.
frame:
  mass: 10.66                     # [kg]
  inertia: [0.2506, 0.2506, 0.4538]  # diagonal [kg m^2]
  arm_length: 0.635               # motor distance from the centre [m]
  radius: 0.9                     # arm + propeller: collision radius of the vehicle [m]
  drag_coefficient: 1.0           # C_D of eq 3
  drag_area: [0.508, 0.508, 1.6129]  # reference areas facing body x, y, z motion [m^2] (yz, xz, xy planes)
  air_density: 1.225              # [kg/m^3]
  gravity: 9.81                   # [m/s^2]

# Fig. 1: motor i sits at angle angle_deg[i] from body x, counter-clockwise seen from above;
# spin +1 turns counter-clockwise seen from above (its reaction torque on the body is -z).
motors:
  count: 8
  angle_deg: [0, 45, 90, 135, 180, 225, 270, 315]
  spin: [1, -1, 1, -1, 1, -1, 1, -1]
  resistance: 0.27                # R_eq of eq 6 [ohm]
  back_emf: 0.0265                # K_e [V s/rad] (= torque constant [N m/A])
  inertia: 5.0e-5                 # J_m of eq 5 [kg m^2]
  viscous_friction: 2.0e-5        # D_f [N m s/rad]; not published, assumed (3 % of hover load)
  static_friction: 0.01           # T_f [N m]; not published, assumed
  thrust_coefficient: 9.8419e-5   # c_T of eq 2 [N/(rad/s)^2]
  load_torque_rpm: [2.138e-8, -1.279e-5]  # T_load = a rpm^2 + b rpm [N m]: eq 2's c_Q w^2 from static tests
  current_limit: 38.0             # [A]

# 6S Li-Po pack, equivalent circuit of eq 7-9.
battery:
  cells: 6
  capacity_ah: 22.0               # Q [A h]
  nominal_voltage: 22.2           # [V]
  cutoff_voltage: 17.01           # end of discharge [V]
  r0: 0.015                       # internal resistance [ohm]; 2.5 mOhm per cell, typical of 22 Ah packs
  rd: 0.010                       # diffusion resistance R_d [ohm]
  cd: 3000.0                      # diffusion capacitance C_d [F] (time constant 30 s)
  # A cell going bad in the air raises r0 for a while, and nobody onboard knows for how long. The estimator
  # lets a rise it sees decay at this time constant, and the cloud's samples fly it on for an exponential
  # time of this mean (docs/prediction.md, "A pack failing in flight").
  r0_rise_time: 30.0              # [s]
  # Cell open-circuit voltage against SoC (Fig. 4 shape): the resting-voltage curve of a Li-Po cell as
  # published in hobby-industry charts (4.20 V full, 3.7 V plateau near 15 %), extended from 3.45 V at
  # 5 % to 3.0 V at 0 %. The model fits ocv_degree's least-squares polynomial to these points.
  ocv_soc:     [0.00, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00]
  ocv_voltage: [3.00, 3.45, 3.68, 3.70, 3.73, 3.75, 3.77, 3.79, 3.80, 3.82, 3.84, 3.85, 3.87, 3.91, 3.95, 3.98, 4.02, 4.08, 4.11, 4.15, 4.20]
  ocv_degree: 9

# Cascaded control of Fig. 2, the paper's tuning: its weak position integral leaves a steady wind, or a weak
# motor, a standing offset (tarot_t18_wind.yaml holds the route; docs/vehicle.md). The thrust margin would
# allow 44.5 degrees of tilt; max_tilt_deg caps it at 15. The paper's vehicle does not reconfigure on its
# own fault report: with it, motor_fault flies its tight pass as a healthy vehicle does, at a risk the
# paper's tau_fail accepts (docs/vehicle.md, "Reconfiguring on a fault report").
control:
  position_kp: 1.2                # [1/s^2]
  position_kd: 2.0                # [1/s]
  position_ki: 0.05               # [1/s^3]
  altitude_kp: 4.0
  altitude_kd: 4.0
  altitude_ki: 1.0
  max_tilt_deg: 15.0              # cap of the roll/pitch reference saturation [deg]
  tilt_thrust_share: 0.8          # at the tilt limit the collective takes this share of the thrust at cut-off voltage
  max_climb_accel: 3.0            # |a_z| reference limit [m/s^2]
  attitude_kp: [64.0, 64.0, 16.0] # roll, pitch, yaw [1/s^2]
  attitude_kd: [14.4, 14.4, 8.0]  # [1/s]
  attitude_ki: [8.0, 8.0, 2.0]    # [1/s^3]
  integrator_limit: [2.0, 2.0, 1.0, 0.3, 0.3, 0.3]  # |integral| of x, y, z [m s], roll, pitch, yaw [rad s]
  anti_windup: false              # true: the position integral is held while its demand is saturated
  fault_reconfiguration: false    # true: a motor the onboard estimator reports faulty has the allocation take its estimate
  navigation_delay: 0.1           # the position and velocity loops fly on the onboard estimate this old [s]

# Reference trajectory: cubic B-spline through the plan at cruise speed.
trajectory:
  accel: 0.5                      # along-track acceleration of the speed profile [m/s^2]
  climb_speed: 1.0                # take-off and landing vertical speed [m/s]
  corner_radius: 2.0              # control points placed this far either side of each waypoint [m]
  sample_time: 0.05               # reference table step [s]
  arming_delay: 2.0               # on the pad, motors off, before the first plan starts [s]

# Sensors (paper 7: GPS 1 Hz 3 m / 0.1 m/s, IMU 100 Hz); consumer MEMS figures for the IMU.
sensors:
  imu_rate: 100.0                 # [Hz]
  accel_noise: 0.03               # white noise per sample [m/s^2]
  accel_bias: 0.03                # constant bias, std of its draw [m/s^2]
  gyro_noise: 0.003               # [rad/s]
  gyro_bias: 0.002                # [rad/s]
  mag_rate: 50.0                  # [Hz]
  mag_noise: 3.0e-7               # [T]
  mag_field: [0.0, 2.3e-5, -4.1e-5]  # Earth field in ENU (mid-latitude, north and down) [T]
  gps_rate: 1.0                   # [Hz]
  gps_position_noise: 3.0         # per axis [m]
  gps_velocity_noise: 0.1         # per axis [m/s]
  battery_rate: 10.0              # [Hz]
  battery_voltage_noise: 0.02     # [V]
  battery_current_noise: 0.1      # [A]
  esc_rate: 20.0                  # [Hz]
  esc_current_noise: 0.1          # [A]
  esc_speed_noise: 1.0            # [rad/s]

# Onboard battery failsafe (uav_model/failsafe.py): the last resort below the cloud's soc_floor (0.1),
# on the autopilot's own coulomb-counted charge; each tier is taken once.
failsafe:
  warn_soc: 0.10                  # report
  return_soc: 0.07                # fly to the nearest landing spot and land
  land_soc: 0.04                  # land in place (beside the building below, if any)
  return_speed: 2.0               # the return's cruise speed, if faster than the plan's [m/s]
  transit_margin: 5.0             # the return line crosses this high above the buildings it passes [m]
  clearance: 3.0                  # buildings closer than this to the return line are climbed over [m]

simulation:
  step: 0.005                     # physics and control step [s]
