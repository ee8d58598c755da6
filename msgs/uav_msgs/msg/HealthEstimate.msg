# Degradation parameters with their uncertainty (paper 4.5).
std_msgs/Header header
float64[] motor_resistance      # per motor R_eq [ohm]
float64[] motor_resistance_std  # [ohm]
float64[] motor_friction        # per motor viscous D_f [N m s/rad]
float64[] motor_friction_std    # [N m s/rad]
bool[] motor_fault              # per motor: resistance departs from nominal with confidence
float64 battery_capacity        # Q [A s]
float64 battery_capacity_std    # [A s]
float64 battery_r0              # R0 [ohm]
float64 battery_r0_std          # [ohm]
float64 battery_r0_rate         # the rate R0 rises at [ohm/s]: a cell going bad in the air
float64 battery_r0_rate_std     # [ohm/s]
uint64 sequence                 # counts this flight's messages on the topic from 1: a replay is not newer
string vehicle_id               # the vehicle it is about
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
