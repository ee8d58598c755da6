# A mission plan: the control points of the cubic B-spline that the vehicle flies at cruise speed.
uint8 REASON_INITIAL=0          # the scenario's own plan
uint8 REASON_COLLISION_RISK=1   # Differential Evolution replan (paper 5.4.1, 6.1)
uint8 REASON_BATTERY_RISK=2     # PRM + B-spline to a landing spot (paper 5.4.2, 6.2)
uint8 REASON_FAILSAFE=3         # onboard failsafe
uint8 REASON_ROUTE=4            # another way to the goal or back to the route (the risk budget's route search)

std_msgs/Header header          # stamp: issue time (sim time); frame_id: `map`
uint64 plan_id                  # strictly increasing per issuer; 0 is the scenario plan
uint8 reason                    # one of REASON_*
string planner                  # e.g. "scenario", "de", "prm", "route"
builtin_interfaces/Time start_time   # sim time at which waypoint arrival_time 0 applies
Waypoint[] waypoints             # control points, ENU `map` [m]
float64 cruise_speed            # speed along the B-spline [m/s]
bool ends_with_landing          # true: descend and land after the last waypoint
string issuer                   # identity of the signer
string vehicle_id               # the vehicle the plan is for (its namespace without the slash, e.g. uav1)
uint8[] flight_nonce            # the 16 random bytes the vehicle drew for this flight (on its signed active plan)
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_graph/plan_auth.py)
