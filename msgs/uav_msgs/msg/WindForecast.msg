# Weather service forecast (paper 4.1 eq 4, 5.2): nominal wind plus Dryden turbulence intensity.
std_msgs/Header header          # frame_id: `map`
geometry_msgs/Vector3 nominal   # nominal wind velocity v_w,nom, ENU [m/s]
float64 w20                     # MIL-F-8785C wind speed at 20 ft setting the turbulence intensity [m/s]
float64 reference_airspeed      # airspeed V of the Dryden filters [m/s]
