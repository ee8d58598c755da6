"""The live view: a running mission served to Foxglove or Lichtblick over the Foxglove WebSocket protocol.

``run_mission.py --view [PORT]`` adds a :class:`LiveViewNode` to the runner. It serves on 127.0.0.1
through the Foxglove SDK (PyPI ``foxglove-sdk``), with two kinds of channel:

- **Foxglove's own schemas**, built from the graph's pictures: ``/foxglove/scene`` (SceneUpdate: the
  city's boxes and landing spots, the active plan, the flown path, the predicted mean path and its 95 %
  band, each converted from the ROS picture that uav_interfaces.viz draws, and every replan the cloud
  sent, labelled), ``/foxglove/transforms``
  (FrameTransforms, from /tf and /tf_static), ``/foxglove/predicted_poses`` (PosesInFrame, the
  predicted mean path) and ``/foxglove/events`` (Log: the mission's events and the cloud's assessments).
  A recorded bag has the same pictures as ROS topics (``/viz/city``, ``viz/*``, /tf), which the shipped
  layout lists beside these: live, one set is there; in a bag, the other.
- **The graph's own topics, bridged as they are** (CDR with their ros2msg schemas, as foxglove_bridge
  serves them): the estimated and true odometry (the vehicle's two poses), ``risk`` (F_c, F_rul and
  f_mfail to plot), the battery estimate, ``mission/status`` and ``/diagnostics``. A bag holds the
  same topics, so the same plots show a recorded flight.

A fleet's vehicles are shown together, each under its name: its pictures' entity ids begin with it
(``uav2/viz/plan``, ``uav2/replan/3``), its predicted poses have a channel of their own
(``/foxglove/uav2/predicted_poses``), its events are told as ``uav2/cloud_planner``, and its topics are
bridged under its namespace. :func:`layout` writes the panels for any set of vehicles; a fleet's run writes
its own beside the bag (``DIR/foxglove_layout.json``).

Every message is logged at its sim time, so Foxglove's timeline is the flight's. The node only listens:
it is no lock-step peer and publishes nothing on the graph, so a flight with the view is the flight
without it (tests/integration/test_mission_graph.py).
"""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from typing import Any
from pathlib import Path

import foxglove
from foxglove.websocket import Capability, ChannelView, Client, ServerListener
from foxglove.channels import FrameTransformsChannel, LogChannel, PosesInFrameChannel, SceneUpdateChannel
from foxglove.messages import (Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, LinePrimitive,
                               LinePrimitiveLineType, Log, LogLevel, Point3, Pose, PosesInFrame, Quaternion,
                               SceneEntity, SceneUpdate, TextPrimitive, Timestamp, Vector3)
from nav_msgs.msg import Path as PathMsg
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage
from uav_msgs.msg import MissionPlan, MissionStatus, RiskAssessment
from visualization_msgs.msg import Marker, MarkerArray

from uav_interfaces.contract import (CLOCK, MAP_FRAME, NAMESPACE, TOPICS, TRUTH_FRAME, qualified, vehicle_id,
                                     vehicle_places)
from uav_interfaces.plan_auth import announced_by, authenticate, load_key
from uav_interfaces.plan_codec import plan_from_msg
from uav_interfaces.ros import STATUS_NAMES, message_class, subscription, topic_qos

from uav_model.mission import DEFAULT_NAME
from uav_model.plan import REASON_NAMES
from uav_model.route_rules import MAX_WAYPOINTS

from uav_bags.bag import typestore
from uav_setup.cli import OneLineParser

DEFAULT_PORT = 8765  # Foxglove's own default
HOST = "127.0.0.1"
SCENE, TRANSFORMS, EVENTS = "/foxglove/scene", "/foxglove/transforms", "/foxglove/events"  # Foxglove's own schemas
BRIDGED = ("estimate/odometry", "truth/odometry", "risk", "estimate/battery", "mission/status", "/diagnostics")
PATH_COLOURS = {"viz/plan": "#2673f2", "viz/flown_path": "#1a1a1a", "viz/predicted_path": "#f57c1a"}  # the scene's, the layout's
REPLAN_COLOUR = "#d62728"  # a replan the cloud sent, before and after the vehicle takes it over
WARN_EVENTS = {MissionStatus.PLAN_REJECTED, MissionStatus.COLLIDED, MissionStatus.CRASHED, MissionStatus.TIMEOUT,
               MissionStatus.FAILSAFE, MissionStatus.FAULT_INJECTED}


