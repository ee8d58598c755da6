"""The pictures of a flight as standard ROS messages, for RViz, Foxglove and a bag alike.

``visualization_msgs/MarkerArray`` draws the city (a box per building, to its height) and the landing
spots (a flat disc each); ``nav_msgs/Path`` draws a line of poses: the active plan's waypoints, the
flown path, the cloud's predicted mean path. The 95 % band of a prediction is a MarkerArray of
horizontal ellipses (``LINE_LIST``) around the mean, one every few records. Everything is in the map
frame, ENU, metres (REP-103). ROS messages only: the nodes publish what these build.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from uav_model.city import City
from uav_model.mission import LandingSpot

from .contract import MAP_FRAME
from .ros import stamp

BUILDING_COLOUR = ColorRGBA(r=0.55, g=0.6, b=0.68, a=0.85)
SPOT_COLOUR = ColorRGBA(r=0.2, g=0.75, b=0.3, a=0.9)
BAND_COLOUR = ColorRGBA(r=0.95, g=0.45, b=0.1, a=0.8)
SPOT_DIAMETER = 6.0   # drawn size of a landing spot [m]
SPOT_THICKNESS = 0.2  # [m]
ELLIPSE_SEGMENTS = 16


def _header(t: float) -> Header:
    return Header(stamp=stamp(t), frame_id=MAP_FRAME)


def city_markers(city: City, spots: tuple[LandingSpot, ...], t: float = 0.0) -> MarkerArray:
    """Buildings (namespace ``buildings``, id k: building k, text = its name) and landing spots
    (``landing_spots``)."""
    markers = []
    for k, ((x0, x1, y0, y1), h) in enumerate(zip(city.rectangles, city.heights)):
        m = Marker(header=_header(t), ns="buildings", id=k, type=Marker.CUBE, action=Marker.ADD,
                   color=BUILDING_COLOUR, text=city.names[k])
        m.pose.position.x, m.pose.position.y, m.pose.position.z = (x0 + x1) / 2, (y0 + y1) / 2, h / 2
        m.pose.orientation.w = 1.0
        m.scale.x, m.scale.y, m.scale.z = x1 - x0, y1 - y0, float(h)
        markers.append(m)
    for i, spot in enumerate(spots):
        m = Marker(header=_header(t), ns="landing_spots", id=i, type=Marker.CYLINDER, action=Marker.ADD,
                   color=SPOT_COLOUR, text=spot.name)
        m.pose.position.x, m.pose.position.y, m.pose.position.z = float(spot.xy[0]), float(spot.xy[1]), SPOT_THICKNESS / 2
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = SPOT_DIAMETER
        m.scale.z = SPOT_THICKNESS
        markers.append(m)
    return MarkerArray(markers=markers)


def pose_at(t: float, point) -> PoseStamped:
    """An upright pose at ``point`` (3,) [m], stamped ``t``."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = map(float, point)
    pose.orientation.w = 1.0
    return PoseStamped(header=_header(t), pose=pose)


def path(t: float, points: np.ndarray, times: np.ndarray | None = None) -> Path:
    """A Path through ``points`` (N, 3) [m], each pose stamped with ``times`` (N,) or ``t``."""
    points = np.asarray(points, dtype=float)
    stamps = np.full(len(points), t) if times is None else np.asarray(times, dtype=float)
    return Path(header=_header(t), poses=[pose_at(float(s), p) for s, p in zip(stamps, points)])


def band_markers(t: float, mean: np.ndarray, half_width: np.ndarray, every: int = 5) -> MarkerArray:
    """The prediction's 95 % band: at every ``every``-th record, the horizontal ellipse of semi-axes
    ``half_width`` (x, y) around ``mean``, as one LINE_LIST (namespace ``band``, id 0, replaced on each
    assessment)."""
    m = Marker(header=_header(t), ns="band", id=0, type=Marker.LINE_LIST, action=Marker.ADD, color=BAND_COLOUR)
    m.pose.orientation.w = 1.0
    m.scale.x = 0.15  # line width [m]
    angles = np.linspace(0.0, 2 * np.pi, ELLIPSE_SEGMENTS + 1)
    for c, w in zip(np.asarray(mean)[::every], np.asarray(half_width)[::every]):
        ring = [Point(x=float(c[0] + w[0] * np.cos(a)), y=float(c[1] + w[1] * np.sin(a)), z=float(c[2]))
                for a in angles]
        for a, b in zip(ring[:-1], ring[1:]):
            m.points += [a, b]
    return MarkerArray(markers=[m])
