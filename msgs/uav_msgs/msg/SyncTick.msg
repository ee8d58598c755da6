# The graph's clock as the lock-step peers step on it: each /clock tick, sealed (uav_interfaces/seals.py), in
# every namespace where peers acknowledge. /clock itself is for use_sim_time and the tools.
builtin_interfaces/Time clock   # sim time of the tick
uint64 sequence                 # counts this flight's ticks on the topic from 1 (a re-announcement is a new one)
string vehicle_id               # the vehicle whose key seals it (a node serving a fleet: its first vehicle)
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