TIME_PERIOD_NS = 100_000_000  # sim time between the server's time broadcasts [ns]


class ViewError(RuntimeError):
    """The live view cannot serve (its port is taken, say)."""


def _time(stamp) -> Timestamp:
    return Timestamp(stamp.sec, stamp.nanosec)


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _pose(p) -> Pose:
    return Pose(position=Vector3(x=p.position.x, y=p.position.y, z=p.position.z),
                orientation=Quaternion(x=p.orientation.x, y=p.orientation.y, z=p.orientation.z, w=p.orientation.w))


def _colour(c) -> Color:
    return Color(r=c.r, g=c.g, b=c.b, a=c.a)


def marker_entities(markers: MarkerArray, prefix: str = "") -> list[SceneEntity]:
    """A SceneEntity per ROS marker (id ``<prefix>ns/id``): cubes, cylinders (as discs), line lists; a marker's
    text becomes a label above it."""
    entities = []
    for m in markers.markers:
        pose, size = _pose(m.pose), Vector3(x=m.scale.x, y=m.scale.y, z=m.scale.z)
        kwargs: dict = {}
        if m.type == Marker.CUBE:
            kwargs["cubes"] = [CubePrimitive(pose=pose, size=size, color=_colour(m.color))]
        elif m.type == Marker.CYLINDER:
            kwargs["cylinders"] = [CylinderPrimitive(pose=pose, size=size, bottom_scale=1.0, top_scale=1.0,
                                                     color=_colour(m.color))]
        elif m.type == Marker.LINE_LIST:
            kwargs["lines"] = [LinePrimitive(type=LinePrimitiveLineType.LineList, pose=pose, thickness=m.scale.x,
                                             points=[Point3(x=q.x, y=q.y, z=q.z) for q in m.points],
                                             color=_colour(m.color))]
        else:
            continue
        if m.text:
            top = _upright(m.pose.position.x, m.pose.position.y, m.pose.position.z + m.scale.z / 2 + 2.0)
            kwargs["texts"] = [TextPrimitive(pose=top, billboard=True, font_size=14.0, scale_invariant=True,
                                             color=Color(r=1.0, g=1.0, b=1.0, a=1.0), text=m.text)]
        entities.append(SceneEntity(timestamp=_time(m.header.stamp), frame_id=m.header.frame_id or MAP_FRAME,
                                    id=f"{prefix}{m.ns}/{m.id}", **kwargs))
    return entities


def _upright(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Pose:
    """An unrotated pose at (x, y, z); at the origin, for primitives whose points are already in the frame."""
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))


def _rgb(hex_colour: str) -> Color:
    """``#rrggbb`` as an opaque Foxglove Color."""
    r, g, b = (int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return Color(r=r, g=g, b=b, a=1.0)


def replan_id(plan_id: int, prefix: str = "") -> str:
    """The scene entity id of a replan: ``replan/3``, or ``uav2/replan/3`` in a fleet."""
    return f"{prefix}replan/{plan_id}"


def replan_entity(msg: MissionPlan, prefix: str = "") -> SceneEntity:
    """A replan the cloud sent (``plan``), id ``<prefix>replan/<plan id>``: its waypoints as a line, labelled with
    its vehicle (in a fleet), id, planner and reason at its last waypoint. Each stays in the scene, so every
    replan of the flight shows."""
    plan = plan_from_msg(msg)
    line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=2.0, scale_invariant=True, pose=_upright(),
                         points=[Point3(x=float(x), y=float(y), z=float(z)) for x, y, z in plan.waypoints],
                         color=_rgb(REPLAN_COLOUR))
    x, y, z = (float(v) for v in plan.waypoints[-1])
    label = TextPrimitive(pose=_upright(x, y, z + 2.0),
                          billboard=True, font_size=14.0, scale_invariant=True, color=_rgb(REPLAN_COLOUR),
                          text=f"{prefix.replace('/', ': ')}plan {plan.plan_id}: {plan.planner}, "
                               f"{REASON_NAMES.get(plan.reason, plan.reason)}")
    return SceneEntity(timestamp=_time(msg.header.stamp), frame_id=msg.header.frame_id or MAP_FRAME,
                       id=replan_id(plan.plan_id, prefix), lines=[line], texts=[label])


