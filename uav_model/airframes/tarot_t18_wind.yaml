# The Tarot T18 of tarot_t18.yaml with a position loop that holds its route in wind (docs/vehicle.md,
# "Holding a route in wind"): an integral with the authority to carry the wind's drag, and the tilt limit
# the thrust margin gives (44.5 degrees) under PX4's 45-degree cap. The paper's experiments are flown with
# tarot_t18.yaml: with this loop motor_fault's weakened motor no longer drifts the vehicle (the wind sweep's page).
base: tarot_t18.yaml
control:
  # position poles at -1, -1 and -0.5 1/s: the integral takes up a steady wind's drag in a few seconds
  position_kp: 2.0                # [1/s^2]
  position_kd: 2.5                # [1/s]
  position_ki: 0.5                # [1/s^3]
  max_tilt_deg: 45.0              # cap of the roll/pitch reference saturation [deg] (PX4's MPC_TILTMAX_AIR)
  integrator_limit: [20.0, 20.0, 1.0, 0.3, 0.3, 0.3]  # x, y: 10 m/s^2 of authority at ki 0.5
  anti_windup: true               # the position integral is held while its demand is saturated
