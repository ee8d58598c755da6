# Parameters of the uav_sim node, with their defaults. Written by `python3 -m uav_setup.node_config`
# from the node's config dataclasses (do not edit: copy it, change the copy, pass it with
# run_mission.py --params-file). Every parameter is read-only once the node runs.
/**/uav_sim:
  ros__parameters:
    # -- SimNodeConfig (uav_sim_node.node)
    # the scenario: a shipped name or a file
    scenario: nominal
    # seed of the world's noise; below 0: the scenario's own (range -1 .. 2147483647)
    seed: -1
    # vehicle parameter file; empty: the shipped Tarot T18 (uav_model/airframes/tarot_t18.yaml)
    vehicle_params: ''
    # nodes whose sync acks hold the clock back (lock-step); none: the clock runs free
    # lockstep_peers: []
    # sim time the clock may run ahead of a peer, and the latency of its outputs (a plan takes over this long after its stamp) ([s]; range 0.001 .. 10)
    lockstep_window: 0.05
    # each peer's own window, in the order of lockstep_peers; empty: lockstep_window for every peer ([s])
    # lockstep_windows: []
    # sim seconds per wall second; 0: as fast as the peers allow (range 0 .. 1000)
    realtime_factor: 0.0
    # the vehicle's plan key; empty: ~/.config/uav_risk/keys/<vehicle>.key (UAV_KEY_DIR)
    plan_key_file: ''
    # a plan stamped longer ago than this is stale and refused ([s]; range 0.1 .. 3600)
    plan_max_age: 10.0
    # what the flight controller's position loops close on (one of estimate, truth)
    navigation_source: estimate
    # wait on the pad, at most this long after arming, for the cloud's check before take-off (mission/clearance, or a safer plan); 0: no check, take off after arming ([s]; range 0 .. 600)
    clearance_timeout: 0.0
    # plan rejections reported one by one per second of sim time (burst: twice as many) ([1/s]; range 0 .. 1000)
    plan_report_rate: 10.0
