"""Risk metrics by name: how the cloud turns a prediction into the risks it decides on (paper 5.3).

A risk metric is a function with :func:`cloud_planner_node.risk.assess`'s arguments (the prediction, the city,
the thresholds, the pack's cut-off voltage, whether D is the closest vertex's, which plan's samples, the
probabilities against other vehicles) that returns an :class:`~cloud_planner_node.risk.Assessment`: the
profiles F_c(n) and F_rul(n), their maxima, f_mfail (eq 16), T_avail (eq 28) and the decision. The cloud's
``risk_metric`` parameter (config/cloud_planner.yaml) chooses one by name from :data:`RISK_METRICS`:

- ``paper``: the paper's, eq 16-24 (``paper.py``).

To bring your own (a CVaR of the clearance instead of the probability of coming within dsafe, say), copy
``_template.py`` to a module of this package and give it a name with :func:`register`: every module here
whose name does not begin with ``_`` is imported, and so registered, when the cloud starts.
"""
from __future__ import annotations

from collections.abc import Callable

from ..registry import Registry
from ..risk import Assessment

RiskMetric = Callable[..., Assessment]
RISK_METRICS: Registry[RiskMetric] = Registry("risk metrics")
register = RISK_METRICS.register  # @register("name") makes a function the risk metric of that name
RISK_METRICS.discover(__name__, __path__)
