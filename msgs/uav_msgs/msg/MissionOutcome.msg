# Final result of a flight, from ground truth (published once, transient local).
std_msgs/Header header
string outcome                  # completed | emergency_landed | crashed | timeout | not_flown
bool collided
float64 min_obstacle_distance   # smallest horizontal distance to a building [m]
float64 final_soc               # [0, 1]
float64 sim_time                # [s]
string landing_spot             # name of the spot landed on, empty if none
float64 route_progress          # share of the mission route's length flown, [0, 1] (uav_model/route_progress.py)
string[] vehicles               # in a fleet: every other vehicle, in the fleet's order (empty: flown alone)
float64[] vehicle_separation    # the closest this vehicle's hull came to each of them [m] (< 0: they touched)
string vehicle_id               # the vehicle whose simulator reports it
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
