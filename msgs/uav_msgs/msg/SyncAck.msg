# Lock-step barrier: a node reports the sim time up to which it has processed its inputs.
string node                     # fully qualified node name
builtin_interfaces/Time stamp   # sim time processed
builtin_interfaces/Time clock   # the last /clock tick the node has handled (>= stamp)
uint64 sequence                 # counts this node's acknowledgements from 1: a replay is not newer
string vehicle_id               # the vehicle whose key seals it (a node serving a fleet: its first vehicle)
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
