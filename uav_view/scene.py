"""The graph's pictures as Foxglove's own schemas: markers, paths and replans to SceneEntity, stamps to
Timestamp (uav_interfaces.viz draws the ROS pictures these convert)."""
from __future__ import annotations

from foxglove.messages import (Color, CubePrimitive, CylinderPrimitive, LinePrimitive, LinePrimitiveLineType, Point3,
                               Pose, Quaternion, SceneEntity, TextPrimitive, Timestamp, Vector3)
from nav_msgs.msg import Path as PathMsg
from uav_msgs.msg import MissionPlan
from visualization_msgs.msg import Marker, MarkerArray

from uav_interfaces.contract import MAP_FRAME
from uav_interfaces.plan_codec import plan_from_msg
from uav_model.plan import REASON_NAMES

from uav_view.channels import REPLAN_COLOUR


def timestamp(stamp) -> Timestamp:
    return Timestamp(stamp.sec, stamp.nanosec)


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def to_pose(p) -> Pose:
    return Pose(position=Vector3(x=p.position.x, y=p.position.y, z=p.position.z),
                orientation=Quaternion(x=p.orientation.x, y=p.orientation.y, z=p.orientation.z, w=p.orientation.w))


def _colour(c) -> Color:
    return Color(r=c.r, g=c.g, b=c.b, a=c.a)


def marker_entities(markers: MarkerArray, prefix: str = "") -> list[SceneEntity]:
    """A SceneEntity per ROS marker (id ``<prefix>ns/id``): cubes, cylinders (as discs), line lists; a marker's
    text becomes a label above it."""
    entities = []
    for m in markers.markers:
        pose, size = to_pose(m.pose), Vector3(x=m.scale.x, y=m.scale.y, z=m.scale.z)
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
        entities.append(SceneEntity(timestamp=timestamp(m.header.stamp), frame_id=m.header.frame_id or MAP_FRAME,
                                    id=f"{prefix}{m.ns}/{m.id}", **kwargs))
    return entities


def _upright(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Pose:
    """An unrotated pose at (x, y, z); at the origin, for primitives whose points are already in the frame."""
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))


def rgb(hex_colour: str) -> Color:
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
                         color=rgb(REPLAN_COLOUR))
    x, y, z = (float(v) for v in plan.waypoints[-1])
    label = TextPrimitive(pose=_upright(x, y, z + 2.0),
                          billboard=True, font_size=14.0, scale_invariant=True, color=rgb(REPLAN_COLOUR),
                          text=f"{prefix.replace('/', ': ')}plan {plan.plan_id}: {plan.planner}, "
                               f"{REASON_NAMES.get(plan.reason, plan.reason)}")
    return SceneEntity(timestamp=timestamp(msg.header.stamp), frame_id=msg.header.frame_id or MAP_FRAME,
                       id=replan_id(plan.plan_id, prefix), lines=[line], texts=[label])


def path_entity(path: PathMsg, entity_id: str, colour: Color) -> SceneEntity:
    """A ROS Path as one line strip."""
    points = [Point3(x=p.pose.position.x, y=p.pose.position.y, z=p.pose.position.z) for p in path.poses]
    line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=3.0, scale_invariant=True, points=points,
                         color=colour, pose=_upright())
    return SceneEntity(timestamp=timestamp(path.header.stamp), frame_id=path.header.frame_id or MAP_FRAME, id=entity_id,
                       lines=[line])
