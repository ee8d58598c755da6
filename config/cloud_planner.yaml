# Parameters of the cloud_planner node, with their defaults. Written by `python3 -m uav_setup.node_config`
# from the node's config dataclasses (do not edit: copy it, change the copy, pass it with
# run_mission.py --params-file). Every parameter is read-only once the node runs.
/**/cloud_planner:
  ros__parameters:
    # -- CloudNodeConfig (cloud_planner_node.node)
    # the scenario or fleet, of which the cloud reads the missions only: a shipped name or a file
    scenario: nominal
    # vehicle parameter file; empty: the shipped Tarot T18 (uav_model/airframes/tarot_t18.yaml)
    vehicle_params: ''
    # folder of built roadmaps; empty: ~/.cache/uav_risk/prm
    prm_cache: ''
    # the vehicle's plan key; empty: ~/.config/uav_risk/keys/<vehicle>.key (UAV_KEY_DIR)
    plan_key_file: ''
    # sim time between lock-step acknowledgements (at once after an assessment); well inside the vehicle's window of the cloud ([s]; range 0.001 .. 10)
    ack_period: 0.1
    # a fleet: dsafe between vehicles grows with their closing speed, the gusts and the reaction time (cloud_planner_node/traffic.SafetyBound)
    dynamic_bound: false
    # a fleet: the Dask scheduler (tcp://HOST:8786) whose workers predict each round's flights (cloud_planner_node/distributed.py); empty: this process
    prediction_scheduler: ''
    # -- AssessorConfig (cloud_planner_node.assessor)
    # Monte Carlo samples M of each assessment (paper 5.2) (range 1 .. 100000)
    samples: 500
    # predictor step ([s]; range 0.001 .. 0.5)
    dt: 0.05
    # resolution of the predicted paths and risk profiles ([s]; range 0.001 .. 10)
    record_every: 0.2
    # link latency, taken off T_avail (eq 28) ([s]; range 0 .. 60)
    link_latency: 0.5
    # measure D of eq 19 from the vehicle's hull (the centre distance less the frame radius, as a collision is); false: from its centre
    dsafe_from_hull: false
    # F_c is also the share of the samples whose path comes within dsafe of a building anywhere, where that exceeds the worst step's eq 19-20 probability (risk.py); false: the paper's per-step F_c^max
    path_risk: false
    # F_c is also the share of the samples the flight rules end lost by then, a hard landing or lost control, which eq 16-24 do not name (risk.py); false: the paper's collision and battery terms alone
    rule_losses: false
    # the paper's closest-vertex distance to a building instead of the true point-to-rectangle distance (5.3.1)
    vertex_distance: false
    # correlation time of the estimator's error (prediction.py) ([s]; range 0.01 .. 10000)
    navigation_time_constant: 30.0
    # horizontal position sd the estimator converges to in steady flight: the predicted error's variance follows the filter's convergence to it (prediction.py); 0: the variance of the moment, held ([m]; range 0 .. 100)
    navigation_floor: 0.0
    # sd of the vehicle's height about its reference, which its altitude loop holds on its own height sensors: the samples start at the estimate conditioned on it (prediction.py; measured 0.05); 0: at the estimate's GPS-only height ([m]; range 0 .. 100)
    height_hold_sd: 0.0
    # each sample first flies its plan this long up to the belief, and starts with the attitude integrals that leave it, which make up for its motors' degradation (prediction.py; 5 matches the flights); 0: the integrals start empty ([s]; range 0 .. 60)
    trim_time: 0.0
    # the acceptable probability of losing the vehicle over the rest of the flight, f_mfail (eq 16): above it the cloud replans, and it searches for plans predicted at or under it (tau_fail = tau_safe = the budget); 0: the scenario's risk_budget, or without one the paper's tau_fail and tau_safe (range 0 .. 1)
    risk_budget: 0.0
    # how a prediction becomes the risks decided on, by name (cloud_planner_node/risk_metrics): paper, eq 16-24 (one of paper)
    risk_metric: paper
    # threads the samples are flown on (the same prediction for any number); 0: one per core (range 0 .. 256)
    threads: 0
    # -- PlannerConfig (cloud_planner_node.planner)
    # time between assessments ([s]; range 0.05 .. 600)
    period: 5.0
    # wait after a due time for its estimates to arrive ([s]; range 0 .. 60)
    input_delay: 0.5
    # take-over of a plan after sending it (the vehicle's lock-step window of the cloud) ([s]; range 0 .. 60)
    plan_delay: 1.0
    # seed of the predictions and replans (range 0 .. 2147483647)
    seed: 0
    # replan above tau_fail; false: assess and never act (--no-replan)
    replan: true
    # DE runs a fixed number of generations instead of sizing them to T_avail (reproducible runs)
    deterministic_budget: true
    # a plan not reported active this long after sending is presumed lost ([s]; range 0.1 .. 600)
    plan_timeout: 5.0
    # an estimate older than this is not assessed: the link is down ([s]; range 0.1 .. 600)
    stale_after: 10.0
    # where a battery replan lands: route, fly on along the route as far as the pack keeps the SoC floor, then divert; nearest, the paper's nearest spot from where it takes over (battery_replan) (one of route, nearest)
    battery_policy: route
    # what answers an assessment above tau_fail, by name (cloud_planner_node/replanners): paper, DE against a collision and the roadmap to a landing spot against the battery (one of paper, straight_to_spot)
    replanner: paper
    # under a risk budget, assess the mission on the pad and answer before take-off: clear it, send a safer route, or hold the vehicle on the pad (not_flown); the vehicle waits for the answer
    check_before_takeoff: true
    # on the pad the cloud assesses once the estimate's horizontal position sd is at most this: the navigation filter has converged, as an autopilot's pre-arm check asks (the vehicle waits on the pad) ([m]; range 0.01 .. 100)
    pad_position_sd: 1.5
    # the F_c^max down to which a DE replan that gives way to another vehicle searches (its DE target; tau_safe against buildings alone) (range 0 .. 1)
    yield_target: 0.05
    # -- RoadmapConfig (cloud_planner_node.prm)
    # roadmap nodes (paper 6.2) (range 10 .. 100000)
    prm_nodes: 1000
    # k of the k-nearest-neighbour roadmap (range 1 .. 100)
    prm_neighbours: 10
    # edges closer than this to a building cost more ([m]; range 0 .. 100)
    prm_preferred_clearance: 5.0
    # stretch of an edge at the minimum clearance, towards (c_pref - c) / c_pref (range 0 .. 100)
    prm_clearance_weight: 1.0
    # sampling step of the edge clearance check ([m]; range 0.01 .. 10)
    prm_check_step: 0.25
    # seed of the roadmap's nodes (range 0 .. 2147483647)
    prm_seed: 0
