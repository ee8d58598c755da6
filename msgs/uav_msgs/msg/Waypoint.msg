# One 4-D waypoint of a MissionPlan (paper 5: c_i = x_i, y_i at a set altitude, plus arrival time).
geometry_msgs/Point position   # ENU position in frame `map` [m]
float64 arrival_time           # planned arrival, seconds after the plan's start_time [s]
