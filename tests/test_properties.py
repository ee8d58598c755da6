"""Property-based tests (hypothesis): no input crashes a core, and every bad one is rejected with
a message that names the field.

Scenario files: any leaf of a valid scenario replaced by any YAML value either still parses or stops
with a ScenarioError naming that field. Onboard: any plan is accepted only if it is flyable, else
rejected with its field named. Estimator: any reading, of any shape and value, is taken or counted as
rejected, and the filter state stays finite. Onboard navigation: any estimate is taken or refused.
"""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uav_model.scenario import ScenarioError, load_scenario, parse_scenario

pytestmark = pytest.mark.fast
PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

SHIPPED = {name: yaml.safe_load(Path(load_scenario(name).source).read_text())
           for name in ("nominal", "motor_fault", "low_battery")}

yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**9, 10**9) | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8)


def _leaves(node, path=()):
    """Every (path, value) of a nested mapping/list."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _leaves(v, (*path, i))
    yield path, node


@PROPERTY
@given(name=st.sampled_from(sorted(SHIPPED)), pick=st.integers(0, 10**6), value=yaml_values)
def test_a_scenario_with_any_field_replaced_parses_or_names_the_field(name, pick, value):
    data = copy.deepcopy(SHIPPED[name])
    paths = [p for p, _ in _leaves(data) if p]
    path = paths[pick % len(paths)]
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    try:
        parse_scenario(data, name)
    except ScenarioError as exc:
        named = [str(k) for k in path if isinstance(k, str)]
        assert any(k in str(exc) for k in named), (path, str(exc))


@PROPERTY
@given(st.dictionaries(st.text(max_size=8), yaml_values, max_size=6) | yaml_values)
def test_any_yaml_document_is_a_scenario_or_a_scenario_error(data):
    try:
        parse_scenario(data, "fuzz")
    except ScenarioError as exc:
        assert str(exc)


finite = st.floats(-1e3, 1e3)
anything = st.floats(allow_nan=True, allow_infinity=True)


@pytest.fixture(scope="module")
def airborne(params):
    from uav_sim_node.flight import Flight

    flight = Flight(load_scenario("motor_fault"), params, 1)
    while flight.time < 6.0:
        flight.step()
    return flight


@PROPERTY
@given(waypoints=st.lists(st.tuples(finite | anything, finite | anything, st.floats(-20, 200) | anything),
                          min_size=0, max_size=6),
       speed=st.floats(-5, 50) | anything, plan_id=st.integers(-5, 10**6), land=st.booleans())
def test_any_plan_is_flown_only_if_flyable_else_rejected_naming_the_field(airborne, params, waypoints, speed,
                                                                        plan_id, land):
    from uav_model.plan import REASON_COLLISION_RISK, Plan
    from uav_model.route_rules import CRUISE_SPEED
    from uav_sim_node.flight import MAX_ALTITUDE

    flight = copy.deepcopy(airborne)
    w = np.array(waypoints, dtype=float).reshape(-1, 3)
    event = flight.accept(Plan(plan_id, REASON_COLLISION_RISK, "fuzz", w, speed, land))
    if event.kind == "plan_accepted":
        city = flight.scenario.city
        assert plan_id > 0 and CRUISE_SPEED[0] <= speed <= CRUISE_SPEED[1] and len(w) >= 1 and np.all(np.isfinite(w))
        assert np.all(city.inside_bounds(w[:, :2])) and np.all((w[:, 2] >= 0) & (w[:, 2] <= MAX_ALTITUDE))
        assert np.all(city.clearance(w) >= params.frame.radius)
        flight.step()  # and it flies
    else:
        assert event.kind == "plan_rejected"
        assert any(f in event.detail for f in ("plan_id", "waypoints", "cruise_speed")), event.detail
        assert flight.plan.plan_id == airborne.plan.plan_id


def _readings():
    from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading

    vec = st.lists(finite | anything, min_size=0, max_size=9).map(lambda v: np.array(v, dtype=float))
    t = st.floats(0.0, 100.0) | anything
    return st.one_of(
        st.builds(ImuReading, t, vec, vec), st.builds(MagReading, t, vec), st.builds(GpsReading, t, vec, vec),
        st.builds(BatteryReading, t, finite | anything, finite | anything),
        st.builds(EscReading, t, vec, vec, vec))


@pytest.fixture(scope="module")
def running_estimator(params):
    """An estimator 3 s into a nominal flight, and the estimates it gave."""
    from estimator_node.estimator import Estimator, EstimatorConfig
    from estimator_node.health_record import HealthRecord
    from uav_sim_node.flight import Flight

    flight = Flight(load_scenario("nominal"), params, 2)
    estimator = Estimator(params, HealthRecord.new_vehicle(params),
                          EstimatorConfig(map_bounds=tuple(flight.scenario.city.bounds)))
    while flight.time < 3.0:
        flight.step()
        for r in flight.readings():
            estimator.ingest(r)
    return estimator


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(readings=st.lists(_readings(), min_size=1, max_size=25))
def test_any_reading_is_taken_or_counted_and_the_filter_stays_finite(running_estimator, readings):
    estimator = copy.deepcopy(running_estimator)
    before = sum(estimator.accepted.values()) + sum(estimator.rejected.values())
    for r in readings:
        estimator.ingest(r)
    assert sum(estimator.accepted.values()) + sum(estimator.rejected.values()) == before + len(readings)
    assert np.all(np.isfinite(estimator.nav.x)) and np.all(np.isfinite(estimator.nav.P))


@PROPERTY
@given(stamp=st.floats(-10, 100) | anything, position=st.lists(finite | anything, min_size=0, max_size=4),
       velocity=st.lists(finite | anything, min_size=0, max_size=4))
def test_any_navigation_estimate_is_taken_or_refused_with_a_reason(stamp, position, velocity):
    from uav_sim_node.navigation_solution import MAX_STAMP, NavigationSolution

    nav = NavigationSolution(0.005, 0.1)
    nav.push(0.0, np.zeros(3), np.zeros(3))
    reason = nav.push(stamp, np.array(position, dtype=float), np.array(velocity, dtype=float))
    ok = (len(position) == 3 and len(velocity) == 3 and np.isfinite(stamp) and 0.0 < stamp <= MAX_STAMP
          and np.all(np.isfinite(position)) and np.all(np.isfinite(velocity)))
    assert (reason == "") == ok, reason
    assert ok or any(f in reason for f in ("position", "velocity", "stamp")), reason