def path_entity(path: PathMsg, entity_id: str, colour: Color) -> SceneEntity:
    """A ROS Path as one line strip."""
    points = [Point3(x=p.pose.position.x, y=p.pose.position.y, z=p.pose.position.z) for p in path.poses]
    line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=3.0, scale_invariant=True, points=points,
                         color=colour, pose=_upright())
    return SceneEntity(timestamp=_time(path.header.stamp), frame_id=path.header.frame_id or MAP_FRAME, id=entity_id,
                       lines=[line])


def predicted_poses_channel(prefix: str) -> str:
    """The channel of a vehicle's predicted poses: ``/foxglove/predicted_poses`` alone, one per vehicle in a
    fleet (``/foxglove/uav2/predicted_poses``)."""
    return f"/foxglove/{prefix}predicted_poses"


PREDICTED_POSES = predicted_poses_channel("")  # a single vehicle's


@dataclass
class ViewedVehicle:
    """One vehicle on the view: its namespace, its key (a replan is drawn only if it is authentic), the nonce
    of its flight (from its signed active plan) and what its pictures' ids, channels and events begin with
    (its frame prefix, contract.vehicle_places: nothing alone, ``uav2/`` in a fleet)."""

    namespace: str
    key: bytes
    prefix: str
    predicted: PosesInFrameChannel
    nonce: bytes = b""

    @property
    def name(self) -> str:
        return vehicle_id(self.namespace)


