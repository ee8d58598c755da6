"""The pictures as ROS messages: the city's boxes and spots, paths, the prediction's band."""
from __future__ import annotations

import numpy as np
import pytest

from uav_model.scenario import load_scenario

pytestmark = pytest.mark.fast


def test_the_city_is_a_box_per_building_to_its_height_and_a_disc_per_landing_spot():
    from visualization_msgs.msg import Marker

    from uav_interfaces.viz import city_markers

    scenario = load_scenario("nominal")
    city = scenario.city
    markers = city_markers(city, scenario.landing_spots).markers
    boxes = [m for m in markers if m.ns == "buildings"]
    discs = [m for m in markers if m.ns == "landing_spots"]
    assert len(boxes) == len(city.heights) and len(discs) == len(scenario.landing_spots)
    for m, (x0, x1, y0, y1), h in zip(boxes, city.rectangles, city.heights):
        assert m.type == Marker.CUBE and m.header.frame_id == "map"
        assert (m.pose.position.x - m.scale.x / 2, m.pose.position.x + m.scale.x / 2) == pytest.approx((x0, x1))
        assert (m.pose.position.y - m.scale.y / 2, m.pose.position.y + m.scale.y / 2) == pytest.approx((y0, y1))
        assert m.pose.position.z + m.scale.z / 2 == pytest.approx(h) and m.pose.position.z - m.scale.z / 2 == 0.0
    assert [m.text for m in discs] == [s.name for s in scenario.landing_spots]
    assert len({(m.ns, m.id) for m in markers}) == len(markers)  # no marker replaces another


def test_a_path_and_a_band_are_drawn_through_the_points_they_are_given():
    from uav_interfaces.viz import ELLIPSE_SEGMENTS, band_markers, path

    points = np.array([[0.0, 0.0, 10.0], [5.0, 1.0, 10.0], [10.0, 2.0, 11.0]])
    p = path(3.0, points, np.array([3.0, 4.0, 5.0]))
    assert [(q.pose.position.x, q.pose.position.y, q.pose.position.z) for q in p.poses] == [tuple(r) for r in points]
    assert [q.header.stamp.sec for q in p.poses] == [3, 4, 5] and p.header.frame_id == "map"
    band = band_markers(3.0, points, np.array([[1.0, 2.0, 0.5]] * 3), every=2).markers[0]
    assert len(band.points) == 2 * 2 * ELLIPSE_SEGMENTS  # two rings (records 0 and 2), a segment = 2 points
    xs = [q.x for q in band.points[:2 * ELLIPSE_SEGMENTS]]
    ys = [q.y for q in band.points[:2 * ELLIPSE_SEGMENTS]]
    assert (min(xs), max(xs)) == pytest.approx((-1.0, 1.0)) and max(ys) == pytest.approx(2.0, abs=0.05)
