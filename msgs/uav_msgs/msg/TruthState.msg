# Ground truth of the vehicle's hidden state; for evaluation, plots and tests only.
std_msgs/Header header
float64 soc                     # [0, 1]
float64 diffusion_current       # [A]
float64 battery_capacity        # Q [A s]
float64 battery_r0              # [ohm]
float64[] motor_resistance      # [ohm]
float64[] motor_friction        # D_f [N m s/rad]
float64[] motor_static_friction # T_f [N m]
geometry_msgs/Vector3 wind      # total wind (nominal + turbulence), ENU [m/s]
float64 charge_drawn            # integral of pack current [A s]
