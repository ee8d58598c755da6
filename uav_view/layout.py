"""The shipped Foxglove layout (``config/foxglove_layout.json``), written for any set of vehicles.

``python3 -m uav_view.layout`` rewrites the shipped file after a change (``--check``: exit 1 while it differs);
a fleet's run writes its own beside the bag.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from uav_interfaces.contract import (DIAGNOSTICS, ESTIMATE_BATTERY, ESTIMATE_ODOMETRY, MAP_FRAME, NAMESPACE, RISK,
                                     STATUS, TRUTH_FRAME, TRUTH_ODOMETRY, VIZ_CITY, VIZ_PREDICTED_PATH, VIZ_PREDICTION_BAND, qualified,
                                     vehicle_id, vehicle_places)
from uav_model.mission import DEFAULT_NAME
from uav_setup.cli import OneLineParser

from uav_view.channels import EVENTS, PATH_COLOURS, SCENE, predicted_poses_channel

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
    predicted = PATH_COLOURS[VIZ_PREDICTED_PATH]
    scene: dict[str, Any] = {SCENE: L.BaseRendererSceneUpdateTopicSettings(visible=True),
             VIZ_CITY.name: L.BaseRendererRosMarkerTopicSettings(visible=True)}
    for vehicle, prefix in places:
        def ns(name: str) -> str:
            return qualified(vehicle, name)
        scene |= {predicted_poses_channel(prefix): L.BaseRendererPosesTopicSettings(
                      visible=True, type="line", line_width=0.3, gradient=(predicted, predicted)),
                  ns(VIZ_PREDICTION_BAND.name): L.BaseRendererRosMarkerTopicSettings(visible=True),
                  ns(ESTIMATE_ODOMETRY.name): L.BaseRendererPoseTopicSettings(visible=True, type="arrow",
                                                                           color="#1f6feb", show_covariance=True),
                  ns(TRUTH_ODOMETRY.name): L.BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#2da44e")}
        for topic, colour in PATH_COLOURS.items():
            scene[ns(topic.name)] = L.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.3,
                                                               gradient=(colour, colour))
    follow: dict[str, Any] = ({} if fleet else
              {"follow_tf": TRUTH_FRAME, "follow_mode": "follow-position"})  # a fleet's view holds the city still
    three_d = L.ThreeDeePanel(title="city", config=L.ThreeDeeConfig(
        topics=scene, fixed_frame=MAP_FRAME, **follow,
        camera_state=L.ThreeDeeCameraState(distance=180.0 * (1.5 if fleet else 1.0), perspective=True, phi=50.0,
                                           target_offset=(0.0, 0.0, 0.0), theta_offset=45.0)))
    first = qualified(vehicles[0], "")
    if fleet:
        fields = [(qualified(v, RISK.name), "f_mfail", f"{vehicle_id(v)} f_mfail (eq 16)") for v in vehicles]
        socs = [(qualified(v, ESTIMATE_BATTERY.name), f"{vehicle_id(v)} SoC (estimate)") for v in vehicles]
    else:
        fields = [(qualified(first, RISK.name), field, label)
                  for field, label in (("f_mfail", "f_mfail (eq 16)"), ("fc_max", "F_c (eq 20)"),
                                       ("frul_max", "F_rul (eq 24)"))]
        socs = [(qualified(first, ESTIMATE_BATTERY.name), "SoC (estimate)")]
    risk = L.PlotPanel(title="risk of the active plan" + ("s" if fleet else ""), config=L.PlotConfig(paths=[
        L.PlotSeries(value=f"{topic}.{field}", label=label, timestamp_method="headerStamp", enabled=True)
        for topic, field, label in fields], min_y_value=0.0, max_y_value=1.0, show_legend=True))
    charge = L.PlotPanel(title="state of charge", config=L.PlotConfig(paths=[
        L.PlotSeries(value=f"{topic}.soc", label=label, timestamp_method="headerStamp", enabled=True)
        for topic, label in socs], show_legend=True))
    events = L.LogPanel(title="events", config=L.LogConfig(topic_to_render=EVENTS))
    status = L.RawMessagesPanel(title="last event (bag)", config=L.RawMessagesConfig(
        topic_path=qualified(first, STATUS.name)))
    diagnostics = L.DiagnosticsSummaryPanel(config=L.DiagnosticsSummaryConfig(topic_to_render=DIAGNOSTICS.name))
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
        print(f"differs: {LAYOUT_PATH} (python3 -m uav_view.layout)")
        return 1
    LAYOUT_PATH.write_text(text)
    print(f"wrote: {LAYOUT_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