class LiveViewNode(Node):
    """Serves the mission of the vehicles ``names`` (placed as the simulator and the cloud place them from the
    node's namespace: contract.vehicle_places) on ws://HOST:``port`` (0: any free port, see :attr:`port`).
    ``keys``: each vehicle's plan key by namespace (default: each vehicle's key file)."""

    def __init__(self, port: int = DEFAULT_PORT, namespace: str = NAMESPACE, names: tuple[str, ...] = (DEFAULT_NAME,),
                 keys: dict[str, bytes] | None = None, **kwargs):
        super().__init__("live_view", namespace=namespace, **kwargs)
        places = vehicle_places(namespace, names)
        keys = keys or {}
        self.refused_plans = 0
        self.fox = foxglove.Context()
        self.latched: dict[str, tuple] = {}  # sent again to a late subscriber: key -> (channel, message, log time)
        try:
            self.server = foxglove.start_server(name=f"uav-risk {' '.join(names)}", host=HOST, port=port,
                                                context=self.fox, capabilities=[Capability.Time],
                                                server_listener=_Resend(self))
        except Exception as e:  # the SDK raises its own error types
            raise ViewError(f"--view: cannot serve on {HOST}:{port}: {e}") from None
        self.port = self.server.port
        self.sim_time_ns = 0
        self._time_sent = -TIME_PERIOD_NS
        self.scene = SceneUpdateChannel(SCENE, context=self.fox)
        self.transforms = FrameTransformsChannel(TRANSFORMS, context=self.fox)
        self.events = LogChannel(EVENTS, context=self.fox)
        store = typestore()
        self.vehicles = []
        for ns, t in places:
            v = ViewedVehicle(ns, keys[ns] if ns in keys else load_key(vehicle_id(ns)), t,
                              PosesInFrameChannel(predicted_poses_channel(t), context=self.fox))
            self.vehicles.append(v)
            for name in BRIDGED:
                topic = TOPICS[name]
                full = qualified(ns, name)
                if name.startswith("/") and v is not self.vehicles[0]:
                    continue  # a graph-wide topic, bridged once
                text, _ = store.generate_msgdef(topic.type, ros_version=2)
                channel = foxglove.Channel(full, message_encoding="cdr", context=self.fox,
                                           schema=foxglove.Schema(name=topic.type, encoding="ros2msg",
                                                                  data=text.encode()))
                subscription(self, message_class(topic.type), full, self._bridge(channel, name, v),
                             topic_qos(topic, 1000), raw=True)
            subscription(self, MarkerArray, qualified(ns, "viz/prediction_band"),
                         lambda m, v=v: self._on_markers(m, prefix=v.prefix),
                         topic_qos(TOPICS["viz/prediction_band"], 100))
            for name in PATH_COLOURS:
                subscription(self, PathMsg, qualified(ns, name), self._path_handler(name, v),
                             topic_qos(TOPICS[name], 100))
            subscription(self, MissionPlan, qualified(ns, "plan"), lambda m, v=v: self._on_replan(m, v),
                         topic_qos(TOPICS["plan"], 100))
            subscription(self, MissionPlan, qualified(ns, "mission/active_plan"),
                         lambda m, v=v: self._on_active_plan(m, v), topic_qos(TOPICS["mission/active_plan"], 100))
        subscription(self, TFMessage, "/tf", self._on_tf, topic_qos(TOPICS["/tf"], 1000))
        subscription(self, TFMessage, "/tf_static", lambda m: self._on_tf(m, static=True),
                     topic_qos(TOPICS["/tf_static"], 100))
        subscription(self, MarkerArray, "/viz/city", lambda m: self._on_markers(m, "city"), topic_qos(TOPICS["/viz/city"]))
        subscription(self, Clock, CLOCK.name, self._on_clock, topic_qos(CLOCK, 1000))
        self.get_logger().info(f"live view on ws://{HOST}:{self.port} (Foxglove: open connection, "
                               "Foxglove WebSocket; layout: config/foxglove_layout.json)")

    # -- bridged as they are --------------------------------------------------------------------------
    def _bridge(self, channel: foxglove.Channel, name: str, vehicle: ViewedVehicle):
        decode = {"risk": RiskAssessment, "mission/status": MissionStatus}.get(name)

        def callback(data: bytes) -> None:
            log_time = self.sim_time_ns
            if decode is not None:  # stamped messages go out at their own sim time, and are also told as events
                msg = deserialize_message(data, decode)
                log_time = _ns(msg.header.stamp)
                self._event(msg, vehicle.prefix)
            channel.log(bytes(data), log_time=log_time)
        return callback

    def _event(self, msg, prefix: str = "") -> None:
        if isinstance(msg, RiskAssessment):
            text = (f"plan {msg.plan_id}: f_mfail {msg.f_mfail:.3f} (F_c {msg.fc_max:.3f} at {msg.fc_max_time:.1f} s, "
                    f"F_rul {msg.frul_max:.3f}), T_avail {msg.t_avail:.1f} s")
            level, name = (LogLevel.Warning if msg.decision else LogLevel.Info), "cloud_planner"
        else:
            text = f"{STATUS_NAMES.get(msg.event, msg.event)} plan {msg.plan_id} {msg.detail}".rstrip()
            level, name = (LogLevel.Warning if msg.event in WARN_EVENTS else LogLevel.Info), "uav_sim"
        self.events.log(Log(timestamp=_time(msg.header.stamp), level=level, message=text, name=prefix + name),
                        log_time=_ns(msg.header.stamp))

    # -- Foxglove's own schemas -----------------------------------------------------------------------
    def _on_clock(self, msg: Clock) -> None:
        self.sim_time_ns = _ns(msg.clock)
        if self.sim_time_ns - self._time_sent >= TIME_PERIOD_NS:  # the server's clock is the flight's
            self.server.broadcast_time(self.sim_time_ns)
            self._time_sent = self.sim_time_ns

    def _log(self, channel, message, log_time: int, latch: str = "") -> None:
        channel.log(message, log_time=log_time)
        if latch:
            self.latched[latch] = (channel, message, log_time)

    def resend(self, topic: str) -> None:
        """Log again what a late subscriber to ``topic`` would otherwise never see (the city, the plan)."""
        for channel, message, log_time in list(self.latched.values()):
            if channel.topic() == topic:
                channel.log(message, log_time=log_time)

    def _on_tf(self, msg: TFMessage, static: bool = False) -> None:
        transforms = [FrameTransform(timestamp=_time(tf.header.stamp), parent_frame_id=tf.header.frame_id,
                                     child_frame_id=tf.child_frame_id,
                                     translation=Vector3(x=tf.transform.translation.x, y=tf.transform.translation.y,
                                                         z=tf.transform.translation.z),
                                     rotation=Quaternion(x=tf.transform.rotation.x, y=tf.transform.rotation.y,
                                                         z=tf.transform.rotation.z, w=tf.transform.rotation.w))
                      for tf in msg.transforms]
        if transforms:
            latch = "tf_static/" + ",".join(tf.child_frame_id for tf in msg.transforms) if static else ""
            self._log(self.transforms, FrameTransforms(transforms=transforms), _ns(msg.transforms[0].header.stamp),
                      latch)

    def _on_markers(self, msg: MarkerArray, latch: str = "", prefix: str = "") -> None:
        entities = marker_entities(msg, prefix)
        if entities:
            self._log(self.scene, SceneUpdate(entities=entities), _ns(msg.markers[0].header.stamp), latch)

    def _on_active_plan(self, msg: MissionPlan, vehicle: ViewedVehicle) -> None:
        if announced_by(msg, vehicle.key, vehicle.name):
            vehicle.nonce = bytes(msg.flight_nonce)

    def _on_replan(self, msg: MissionPlan, vehicle: ViewedVehicle) -> None:
        """Draw a replan the vehicle would take as its own; refuse (and count) any other."""
        refused = authenticate(msg, vehicle.key, vehicle.name, vehicle.nonce, MAX_WAYPOINTS)
        if refused:
            self.refused_plans += 1
            if self.refused_plans % 100 == 1:
                self.get_logger().warning(f"{vehicle.name}: plan {msg.plan_id} not drawn: {refused.detail} "
                                          f"({self.refused_plans} so far)")
            return
        t = _ns(msg.header.stamp)
        self._log(self.scene, SceneUpdate(entities=[replan_entity(msg, vehicle.prefix)]), t,
                  latch=replan_id(msg.plan_id, vehicle.prefix))

    def _path_handler(self, name: str, vehicle: ViewedVehicle):
        entity_id = vehicle.prefix + name

        def callback(msg: PathMsg) -> None:
            t = _ns(msg.header.stamp)
            self._log(self.scene, SceneUpdate(entities=[path_entity(msg, entity_id, _rgb(PATH_COLOURS[name]))]), t,
                      latch=entity_id if name == "viz/plan" else "")
            if name == "viz/predicted_path":
                vehicle.predicted.log(PosesInFrame(timestamp=_time(msg.header.stamp), frame_id=msg.header.frame_id,
                                                   poses=[_pose(p.pose) for p in msg.poses]), log_time=t)
        return callback

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


