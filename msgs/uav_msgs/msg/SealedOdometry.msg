# The estimator's pose and twist as the vehicle flies on them and the cloud assesses them: the fields of
# nav_msgs/Odometry (which tools read on estimate/odometry, and the transforms on /tf), sealed.
std_msgs/Header header          # stamp: sim time of the estimate; frame_id: map
string child_frame_id           # base_link (REP-105)
geometry_msgs/PoseWithCovariance pose    # in map
geometry_msgs/TwistWithCovariance twist  # in base_link
uint64 sequence                 # counts this flight's messages on the topic from 1: a replay is not newer
string vehicle_id               # the vehicle it is about
uint8[] flight_nonce            # this flight's nonce, as on the vehicle's signed active plan
uint8[] signature               # HMAC-SHA256 with the vehicle's key over every other field (uav_interfaces/seals.py)
