# Battery SPKF output (paper 5.1.3, eq 7-9).
std_msgs/Header header
float64 soc                     # state of charge, [0, 1]
float64 soc_variance            # [1]
float64 diffusion_current       # i_d of eq 8 [A]
float64 diffusion_current_variance  # [A^2]
float64 voltage                 # filtered terminal voltage [V]
float64 current                 # measured pack current, positive when discharging [A]
float64 onboard_soc             # the autopilot's own charge, on which its failsafe acts (from sensor_msgs/BatteryState percentage), nan unknown