class _Resend(ServerListener):
    """The server's listener: a client that subscribes to a channel is sent its latched messages again."""

    def __init__(self, view: LiveViewNode):
        self.view = view

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        self.view.resend(channel.topic)


LAYOUT_PATH = Path(__file__).resolve().parents[1] / "config" / "foxglove_layout.json"


def layout(names: tuple[str, ...] = (DEFAULT_NAME,), namespace: str = NAMESPACE) -> str:
    """The Foxglove layout of the vehicles ``names`` of a run whose nodes are in ``namespace``
    (contract.vehicle_places; the shipped config/foxglove_layout.json is the single vehicle's): the 3D scene beside the risk, the charge, the events and the diagnostics. The 3D
    panel lists the live view's own channels and the bag's ROS topics both, so it shows a live flight and a
    recorded one alike. Alone, it follows the vehicle and plots its F_c, F_rul and f_mfail; a fleet's shows
    the whole city and plots each vehicle's f_mfail and charge."""
    from foxglove import layouts as L

    places = vehicle_places(namespace, names)
    vehicles = [ns for ns, _ in places]
    fleet = len(vehicles) > 1
    predicted = PATH_COLOURS["viz/predicted_path"]
    scene: dict[str, Any] = {SCENE: L.BaseRendererSceneUpdateTopicSettings(visible=True),
             "/viz/city": L.BaseRendererRosMarkerTopicSettings(visible=True)}
    for vehicle, prefix in places:
        def ns(name: str) -> str:
            return qualified(vehicle, name)
        scene |= {predicted_poses_channel(prefix): L.BaseRendererPosesTopicSettings(
                      visible=True, type="line", line_width=0.3, gradient=(predicted, predicted)),
                  ns("viz/prediction_band"): L.BaseRendererRosMarkerTopicSettings(visible=True),
                  ns("estimate/odometry"): L.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                                           color="#1f6feb", show_covariance=True),
                  ns("truth/odometry"): L.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#2da44e")}
        for name, colour in PATH_COLOURS.items():
            scene[ns(name)] = L.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.3,
                                                               gradient=(colour, colour))
    follow: dict[str, Any] = ({} if fleet else
              {"follow_tf": TRUTH_FRAME, "follow_mode": "follow-position"})  # a fleet's view holds the city still
    three_d = L.ThreeDeePanel(title="city", config=L.ThreeDeeConfig(
        topics=scene, fixed_frame=MAP_FRAME, **follow,
        camera_state=L.ThreeDeeCameraState(distance=180.0 * (1.5 if fleet else 1.0), perspective=True, phi=50.0,
                                           target_offset=(0.0, 0.0, 0.0), theta_offset=45.0)))
    first = qualified(vehicles[0], "")
    if fleet:
        fields = [(qualified(v, "risk"), "f_mfail", f"{vehicle_id(v)} f_mfail (eq 16)") for v in vehicles]
        socs = [(qualified(v, "estimate/battery"), f"{vehicle_id(v)} SoC (estimate)") for v in vehicles]
    else:
        fields = [(qualified(first, "risk"), field, label)
                  for field, label in (("f_mfail", "f_mfail (eq 16)"), ("fc_max", "F_c (eq 20)"),
                                       ("frul_max", "F_rul (eq 24)"))]
        socs = [(qualified(first, "estimate/battery"), "SoC (estimate)")]
    risk = L.PlotPanel(title="risk of the active plan" + ("s" if fleet else ""), config=L.PlotConfig(paths=[
        L.PlotSeries(value=f"{topic}.{field}", label=label, timestamp_method="headerStamp", enabled=True)
        for topic, field, label in fields], min_y_value=0.0, max_y_value=1.0, show_legend=True))
    charge = L.PlotPanel(title="state of charge", config=L.PlotConfig(paths=[
        L.PlotSeries(value=f"{topic}.soc", label=label, timestamp_method="headerStamp", enabled=True)
        for topic, label in socs], show_legend=True))
    events = L.LogPanel(title="events", config=L.LogConfig(topic_to_render=EVENTS))
    status = L.RawMessagesPanel(title="last event (bag)", config=L.RawMessagesConfig(
        topic_path=qualified(first, "mission/status")))
    diagnostics = L.DiagnosticsSummaryPanel(config=L.DiagnosticsSummaryConfig(topic_to_render="/diagnostics"))
    right = L.SplitContainer(direction="column", items=[
        L.SplitItem(content=risk), L.SplitItem(content=charge),
        L.SplitItem(content=L.TabContainer(tabs=[L.TabItem(title="events", content=events),
                                                 L.TabItem(title="status", content=status),
                                                 L.TabItem(title="diagnostics", content=diagnostics)]))])
    content = L.SplitContainer(direction="row", items=[L.SplitItem(proportion=2, content=three_d),
                                                       L.SplitItem(proportion=1, content=right)])
    return json.dumps(classic_layout(json.loads(L.Layout(content=content).to_json())), indent=1, sort_keys=True) + "\n"


