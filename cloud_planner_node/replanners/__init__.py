"""Replanners by name: what the cloud does with an assessment above tau_fail (paper 5.4).

A replanner is a function of one :class:`ReplanRequest` (the belief, the active plan as it is flown and as
it was sent, the assessment that asked for a replan, when the new plan would take over, its id and seed)
that returns a :class:`Replanned` plan, or :class:`Kept` to send nothing, with the reason. The cloud's
``replanner`` parameter (config/cloud_planner.yaml) chooses one by name from :data:`REPLANNERS`:

- ``paper``: the paper's, Differential Evolution against a collision and the roadmap to a landing spot
  against the battery (``paper.py``);
- ``straight_to_spot``: the tutorial's toy, a straight line to the nearest landing spot (``straight_to_spot.py``).

To bring your own, copy ``_template.py`` to a module of this package and give it a name with
:func:`register`: every module here whose name does not begin with ``_`` is imported, and so registered,
when the cloud starts. A plan must pass the vehicle's own validation (``MissionAssessor.refusal``, the route rules
``uav_sim_node.flight.Flight.validate`` checks): the cloud holds back a plan the vehicle would refuse.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from uav_model.mission import THRESHOLD_DEFAULTS
from uav_model.plan import Plan

from ..assessor import MissionAssessor
from ..prediction import Belief, PlanReference, WindBelief
from ..prm import Roadmap
from ..registry import Registry
from ..risk import Assessment
from ..traffic import Traffic


@dataclass(frozen=True)
class ReplanRequest:
    """What a replanner is asked with."""

    assessor: MissionAssessor      # the mission, the vehicle model and the prediction, to score candidates
    roadmap: Roadmap               # the city's free space at flight altitude (prm.py)
    belief: Belief                 # the estimates the assessment started from
    wind: WindBelief
    plan: PlanReference            # the active plan as the vehicle flies it
    active: Plan                   # the active plan as it was sent (its waypoints, reason, planner)
    assessment: Assessment         # of the active plan: why a replan is asked for (its decision)
    t_apply: float                 # [s] when the new plan would take over
    plan_id: int                   # the new plan's id
    seed: int                      # of the replan's own predictions
    blocked: bool = False          # a fleet: the collision is with a vehicle at rest on the way; land clear of it
    traffic: Traffic | None = None  # a fleet: the other vehicles' predicted flights
    battery_policy: str = "route"  # PlannerConfig.battery_policy
    deterministic: bool = True     # PlannerConfig.deterministic_budget: a fixed search, not one sized to T_avail
    target: float = THRESHOLD_DEFAULTS["tau_safe"]  # the F_c^max a search may stop at (tau_safe, or the fleet's yield target)
    on_pad: bool = False           # the check before take-off: the answer to no safe plan is to stay, not to land elsewhere


@dataclass(frozen=True)
class Replanned:
    """A plan to send."""

    plan: Plan
    reference: PlanReference          # the plan as the vehicle will fly it
    assessment: Assessment            # of the new plan
    seconds: float                    # compute time of the replan
    summary: str                      # one line for the log
    scored: tuple[dict, ...] = ()     # under a risk budget: each candidate scored, its planner, f_mfail and cost


@dataclass(frozen=True)
class Kept:
    """Nothing to send: the active plan stays, for ``note``'s reason."""

    note: str


Replanner = Callable[[ReplanRequest], "Replanned | Kept"]
REPLANNERS: Registry[Replanner] = Registry("replanners")
register = REPLANNERS.register  # @register("name") makes a function the replanner of that name
REPLANNERS.discover(__name__, __path__)
