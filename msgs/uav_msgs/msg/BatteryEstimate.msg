# Battery SPKF output (paper 5.1.3, eq 7-9).
std_msgs/Header header
float64 soc                     # state of charge, [0, 1]
float64 soc_variance            # [1]
float64 diffusion_current       # i_d of eq 8 [A]
float64 diffusion_current_variance  # [A^2]
float64 voltage                 # filtered terminal voltage [V]
float64 current                 # measured pack current, positive when discharging [A]
float64 onboard_soc             # the autopilot's own charge, on which its failsafe acts (from sensor_msgs/BatteryState percentage), nan unknown
uint64 sequence                 # counts this flight's messages on the topic from 1: a replay is not newer
string vehicle_id               # the vehicle it is about
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