# the SDK's panel types under the names of the layout files that Foxglove exports and Lichtblick imports
CLASSIC_PANELS = {"ThreeDee": "3D", "Plot": "Plot", "Log": "RosOut", "RawMessages": "RawMessages",
                  "DiagnosticsSummary": "DiagnosticSummary"}


def classic_layout(sdk: dict) -> dict:
    """The SDK's layout (``foxglove.layouts``, a tree of splits, tabs and panels) in the format that
    Foxglove exports and both Foxglove and Lichtblick import: ``configById`` and a binary mosaic tree."""
    configs: dict[str, dict] = {}

    def node(item: dict):
        kind = item["type"]
        if kind == "panel":
            panel_id = f"{CLASSIC_PANELS[item['panelType']]}!{len(configs) + 1}"
            configs[panel_id] = dict(item["config"], **({"foxglovePanelTitle": item["title"]} if item.get("title") else {}))
            return panel_id
        if kind == "tabs":
            tab_id = f"Tab!{len(configs) + 1}"
            configs[tab_id] = {}  # its id before its panels': ids count in reading order
            configs[tab_id] = {"activeTabIdx": item["selectedTabIndex"],
                               "tabs": [{"title": t["title"], "layout": node(t["content"])} for t in item["tabs"]]}
            return tab_id
        items = item["items"]
        first, rest = items[0], items[1:]
        if not rest:
            return node(first["content"])
        total = sum(i.get("proportion", 1) for i in items)
        head = node(first["content"])
        second = node({"type": "split", "direction": item["direction"], "items": rest})
        return {"first": head, "second": second, "direction": item["direction"],
                "splitPercentage": round(100 * first.get("proportion", 1) / total, 3)}

    return {"configById": configs, "layout": node(sdk["content"]), "globalVariables": sdk.get("variables") or {},
            "userNodes": {}, "playbackConfig": {"speed": 1.0}}


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(description="Write the shipped Foxglove layout (config/foxglove_layout.json).")
    parser.add_argument("--check", action="store_true", help="only report whether the shipped file differs; exit 1 if so")
    args = parser.parse_args(argv)
    text = layout()
    if LAYOUT_PATH.exists() and LAYOUT_PATH.read_text() == text:
        return 0
    if args.check:
        print(f"differs: {LAYOUT_PATH} (python3 -m uav_view.live_view)")
        return 1
    LAYOUT_PATH.write_text(text)
    print(f"wrote: {LAYOUT_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
