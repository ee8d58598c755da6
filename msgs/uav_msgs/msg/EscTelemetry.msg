# Per-motor ESC telemetry (motor order and spin as in the vehicle parameters, paper Fig. 1).
std_msgs/Header header          # frame_id: `base_link`
float64[] voltage_command       # averaged motor voltage v_DC (eq 6) [V]
float64[] current               # motor phase current i_c (eq 6) [A]
float64[] speed                 # rotor angular speed omega (eq 5) [rad/s]
