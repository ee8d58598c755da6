# The cloud's answer to the check before take-off (under a risk budget): the vehicle waits on the pad for it.
# A safer route is answered with a plan on `plan` instead; this clears the plan assessed, or holds the vehicle.
std_msgs/Header header          # stamp: sim time of the answer; frame_id: `map`
uint64 plan_id                  # the plan assessed on the pad
bool cleared                    # true: take off on it; false: stay on the pad (the flight is not flown)
float64 f_mfail                 # eq 16: the risk it was judged at, [0, 1]
string reason                   # why it is held (the risk, the budget and the best plan found), empty if cleared
string vehicle_id               # the vehicle it is for
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/plan_auth.py)
