# Parameters of the estimator node, with their defaults. Written by `python3 -m uav_setup.node_config`
# from the node's config dataclasses (do not edit: copy it, change the copy, pass it with
# run_mission.py --params-file). Every parameter is read-only once the node runs.
/**/estimator:
  ros__parameters:
    # -- EstimatorNodeConfig (estimator_node.node)
    # vehicle parameter file; empty: the shipped Tarot T18 (uav_model/airframes/tarot_t18.yaml)
    vehicle_params: ''
    # the vehicle's health record, read at start and written back at the end (JSON); empty: a new vehicle, nothing written
    health_record: ''
    # latitude, longitude [deg] and altitude [m] of the map origin (ENU 0, 0, 0)
    map_origin: [0.0, 0.0, 0.0]
    # x_min, x_max, y_min, y_max of the map [m]: a fix outside is refused; all 0: no bounds
    map_bounds: [0.0, 0.0, 0.0, 0.0]
    # the filters' latency: an estimate is published this long after its stamp ([s]; range 0 .. 1)
    processing_delay: 0.02
    # rate of the diagnostics report ([Hz]; range 0.01 .. 100)
    diagnostics_rate: 1.0
    # file the estimator checkpoints to and warm-starts from (JSON); empty: none
    checkpoint: ''
    # sim time between checkpoints ([s]; range 0.001 .. 3600)
    checkpoint_period: 0.1
    # prefix of this vehicle's frames but map (a fleet's vehicle: its name and a slash, 'uav2/')
    frame_prefix: ''
    # the vehicle's plan key; empty: ~/.config/uav_risk/keys/<vehicle>.key (UAV_KEY_DIR)
    plan_key_file: ''
    # -- EstimatorConfig (estimator_node.estimator)
    # rate of the navigation estimates ([Hz]; range 0.1 .. 1000)
    odometry_rate: 50.0
    # rate of the health estimates ([Hz]; range 0.01 .. 100)
    health_rate: 1.0
    # initial state of charge; below 0: from the first voltage reading through the OCV curve (range -1 .. 1)
    initial_soc: -1.0
    # its standard deviation, when initial_soc is given (range 1e-06 .. 1)
    initial_soc_std: 0.2
    # the battery filter sets the health record's capacity aside for the flight once the flight's data contradict it by more than this many standard deviations of the two (record_conflict.py); 0: never (range 0 .. 100)
    record_conflict: 4.0
    # -- MotorHealthConfig (estimator_node.motor_health)
    # memory of the resistance and friction regressions (exponential forgetting) ([s]; range 0.05 .. 600)
    motor_health_window: 2.0
    # ESC samples under this current are left out (motor stopped or nearly unloaded) ([A]; range 0 .. 1000)
    motor_health_min_current: 2.0
    # ESC samples within this of the current limit are left out ([A]; range 0 .. 1000)
    motor_health_limit_margin: 1.0
    # a motor is faulty when its resistance departs from the health record's by more than this share of it (range 0 .. 100)
    motor_health_fault_fraction: 0.2
    # and by more than this many standard deviations of its estimate (range 0 .. 100)
    motor_health_fault_sigma: 4.0
    # a departure that large must last this long in a row before the motor is flagged faulty ([s]; range 0 .. 600)
    motor_health_persistence: 1.0
    # the change test's CUSUM threshold on the log-likelihood ratio of a resistance fault_fraction above the health record's (motor_change.py; 20 reports a step on its first sample); 0: the test is off (range 0 .. 1e+09)
    motor_health_change_threshold: 0.0
    # spread of the change test's resistance samples beyond the ESC's noise (its speed and current not sampled at one instant) ([ohm]; range 0 .. 10)
    motor_health_change_sigma: 0.005
    # -- BatteryChangeConfig (estimator_node.battery_change)
    # CUSUM drift: the share of a standard deviation of voltage innovation a healthy pack may fall by per reading without adding to the test (range 0 .. 100)
    battery_change_drift: 0.5
    # CUSUM threshold: the sum of those falls that flags a change of the pack's internal resistance (range 0.1 .. 1e+06)
    battery_change_threshold: 15.0
    # random walk of R0 while a change is flagged ([ohm/sqrt(s)]; range 0 .. 1)
    battery_change_fault_r0_walk: 0.001
    # stationary standard deviation of the rate R0 rises at while a change is flagged ([ohm/s]; range 0 .. 1)
    battery_change_fault_r0_rate: 0.001
