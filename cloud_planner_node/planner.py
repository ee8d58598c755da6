"""The cloud's decision loop (paper 5.4), free of ROS: when to assess the active plan, and what to send.

An assessment is due every ``period`` seconds of sim time and at once when the plan becomes active or a
motor fault is reported. One due at sim time D uses the newest estimates stamped at or before D and runs
once the clock has passed D + ``input_delay`` (so that they have arrived whatever the transport did), and
never while a plan sent is not yet active, unless it has not been reported active ``plan_timeout`` after
it was sent: then it is presumed lost on the link and the assessment goes on (plan ids keep rising, so a
late copy can never replace a newer plan). While the newest estimate is older than ``stale_after`` the
link is taken to be down and nothing is assessed; the loop resumes with the first fresh estimate. Above tau_fail it replans (``replan``): against the collision
by Differential Evolution (collision_replan), against the battery by the roadmap to the nearest landing
spot (battery_replan), or by the replanner the ``replanner`` parameter names (cloud_planner_node.replanners); the
new plan takes over ``plan_delay`` after it is sent, if the vehicle's own route rules let it fly it
(MissionAssessor.refusal) and its battery failsafe (failsafe.failsafe_refusal, at the tier the onboard charge
will have latched at the take-over: the estimate's, or a higher one most of the active plan's samples latch
by then, Prediction.tier_by) let it fly it: a plan the vehicle would refuse is held back and counted,
whatever replanner made it, and once the failsafe lands the vehicle nothing is replanned. The node
(cloud_planner_node.node) and the direct loop of the campaign (uav_direct.loop) both drive this class.
"""
from __future__ import annotations

import bisect
import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from uav_interfaces.contract import CLOUD_LATENCY
from uav_model.failsafe import failsafe_refusal, latched_tier
from uav_model.flight_rules import TIER_LAND
from uav_model.parameters import parameter
from uav_model.plan import Plan

from .assessor import MissionAssessor
from .battery_replan import POLICIES
from .prediction import Belief, PlanReference, Prediction, WindBelief
from .prm import Roadmap
from .replanners import REPLANNERS, Kept, Replanned, ReplanRequest
from .risk import REPLAN_COLLISION, Assessment
from .traffic import Traffic, at_rest_by


class StampedHistory:
    """The last ``keep`` items of one estimate stream by stamp: the newest at or before a due time."""

    def __init__(self, keep: int = 400):  # 8 s of odometry at 50 Hz
        self.stamps: list[float] = []
        self.items: list = []
        self.keep = keep

    def add(self, t: float, item) -> None:
        """Keep ``item`` stamped ``t``; one not newer than the last is dropped."""
        if self.stamps and t <= self.stamps[-1]:
            return
        self.stamps.append(t)
        self.items.append(item)
        if len(self.stamps) > self.keep:
            del self.stamps[0], self.items[0]

    def at(self, t: float):
        """The newest item stamped at or before ``t``, or None."""
        i = bisect.bisect_right(self.stamps, t + 1e-9)
        return self.items[i - 1] if i else None


@dataclass(frozen=True)
class PlannerConfig:
    period: float = parameter(5.0, "time between assessments", "s", low=0.05, high=600.0)
    input_delay: float = parameter(0.5, "wait after a due time for its estimates to arrive", "s", low=0.0, high=60.0)
    plan_delay: float = parameter(CLOUD_LATENCY, "take-over of a plan after sending it (the vehicle's "
                                                 "lock-step window of the cloud)", "s", low=0.0, high=60.0)
    seed: int = parameter(0, "seed of the predictions and replans", low=0, high=2**31 - 1)
    replan: bool = parameter(True, "replan above tau_fail; false: assess and never act (--no-replan)")
    deterministic_budget: bool = parameter(True, "DE runs a fixed number of generations instead of sizing them "
                                                 "to T_avail (reproducible runs)")
    plan_timeout: float = parameter(5.0, "a plan not reported active this long after sending is presumed lost",
                                    "s", low=0.1, high=600.0)
    stale_after: float = parameter(10.0, "an estimate older than this is not assessed: the link is down", "s",
                                   low=0.1, high=600.0)
    battery_policy: str = parameter("route", "where a battery replan lands: route, fly on along the route as far "
                                             "as the pack keeps the SoC floor, then divert; nearest, the paper's "
                                             "nearest spot from where it takes over (battery_replan)",
                                    choices=POLICIES)
    replanner: str = parameter("paper", "what answers an assessment above tau_fail, by name (cloud_planner_node/"
                                        "replanners): paper, DE against a collision and the roadmap to a "
                                        "landing spot against the battery", choices=tuple(sorted(REPLANNERS)))
    check_before_takeoff: bool = parameter(True, "under a risk budget, assess the mission on the pad and answer "
                                                 "before take-off: clear it, send a safer route, or hold the "
                                                 "vehicle on the pad (not_flown); the vehicle waits for the answer")
    pad_position_sd: float = parameter(1.5, "on the pad the cloud assesses once the estimate's horizontal position "
                                            "sd is at most this: the navigation filter has converged, as an "
                                            "autopilot's pre-arm check asks (the vehicle waits on the pad)", "m",
                                       low=0.01, high=100.0)
    yield_target: float = parameter(0.05, "the F_c^max down to which a DE replan that gives way to another vehicle "
                                          "searches (its DE target; tau_safe against buildings alone)", low=0.0,
                                    high=1.0)


