"""The topic contract (docs/design.md): names (relative to the vehicle namespace), types and QoS kinds.

ROS-free on purpose: nodes, the recorder and the replay tool share these names without importing each
other. QoS kinds: ``sensor`` (best effort, volatile: sensor data), ``latched`` (reliable, transient
local: plans and configuration a late joiner must still get), ``events`` (reliable, transient local with
a deep history: every status event), ``reliable`` (reliable, volatile: streams that must not drop).
"""
from __future__ import annotations

from dataclasses import dataclass

from uav_model.mission import DEFAULT_NAME


@dataclass(frozen=True)
class Topic:
    name: str
    type: str   # ROS 2 type name, e.g. sensor_msgs/msg/Imu
    qos: str    # sensor | latched | events | reliable
    sensor: bool = False  # republished by replay as a recorded sensor stream


# reliability, durability and default history depth of each QoS kind: rclpy (ros.py) and the bag's metadata
# (bag.py) read this one table
QOS_KINDS: dict[str, tuple[str, str, int]] = {
    "sensor": ("best_effort", "volatile", 10),
    "latched": ("reliable", "transient_local", 1),
    "events": ("reliable", "transient_local", 1000),
    "reliable": ("reliable", "volatile", 100),
}

# The latency a cloud plan is modelled with, from its stamp to the vehicle's take-over: link and compute
# (uav_interfaces/lockstep.py). The simulator lets the cloud fall this far behind, so that its compute
# overlaps the flight; the cloud plans the take-over this much after it sends.
CLOUD_LATENCY = 1.0  # [s]
# Under a risk budget the vehicle waits on the pad for the cloud's check before take-off, at most this long
# after arming: then it flies as it would alone (uav_sim_node.flight.Flight.await_clearance).
CLEARANCE_TIMEOUT = 10.0  # [s] of sim time

# REP-105 frames. The estimate is map -> odom -> base_link: the filter fuses GPS, so its pose is continuous
# and already global, and odom coincides with map (a static identity on /tf_static). The true pose is its
# own frame under map, beside the estimate. The sensors sit at the centre of mass in the model
# (uav_model.readings), so their frames are identities under base_link, named so that a tool can tell them apart.
MAP_FRAME, ODOM_FRAME, BASE_FRAME = "map", "odom", "base_link"
TRUTH_FRAME = "base_link_truth"
IMU_FRAME, MAG_FRAME, GPS_FRAME = "imu_link", "mag_link", "gps_link"


def vehicle_frame(prefix: str, name: str) -> str:
    """A vehicle's frame ``name``: in a fleet, every vehicle's frames but the shared map carry its name as a
    prefix (``uav2/base_link``), as robot_state_publisher's ``frame_prefix`` does; alone, ``prefix`` is ""."""
    return name if name == MAP_FRAME else prefix + name

# The names of the graph's nodes: the node packages name themselves with them, and the runner, the relay and the
# tools address their parameters and diagnostics by them.
SIM_NODE, ESTIMATOR_NODE, CLOUD_NODE = "uav_sim", "estimator", "cloud_planner"
RECORDER_NODE, RELAY_NODE, VIEW_NODE = "recorder", "link_relay", "live_view"

ANNOUNCE_RATE = 1.0  # [Hz] the vehicle repeats its active plan's announcement (as MAVLink streams MISSION_CURRENT):
#                      a lossy link that lost one cannot leave the cloud assessing a plan no longer flown
DIAGNOSTICS_RATE = 1.0  # [Hz] of every node's /diagnostics report (the estimator's: its diagnostics_rate parameter)

CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", "reliable")
SYNC_ACK = Topic("sync/ack", "uav_msgs/msg/SyncAck", "reliable")
SYNC_TICK = Topic("sync/tick", "uav_msgs/msg/SyncTick", "reliable")  # /clock, sealed: what the peers step on

