"""The shipped Foxglove layout: written from uav_view.layout.layout, naming only topics that exist."""
from __future__ import annotations

import json

import pytest

from uav_view import channels, layout
from uav_interfaces.contract import TOPICS, qualified, vehicle_places

pytestmark = pytest.mark.fast


def test_the_shipped_layout_is_the_one_the_code_writes(capsys):
    assert layout.main(["--check"]) == 0, capsys.readouterr().out


@pytest.mark.parametrize("names", [("uav1",), ("uav1", "uav2", "uav3")], ids=["alone", "fleet"])
def test_every_topic_of_the_layout_is_served_live_or_recorded_in_the_bag(names):
    fleet = len(names) > 1
    places = vehicle_places("/" if fleet else "/uav1", names)
    vehicles = [ns for ns, _ in places]
    served = {channels.SCENE, channels.TRANSFORMS, channels.EVENTS,
              *(channels.predicted_poses_channel(prefix) for _, prefix in places)}
    known = served | {qualified(v, name) for v in vehicles for name in TOPICS}
    data = json.loads(layout.layout(names, "/") if fleet else layout.LAYOUT_PATH.read_text())
    configs = data["configById"]
    named = set()
    for panel_id, config in configs.items():
        kind = panel_id.split("!")[0]
        if kind == "3D":
            named |= set(config["topics"])
        elif kind == "Plot":
            named |= {p["value"].split(".")[0] for p in config["paths"]}
        elif kind in ("RosOut", "DiagnosticSummary"):
            named.add(config["topicToRender"])
        elif kind == "RawMessages":
            named.add(config["topicPath"])
    assert named and named <= known, named - known
    assert served - {channels.TRANSFORMS} <= named  # shown; the 3D panel takes every transform on its own
    assert {qualified(v, "risk") for v in vehicles} <= named  # every vehicle's risk is plotted

    def panels(node) -> set[str]:
        return {node} if isinstance(node, str) else panels(node["first"]) | panels(node["second"])
    placed = panels(data["layout"]) | {t["layout"] for c in configs.values() for t in c.get("tabs", [])}
    assert placed == set(configs)  # every panel is placed once, in the mosaic or a tab