PAD_RETRY = 0.1  # [s] on the pad, before the first answer: how soon an assessment without estimates is tried again


@dataclass(frozen=True)
class Clearance:
    """The answer to the check before take-off: take off on the plan assessed, or stay on the pad."""

    cleared: bool
    f_mfail: float
    reason: str = ""  # why the vehicle is held


@dataclass(frozen=True)
class Decision:
    belief_time: float
    assessment: Assessment | None     # None: the assessment failed (``error``)
    seconds: float
    replanned: Replanned | None = None
    note: str = ""                    # why a replan was not sent
    error: str = ""
    held: bool = False                # a collision risk left to the other vehicle, which gives way (a fleet)
    clearance: Clearance | None = None  # the answer on the pad, when it is not a safer route (``replanned``)


class CloudPlanner:
    def __init__(self, assessor: MissionAssessor, roadmap: Roadmap, config: PlannerConfig = PlannerConfig()):
        self.assessor = assessor
        self.roadmap = roadmap
        self.config = config
        self.next_due = 0.0
        self.pending_plan: int | None = None  # id of a plan sent and not yet reported active
        self.pending_since = 0.0
        self.last_sent = 0
        self.lost_plans = 0
        self.active_plan: Plan | None = None
        self.plan: PlanReference | None = None
        self.sent: PlanReference | None = None  # the plan sent and not yet reported active, as it will be flown
        self.assessments = 0
        self.failures = 0
        self.stale = 0
        self.unflyable = 0  # replans held back because the vehicle would refuse them
        self.on_pad = config.check_before_takeoff and assessor.budget > 0  # the vehicle waits for the first answer
        self._faults: tuple[bool, ...] = ()

    # -- what the vehicle reports ----------------------------------------------------------------------
    def activate(self, plan: Plan, start: float, stamp: float) -> bool:
        """``plan`` became active at ``stamp``, its reference started at ``start``: rebuilt as the vehicle did
        (from the old reference's speed). True when that brought the next assessment forward. The vehicle
        repeats its announcement (contract.ANNOUNCE_RATE); a repeat of the active plan changes nothing."""
        a, flown = self.active_plan, self.plan
        if a is not None and flown is not None and (plan.plan_id, plan.reason, start) == (a.plan_id, a.reason, flown.t0):
            return False
        v_start = 0.0
        if self.plan is not None:
            v_start = float(np.linalg.norm(self.plan.trajectory.sample(np.array([start - self.plan.t0]))[1][0]))
        self.active_plan = plan
        self.plan = self.assessor.reference(plan, start, v_start)
        if self.pending_plan is not None and plan.plan_id >= self.pending_plan:
            self.pending_plan = self.sent = None
        return self.due_now(stamp)

    def health_reported(self, t: float, motor_fault) -> bool:
        """A health estimate at ``t``; a new set of faulty motors brings the next assessment forward (True)."""
        faults, changed = tuple(bool(f) for f in motor_fault), False
        if faults != self._faults and any(faults):
            changed = self.due_now(t)
        self._faults = faults
        return changed

    def rejected(self, plan_id: int) -> bool:
        """The vehicle rejected ``plan_id``; True when it was the plan this planner is waiting for."""
        if plan_id != self.pending_plan:
            return False
        self.pending_plan = self.sent = None
        return True

    def start_at(self, t: float) -> None:
        """The schedule begins at ``t``: a cloud (re)started mid-mission does not work off the dues it missed."""
        self.next_due = max(self.next_due, t)

    def no_estimates(self, due: float) -> None:
        """The assessment due at ``due`` found no estimates: on the pad, before the first answer, it is tried
        again ``PAD_RETRY`` later, so that the vehicle waits no longer than the estimator takes to start."""
        if self.on_pad:
            self.next_due = min(self.next_due, due + PAD_RETRY)

    def due_now(self, t: float) -> bool:
        """Bring the next assessment forward to ``t``; False when one is due by then anyway."""
        if t >= self.next_due:
            return False
        self.next_due = t
        return True

    def due(self, now: float) -> float | None:
        """The due time of an assessment that may run at ``now`` (and the next one scheduled), or None."""
        if self.pending_plan is not None and now >= self.pending_since + self.config.plan_timeout:
            self.pending_plan = self.sent = None
            self.lost_plans += 1
        if now < self.next_due + self.config.input_delay or self.pending_plan is not None:
            return None
        due = self.next_due
        self.next_due = due + self.config.period
        return due

    # -- assessment and replanning -----------------------------------------------------------------------
    @property
    def intended(self) -> PlanReference | None:
        """The plan the vehicle is about to fly: the one sent, until it is reported active, else the active one."""
        return self.sent or self.plan

    def prediction_request(self, belief: Belief, wind: WindBelief) -> tuple:
        """The arguments of ``Predictor.predict`` for the prediction the next assessment from ``belief`` makes
        of the intended plan (its seed and samples): what :meth:`predict` runs here, and a fleet's round may
        run elsewhere (cloud_planner_node.distributed)."""
        return belief, wind, [self.intended], self.assessor.config.samples, self.config.seed + self.assessments

    def at_rest(self, belief: Belief) -> Prediction:
        """The vehicle at rest where ``belief`` has it (its flight has ended), as the others see it."""
        return self.assessor.predictor.at_rest(belief, self.assessor.config.samples, self.config.seed)

    def predict(self, belief: Belief, wind: WindBelief) -> Prediction:
        """That prediction, here: what the other vehicles of a fleet see of this one
        (cloud_planner_node.fleet_planner)."""
        return self.assessor.predictor.predict(*self.prediction_request(belief, wind))

    def unconverged_on_pad(self, belief: Belief) -> float | None:
        """On the pad, before the first answer: the estimate's horizontal position sd while it is over
        ``pad_position_sd`` (the filter has not converged, so nothing is assessed yet), else None."""
        if not self.on_pad:
            return None
        sd = float(np.sqrt(np.linalg.eigvalsh(belief.position_cov[:2, :2]).max()))
        return sd if sd > self.config.pad_position_sd else None

    def stale_at(self, belief: Belief, now: float) -> bool:
        """Whether ``belief`` is too old at ``now`` to assess (``stale_after``: the link is down)."""
        return now - belief.t > self.config.stale_after

    def decide(self, belief: Belief, wind: WindBelief, now: float, traffic: Traffic | None = None,
               prediction: Prediction | None = None, gives_way: tuple[bool, ...] = (),
               predicted_in: float = 0.0) -> Decision:
        """Assess the active plan from ``belief`` and, above tau_fail, replan (``now``: the sim time).

        In a fleet, ``traffic`` holds the other vehicles' predicted flights, ``prediction`` this one's
        (:meth:`predict`, so that it is not flown twice; made in ``predicted_in`` seconds, which the
        decision's compute time counts) and ``gives_way`` whether this vehicle yields to each of them: a
        collision risk with a vehicle it does not yield to is left to that one to resolve.
        """
        plan, active = self.plan, self.active_plan
        if plan is None or active is None:  # the node and the direct loop ask only once a plan is active
            return Decision(belief.t, None, 0.0, error="no active plan to assess")
        if self.stale_at(belief, now):
            self.stale += 1
            return Decision(belief.t, None, 0.0, note=f"newest estimate {now - belief.t:.1f} s old (link down?): "
                                                      f"not assessed ({self.stale} so far)")
        if (sd := self.unconverged_on_pad(belief)) is not None:
            self.next_due = min(self.next_due, belief.t + PAD_RETRY)
            return Decision(belief.t, None, 0.0, note=f"on the pad: the estimate's position sd {sd:.2f} m is over "
                                                      f"{self.config.pad_position_sd:g} m, not yet assessed")
        try:
            if prediction is None:
                result, prediction, seconds = self.assessor.assess(belief, wind, plan,
                                                                   self.config.seed + self.assessments, traffic=traffic)
            else:
                t0 = time.perf_counter()
                result = self.assessor.judge(prediction, plan, traffic=traffic)
                seconds = predicted_in + time.perf_counter() - t0
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:  # a bad belief must not stop the cloud
            self.failures += 1
            return Decision(belief.t, None, 0.0, error=repr(exc))
        self.assessments += 1
        on_pad, self.on_pad = self.on_pad, False
        cleared = Clearance(True, result.f_mfail) if on_pad else None
        if not (self.config.replan and result.decision):
            return Decision(belief.t, result, seconds, clearance=cleared)
        take_over = now + self.config.plan_delay
        tier = max(latched_tier(belief.onboard_soc, self.assessor.params.failsafe), prediction.tier_by(take_over))
        if tier == TIER_LAND:  # the vehicle lands where it is and takes no plan (failsafe.failsafe_refusal)
            return Decision(belief.t, result, seconds, note=f"the onboard failsafe lands the vehicle by the take-over "
                                                            f"at {take_over:.2f} s (onboard SoC "
                                                            f"{belief.onboard_soc:.3f} at {belief.t:.2f} s): no plan "
                                                            f"would be flown")
        other, blocked = result.fc_max_vehicle, False
        against = traffic.names[other] if traffic is not None and other >= 0 else ""
        if result.decision == REPLAN_COLLISION and traffic is not None and other >= 0:
            # a vehicle predicted at rest where the risk is cannot move: the one still flying gives way, and
            # no waypoint the DE moves clears a vehicle on the goal, so it lands at a spot clear of it instead
            theirs = at_rest_by(traffic.predictions[other], result.fc_max_time)
            mine = prediction is not None and at_rest_by(prediction, result.fc_max_time)
            blocked = theirs and not mine
            holds = mine and not theirs or not blocked and not gives_way[other]  # the other vehicle acts
            if holds:
                return Decision(belief.t, result, seconds, note=f"F_c^max {result.fc_max:.3f} against "
                                                                f"{against}, which gives way: course held",
                                held=True, clearance=cleared)
        plan_id = max(plan.plan_id, self.last_sent) + 1
        seed = self.config.seed + 1000 * plan_id
        target = self.config.yield_target if other >= 0 else self.assessor.thresholds.tau_safe
        request = ReplanRequest(self.assessor, self.roadmap, belief, wind, plan, active, result,
                                take_over, plan_id, seed, blocked, traffic,
                                self.config.battery_policy, self.config.deterministic_budget, target, on_pad)
        done = REPLANNERS[self.config.replanner](request)
        if isinstance(done, Kept):
            return self._on_pad(Decision(belief.t, result, seconds, note=done.note), on_pad)
        refusal = (self.assessor.refusal(done.plan.waypoints, done.plan.cruise_speed)
                   or failsafe_refusal(tier, done.plan))
        if refusal:  # whatever the replanner: the vehicle's own checks first
            self.unflyable += 1
            return self._on_pad(Decision(belief.t, result, seconds,
                                         note=f"{done.summary}; not sent, the vehicle would refuse it: "
                                              f"{' '.join(refusal)} ({self.unflyable} so far)"), on_pad)
        if on_pad and done.assessment.f_mfail > self.assessor.thresholds.tau_fail:
            return self._on_pad(Decision(belief.t, result, seconds, note=f"{done.summary}; over the budget, not "
                                                                          f"flown"), on_pad)
        self.pending_plan, self.pending_since, self.last_sent, self.sent = plan_id, now, plan_id, done.reference
        return Decision(belief.t, result, seconds, done)

    def _on_pad(self, d: Decision, on_pad: bool) -> Decision:
        """``d``, a decision that sends no plan, with the vehicle held on the pad when it was the answer to the
        check before take-off: no plan found within the budget."""
        if not on_pad or d.assessment is None:
            return d
        reason = (f"f_mfail {d.assessment.f_mfail:.3f} over the risk budget {self.assessor.budget:g}, and no plan "
                  f"found within it: {d.note}")
        return dataclasses.replace(d, clearance=Clearance(False, d.assessment.f_mfail, reason))
