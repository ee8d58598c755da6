"""A template for a risk metric of your own: copy this file to ``cloud_planner_node/risk_metrics/<name>.py``,
give it its name in ``register``, and choose it with the cloud's parameter ``risk_metric: <name>``.

The metric takes what :func:`cloud_planner_node.risk.assess` takes and returns the same
:class:`~cloud_planner_node.risk.Assessment`, so the cloud decides on it as on the paper's: it replans when
``f_mfail`` exceeds tau_fail, and its replanners search for plans that bring it under tau_safe. The sketch
computes its own collision risk per record from the samples and hands it, with the paper's battery risk, to
:func:`cloud_planner_node.risk.judged`, which derives F_c^max, f_mfail, the decision and T_avail as eq 16, 20 and
28 do.
"""
from __future__ import annotations

import numpy as np

from ..prediction import Prediction
from ..risk import Assessment, Thresholds, battery_risk, judged
from . import register


@register("my_metric")  # the name the parameter chooses it by
def my_metric(prediction: Prediction, city, thresholds: Thresholds, cutoff_voltage: float, vertex: bool = False,
              plan: int | None = None, traffic: np.ndarray | None = None) -> Assessment:
    records = len(prediction.times)
    fc = np.zeros(records)               # your collision risk at each record, in [0, 1]
    building = np.full(records, -1)      # the building that sets it, -1 where none does
    frul = battery_risk(prediction, thresholds.soc_floor, cutoff_voltage, plan)
    return judged(prediction, thresholds, fc, building, frul, float(fc.mean()), int(fc.argmax()),
                  np.full(records, -1), plan)
