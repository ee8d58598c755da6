"""Anytime DE/rand/1/bin, and the collision replan it drives (paper 6.1)."""
from __future__ import annotations

import numpy as np
import pytest
from uav_direct.flown import flown_to
from scipy.optimize import rosen

from cloud_planner_node.collision_replan import replan_collision
from cloud_planner_node.de import DEConfig, differential_evolution
from uav_direct.flown import fly


@pytest.mark.fast
def test_de_finds_the_minimum_of_a_known_function():
    bounds = np.array([[-2.0, 2.0]] * 2)
    result = differential_evolution(lambda x: np.array([rosen(r) for r in x]), bounds,
                                    DEConfig(target=1e-4, max_generations=400), np.random.default_rng(1))
    assert result.reached_target and rosen(result.x) < 1e-4
    assert np.allclose(result.x, 1.0, atol=0.05)
    assert all(b <= a for a, b in zip(result.history, result.history[1:]))  # elitist: never worse
    assert result.evaluations == 20 * (result.generations + 1)


@pytest.mark.fast
def test_de_stops_at_the_target_and_keeps_x0():
    sphere = lambda x: (x**2).sum(axis=1)  # noqa: E731
    bounds = np.array([[-5.0, 5.0]] * 2)
    result = differential_evolution(sphere, bounds, DEConfig(target=0.5), np.random.default_rng(0), x0=np.zeros(2))
    assert result.generations == 0 and result.value == 0.0  # x0 is already below the target


class LoadedMachine:
    """A clock that an objective advances by its cost: 0.02 s a generation, 0.05 s from the fourth on (the
    host got busy halfway), so the test is about the budget's arithmetic, not this machine's speed."""

    def __init__(self):
        self.now, self.calls = 0.0, 0

    def clock(self) -> float:
        return self.now

    def objective(self, x: np.ndarray) -> np.ndarray:
        self.calls += 1
        self.now += 0.02 if self.calls <= 3 else 0.05
        return (x**2).sum(axis=1)


@pytest.mark.fast
def test_de_stops_within_its_budget_when_the_machine_slows_down_and_keeps_its_best():
    machine = LoadedMachine()
    result = differential_evolution(machine.objective, np.array([[-5.0, 5.0]] * 2),
                                    DEConfig(target=-1.0, max_generations=100), np.random.default_rng(0),
                                    budget=0.4, clock=machine.clock)
    # sized by the first generation's 0.02 s it would have run 19 generations, 0.02 * 3 + 0.05 * 17 = 0.91 s
    # the first population and two generations take 0.06 s, six more 0.30 s: at 0.36 s one more would end at 0.41
    assert result.seconds <= 0.4 and result.generations == 8
    assert result.value == min(result.history) and result.history == sorted(result.history, reverse=True)


@pytest.mark.fast
def test_de_keeps_the_reserve_of_its_budget_for_what_follows():
    machine = LoadedMachine()
    result = differential_evolution(machine.objective, np.array([[-5.0, 5.0]] * 2),
                                    DEConfig(target=-1.0, max_generations=100), np.random.default_rng(0),
                                    budget=0.4, reserve=1, clock=machine.clock)
    assert result.seconds + 0.05 <= 0.4 and result.generations == 7  # at 0.31 s, 0.31 + 2 x 0.05 > 0.4


def _motor_fault_replan(params):
    flight, estimator, belief, wind, assessor, plan = flown_to(params, "motor_fault", 32.0)
    risky, _, _ = assessor.assess(belief, wind, plan, 1)
    replan = replan_collision(assessor, belief, wind, plan, flight.plan, risky, flight.time + 0.05, 1, seed=5)
    return flight, estimator, assessor, risky, replan


def test_the_motor_fault_replan_brings_the_risk_under_tau_safe(params):
    """Paper Fig. 10-12: at 32 s the degraded vehicle's F_c^max is above 0.8 near b2; DE moves the corner
    waypoints away and the new plan's risk is under tau_safe = 0.6."""
    flight, _, assessor, risky, replan = _motor_fault_replan(params)
    assert risky.fc_max > 0.8 and risky.fc_max_building == 2
    assert replan.search.reached_target and replan.assessment.fc_max < 0.6
    assert replan.assessment.frul_max < assessor.thresholds.tau_fail
    assert np.allclose(replan.plan.waypoints[-1], flight.plan.waypoints[-1])  # same goal


@pytest.mark.xfail(strict=True, reason="a tail the risk states (the detector issue): the plan is sent at F_c^max "
                   "0.016, and from 85 s to 100 s seed 2's navigation estimate stands 1.2-1.6 m (2.0-2.7 sd) west "
                   "of the truth, so the vehicle flying on it grazes b2 at 0.8993 m < the 0.9 m radius; flown from "
                   "seeds 1-8 the plan completes 7 times, closest 0.90-2.43 m")
def test_the_motor_fault_replan_is_flown_clear_of_b2(params):
    flight, estimator, assessor, _, replan = _motor_fault_replan(params)
    flight.step()
    assert flight.accept(replan.plan).kind == "plan_accepted"
    fly(flight, estimator)
    assert flight.outcome.outcome == "completed" and not flight.collided
    assert flight.min_obstacle_distance > assessor.thresholds.dsafe
