"""The live view's node: it listens to the graph and logs what it hears to the Foxglove server at sim time.

It is no lock-step peer and publishes nothing on the graph, so a flight with the view is the flight without it.
"""
from __future__ import annotations

from dataclasses import dataclass

import foxglove
from foxglove.channels import FrameTransformsChannel, LogChannel, PosesInFrameChannel, SceneUpdateChannel
from foxglove.messages import FrameTransform, FrameTransforms, Log, LogLevel, PosesInFrame, Quaternion, SceneUpdate, Vector3
from foxglove.websocket import Capability, ChannelView, Client, ServerListener
from nav_msgs.msg import Path as PathMsg
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage
from uav_msgs.msg import MissionPlan, MissionStatus, RiskAssessment
from visualization_msgs.msg import MarkerArray

from uav_interfaces.contract import (ACTIVE_PLAN, CLOCK, NAMESPACE, VIEW_NODE, PLAN, RISK, STATUS, TF, TF_STATIC, VIZ_CITY,
                                     VIZ_PLAN, VIZ_PREDICTED_PATH, VIZ_PREDICTION_BAND, Topic, qualified, vehicle_id,
                                     vehicle_places)
from uav_interfaces.plan_auth import announced_by, authenticate, load_key
from uav_interfaces.ros import STATUS_CODES, STATUS_NAMES, message_class, subscription, topic_qos
from uav_model.events import WARNINGS
from uav_model.mission import DEFAULT_NAME
from uav_model.route_rules import MAX_WAYPOINTS

from uav_bags.bag import typestore
from uav_view.channels import BRIDGED, DEFAULT_PORT, EVENTS, HOST, PATH_COLOURS, SCENE, TRANSFORMS, predicted_poses_channel
from uav_view.scene import marker_entities, path_entity, replan_entity, replan_id, rgb, stamp_ns, timestamp, to_pose

WARN_EVENTS = {STATUS_CODES[kind] for kind in WARNINGS}  # told as warnings


TIME_PERIOD_NS = 100_000_000  # sim time between the server's time broadcasts [ns]


class ViewError(RuntimeError):
    """The live view cannot serve (its port is taken, say)."""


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
        super().__init__(VIEW_NODE, namespace=namespace, **kwargs)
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
            for topic in BRIDGED:
                full = qualified(ns, topic.name)
                if topic.name.startswith("/") and v is not self.vehicles[0]:
                    continue  # a graph-wide topic, bridged once
                text, _ = store.generate_msgdef(topic.type, ros_version=2)
                channel = foxglove.Channel(full, message_encoding="cdr", context=self.fox,
                                           schema=foxglove.Schema(name=topic.type, encoding="ros2msg",
                                                                  data=text.encode()))
                subscription(self, message_class(topic.type), full, self._bridge(channel, topic, v),
                             topic_qos(topic, 1000), raw=True)
            subscription(self, MarkerArray, qualified(ns, VIZ_PREDICTION_BAND.name),
                         lambda m, v=v: self._on_markers(m, prefix=v.prefix),
                         topic_qos(VIZ_PREDICTION_BAND, 100))
            for topic in PATH_COLOURS:
                subscription(self, PathMsg, qualified(ns, topic.name), self._path_handler(topic, v),
                             topic_qos(topic, 100))
            subscription(self, MissionPlan, qualified(ns, PLAN.name), lambda m, v=v: self._on_replan(m, v),
                         topic_qos(PLAN, 100))
            subscription(self, MissionPlan, qualified(ns, ACTIVE_PLAN.name),
                         lambda m, v=v: self._on_active_plan(m, v), topic_qos(ACTIVE_PLAN, 100))
        subscription(self, TFMessage, TF.name, self._on_tf, topic_qos(TF, 1000))
        subscription(self, TFMessage, TF_STATIC.name, lambda m: self._on_tf(m, static=True),
                     topic_qos(TF_STATIC, 100))
        subscription(self, MarkerArray, VIZ_CITY.name, lambda m: self._on_markers(m, "city"), topic_qos(VIZ_CITY))
        subscription(self, Clock, CLOCK.name, self._on_clock, topic_qos(CLOCK, 1000))
        self.get_logger().info(f"live view on ws://{HOST}:{self.port} (Foxglove: open connection, "
                               "Foxglove WebSocket; layout: config/foxglove_layout.json)")

    # -- bridged as they are --------------------------------------------------------------------------
    def _bridge(self, channel: foxglove.Channel, topic: Topic, vehicle: ViewedVehicle):
        decode = {RISK: RiskAssessment, STATUS: MissionStatus}.get(topic)

        def callback(data: bytes) -> None:
            log_time = self.sim_time_ns
            if decode is not None:  # stamped messages go out at their own sim time, and are also told as events
                msg = deserialize_message(data, decode)
                log_time = stamp_ns(msg.header.stamp)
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
        self.events.log(Log(timestamp=timestamp(msg.header.stamp), level=level, message=text, name=prefix + name),
                        log_time=stamp_ns(msg.header.stamp))

    # -- Foxglove's own schemas -----------------------------------------------------------------------
    def _on_clock(self, msg: Clock) -> None:
        self.sim_time_ns = stamp_ns(msg.clock)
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
        transforms = [FrameTransform(timestamp=timestamp(tf.header.stamp), parent_frame_id=tf.header.frame_id,
                                     child_frame_id=tf.child_frame_id,
                                     translation=Vector3(x=tf.transform.translation.x, y=tf.transform.translation.y,
                                                         z=tf.transform.translation.z),
                                     rotation=Quaternion(x=tf.transform.rotation.x, y=tf.transform.rotation.y,
                                                         z=tf.transform.rotation.z, w=tf.transform.rotation.w))
                      for tf in msg.transforms]
        if transforms:
            latch = "tf_static/" + ",".join(tf.child_frame_id for tf in msg.transforms) if static else ""
            self._log(self.transforms, FrameTransforms(transforms=transforms), stamp_ns(msg.transforms[0].header.stamp),
                      latch)

    def _on_markers(self, msg: MarkerArray, latch: str = "", prefix: str = "") -> None:
        entities = marker_entities(msg, prefix)
        if entities:
            self._log(self.scene, SceneUpdate(entities=entities), stamp_ns(msg.markers[0].header.stamp), latch)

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
        t = stamp_ns(msg.header.stamp)
        self._log(self.scene, SceneUpdate(entities=[replan_entity(msg, vehicle.prefix)]), t,
                  latch=replan_id(msg.plan_id, vehicle.prefix))

    def _path_handler(self, topic: Topic, vehicle: ViewedVehicle):
        entity_id = vehicle.prefix + topic.name

        def callback(msg: PathMsg) -> None:
            t = stamp_ns(msg.header.stamp)
            self._log(self.scene, SceneUpdate(entities=[path_entity(msg, entity_id, rgb(PATH_COLOURS[topic]))]), t,
                      latch=entity_id if topic == VIZ_PLAN else "")
            if topic == VIZ_PREDICTED_PATH:
                vehicle.predicted.log(PosesInFrame(timestamp=timestamp(msg.header.stamp), frame_id=msg.header.frame_id,
                                                   poses=[to_pose(p.pose) for p in msg.poses]), log_time=t)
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
