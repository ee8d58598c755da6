# Events of the mission as the vehicle sees them.
uint8 TAKEOFF=0
uint8 WAYPOINT_REACHED=1
uint8 PLAN_ACCEPTED=2
uint8 PLAN_REJECTED=3
uint8 LANDED=4
uint8 COLLIDED=5
uint8 CRASHED=6
uint8 TIMEOUT=7
uint8 FAULT_INJECTED=8
uint8 FAILSAFE=9                # the onboard battery failsafe reached a tier (detail: which and what it does)
uint8 HELD_ON_PAD=10            # the cloud refused the flight before take-off (detail: why)
uint8 RECONFIGURED=11           # the allocation took the estimator's motor fault report (detail: which motors)

std_msgs/Header header          # stamp: sim time of the event
uint8 event                     # one of the constants above
uint64 plan_id                  # plan active (or rejected) at the event
int32 waypoint_index            # waypoint reached, -1 if not applicable
string detail                   # human-readable reason or description
uint64 sequence                 # counts this flight's status messages from 1: a replay is not newer
string vehicle_id               # the vehicle whose simulator reports it
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
