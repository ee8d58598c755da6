"""The live view: a running mission served to Foxglove or Lichtblick over the Foxglove WebSocket protocol.

``run_mission.py --view [PORT]`` adds a :class:`uav_view.node.LiveViewNode` to the runner. It serves on 127.0.0.1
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
bridged under its namespace. :func:`uav_view.layout.layout` writes the panels for any set of vehicles; a fleet's run writes
its own beside the bag (``DIR/foxglove_layout.json``).

Every message is logged at its sim time, so Foxglove's timeline is the flight's. The node only listens:
it is no lock-step peer and publishes nothing on the graph, so a flight with the view is the flight
without it (tests/integration/test_mission_graph.py).
"""
