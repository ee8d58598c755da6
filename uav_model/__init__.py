"""The model layer, free of ROS: the vehicle, its controller and references, wind, the city, geodesy, scenarios,
plans, readings and the flight rules that the simulator and the cloud share."""
