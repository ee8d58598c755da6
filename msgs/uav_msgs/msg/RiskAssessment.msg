# Mission-failure assessment of the active plan (paper 5.3, eq 16-24, 28).
uint8 DECISION_CONTINUE=0
uint8 DECISION_REPLAN_COLLISION=1
uint8 DECISION_REPLAN_BATTERY=2

std_msgs/Header header          # stamp: sim time of the estimate the prediction started from
uint64 plan_id                  # plan that was assessed
uint32 samples                  # Monte Carlo sample count M
float64 f_mfail                 # eq 16: max(fc_max, frul_max), [0, 1]
float64 fc_max                  # eq 20: maximum collision probability, [0, 1]
float64 fc_max_time             # sim time of fc_max [s]
int32 fc_max_building           # index of the building where fc_max occurs, -1 if none
float64 frul_max                # eq 24: maximum p(RUL_n < t_end), [0, 1]
float64 t_avail                 # eq 28: time before the risky segment, net of link latency [s]
float64[] profile_time          # per prediction step: sim time [s]
float64[] profile_fc            # per step: max over buildings of f (eq 19), [0, 1]
float64[] profile_frul          # per step: F_rul (eq 24), [0, 1]
uint8 decision                  # one of DECISION_*
float64 compute_time            # wall time the assessment took [s]
# How most samples end, the onboard battery failsafe included (cloud_planner_node.prediction.PredictedEnd).
string end_outcome              # uav_model.flight_rules.Outcome name: LANDED, COLLIDED, POWER_LOST, HORIZON, ...
float64 end_outcome_share       # share of the samples that end so, [0, 1]
uint8 end_failsafe_tier         # the onboard failsafe tier most samples reach: 0 none, 1 warn, 2 return, 3 land
string end_landing_spot         # the landing spot most samples land on, "" none
float64 end_landing_share       # share of the samples landed on it, [0, 1]
float64 end_time                # median sim time of the samples' ends [s]
float64 end_soc                 # median state of charge at the samples' ends, [0, 1]
uint64 sequence                 # counts this flight's messages on the topic from 1: a replay is not newer
string vehicle_id               # the vehicle it is about
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
