# Parameters of every node of the graph, passed first by every runner (run_mission.py, rerun, replay,
# record): the nodes' ROS clocks follow /clock, which the simulator (or the replay) publishes.
/**:
  ros__parameters:
    use_sim_time: true