# Every topic of the graph but the clock, its ticks and the lock-step acks (above); a name without a leading slash is
# relative to the vehicle's namespace.
IMU = Topic("imu", "sensor_msgs/msg/Imu", "sensor", True)
MAG = Topic("mag", "sensor_msgs/msg/MagneticField", "sensor", True)
GPS_FIX = Topic("gps/fix", "sensor_msgs/msg/NavSatFix", "sensor", True)
GPS_VEL = Topic("gps/vel", "geometry_msgs/msg/TwistWithCovarianceStamped", "sensor", True)
BATTERY = Topic("battery", "sensor_msgs/msg/BatteryState", "sensor", True)
ESC = Topic("esc", "uav_msgs/msg/EscTelemetry", "sensor", True)
WIND = Topic("weather/wind", "uav_msgs/msg/WindForecast", "latched", True)
ESTIMATE_ODOMETRY = Topic("estimate/odometry", "nav_msgs/msg/Odometry", "reliable")  # for tools
ESTIMATE_SEALED_ODOMETRY = Topic("estimate/sealed_odometry", "uav_msgs/msg/SealedOdometry", "reliable")  # decided on
ESTIMATE_BATTERY = Topic("estimate/battery", "uav_msgs/msg/BatteryEstimate", "reliable")
ESTIMATE_HEALTH = Topic("estimate/health", "uav_msgs/msg/HealthEstimate", "latched")
PLAN = Topic("plan", "uav_msgs/msg/MissionPlan", "latched")
ACTIVE_PLAN = Topic("mission/active_plan", "uav_msgs/msg/MissionPlan", "latched")
CLEARANCE = Topic("mission/clearance", "uav_msgs/msg/Clearance", "latched")
RISK = Topic("risk", "uav_msgs/msg/RiskAssessment", "reliable")
STATUS = Topic("mission/status", "uav_msgs/msg/MissionStatus", "events")
SCENARIO = Topic("mission/scenario", "std_msgs/msg/String", "latched")
TRUTH_ODOMETRY = Topic("truth/odometry", "nav_msgs/msg/Odometry", "sensor")
TRUTH_STATE = Topic("truth/state", "uav_msgs/msg/TruthState", "sensor")
OUTCOME = Topic("truth/outcome", "uav_msgs/msg/MissionOutcome", "latched")
# the pictures (uav_interfaces/viz.py), for RViz and Foxglove, live and in the bag
VIZ_CITY = Topic("/viz/city", "visualization_msgs/msg/MarkerArray", "latched")
VIZ_PLAN = Topic("viz/plan", "nav_msgs/msg/Path", "latched")
VIZ_FLOWN_PATH = Topic("viz/flown_path", "nav_msgs/msg/Path", "reliable")
VIZ_PREDICTED_PATH = Topic("viz/predicted_path", "nav_msgs/msg/Path", "reliable")
VIZ_PREDICTION_BAND = Topic("viz/prediction_band", "visualization_msgs/msg/MarkerArray", "reliable")
DIAGNOSTICS = Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "reliable")  # where the aggregator looks
TF = Topic("/tf", "tf2_msgs/msg/TFMessage", "reliable")
TF_STATIC = Topic("/tf_static", "tf2_msgs/msg/TFMessage", "latched")

TOPICS: dict[str, Topic] = {t.name: t for t in (
    IMU, MAG, GPS_FIX, GPS_VEL, BATTERY, ESC, WIND, ESTIMATE_ODOMETRY, ESTIMATE_SEALED_ODOMETRY, ESTIMATE_BATTERY, ESTIMATE_HEALTH, PLAN, ACTIVE_PLAN, CLEARANCE, RISK, STATUS, SCENARIO, TRUTH_ODOMETRY, TRUTH_STATE, OUTCOME, VIZ_CITY, VIZ_PLAN, VIZ_FLOWN_PATH, VIZ_PREDICTED_PATH, VIZ_PREDICTION_BAND, DIAGNOSTICS, TF, TF_STATIC)}

# The topic lists the nodes and tools share.
SENSORS = (IMU, MAG, GPS_FIX, GPS_VEL, BATTERY, ESC)  # the onboard sensors, which the estimator fuses
ESTIMATES = (ESTIMATE_ODOMETRY, ESTIMATE_SEALED_ODOMETRY, ESTIMATE_BATTERY, ESTIMATE_HEALTH)  # the estimator's
SIM_PUBLISHED = (*SENSORS, WIND, STATUS, SCENARIO, ACTIVE_PLAN, TRUTH_ODOMETRY, TRUTH_STATE, OUTCOME, DIAGNOSTICS, TF,
                 VIZ_PLAN, VIZ_FLOWN_PATH)  # the simulator's, per vehicle (and /viz/city, /tf_static once)
UPLINK = (*ESTIMATES, ACTIVE_PLAN, STATUS)  # what the link carries from the vehicle to the cloud (the plan comes down)
# whose publishers the recorder must have found before the first clock tick: the vehicle's, and the cloud's
ONBOARD_TOPICS = (*SENSORS, TRUTH_ODOMETRY, TRUTH_STATE, *ESTIMATES)
CLOUD_TOPICS = (RISK, VIZ_PREDICTED_PATH)


NAMESPACE = f"/{DEFAULT_NAME}"  # a single vehicle's, with all its nodes (docs/design.md)


def vehicle_id(namespace: str) -> str:
    """The id of the vehicle of ``namespace`` (``/uav1`` -> ``uav1``): its plan key and its plans name it."""
    return namespace.strip("/").replace("/", "_") or DEFAULT_NAME


def qualified(namespace: str, name: str) -> str:
    """Absolute topic name of ``name`` in the vehicle ``namespace`` (``/uav1`` + ``imu``)."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def vehicle_places(node_namespace: str, names: tuple[str, ...]) -> list[tuple[str, str]]:
    """Where the vehicles ``names`` of a node in ``node_namespace`` live: each one's namespace and frame prefix
    (:func:`vehicle_frame`). One vehicle lives in the node's own namespace (``/uav1``; in ``/``, ``/`` +
    its name), with the contract's frames; a fleet's vehicles each in theirs under the node's (``/uav2``
    for a node in ``/``), their frames prefixed by their names (``uav2/``)."""
    if len(names) == 1:
        return [(node_namespace if node_namespace != "/" else "/" + names[0], "")]
    return [(qualified(node_namespace, name), f"{name}/") for name in names]


def qos_kind(full_name: str) -> str | None:
    """The QoS kind of a fully qualified contract topic (``/uav1/imu``, ``/clock``), or None for another."""
    if full_name == CLOCK.name:
        return CLOCK.qos
    if full_name.endswith("/" + SYNC_TICK.name):
        return SYNC_TICK.qos
    found = [t for name, t in TOPICS.items() if full_name == name or full_name.endswith("/" + name)]
    return max(found, key=lambda t: len(t.name)).qos if found else None
