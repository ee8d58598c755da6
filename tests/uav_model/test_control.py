"""The position loop of Fig. 2 against the wind: its integral, its anti-windup, the tilt limit the thrust margin
gives, and the airframe file that holds a route in wind (uav_model/control.py, uav_model/airframe.py)."""
from __future__ import annotations

import numpy as np
import pytest

from uav_model.airframe import DEFAULT_PARAMS, load_params
from uav_model.control import CascadedController
from uav_model.vehicle import VehicleState

pytestmark = pytest.mark.fast
WIND_PARAMS = DEFAULT_PARAMS.with_name("tarot_t18_wind.yaml")


def test_a_file_may_start_from_another_and_set_only_what_differs(tmp_path):
    (tmp_path / "base.yaml").write_text(DEFAULT_PARAMS.read_text())
    (tmp_path / "mine.yaml").write_text("base: base.yaml\ncontrol: {position_ki: 0.3}\n")
    base, mine = load_params(tmp_path / "base.yaml"), load_params(tmp_path / "mine.yaml")
    assert mine.control.position_ki == 0.3 and mine.control.position_kp == base.control.position_kp
    assert mine.frame.mass == base.frame.mass and mine.battery.r0 == base.battery.r0
    (tmp_path / "bad.yaml").write_text("base: base.yaml\nrotors: {count: 6}\n")
    with pytest.raises(ValueError, match=r"\[rotors\] is not a section of its base base.yaml"):
        load_params(tmp_path / "bad.yaml")
    (tmp_path / "lost.yaml").write_text("base: missing.yaml\n")
    with pytest.raises(ValueError, match="base .*missing.yaml is not a file"):
        load_params(tmp_path / "lost.yaml")


def test_the_tilt_limit_follows_from_the_thrust_margin_under_its_cap():
    wind = load_params(WIND_PARAMS)
    m, f = wind.motors, wind.frame
    w = m.max_speed(wind.battery.cutoff_voltage)
    current = (float(m.load_torque(np.array(w))) + m.viscous_friction * w + m.static_friction) / m.back_emf
    assert m.resistance * current + m.back_emf * w == pytest.approx(wind.battery.cutoff_voltage, rel=1e-9)
    thrust = wind.control.tilt_thrust_share * m.count * m.thrust_coefficient * w**2
    assert np.degrees(CascadedController(wind).max_tilt) == pytest.approx(
        np.degrees(np.arccos(f.mass * f.gravity / thrust)), abs=1e-9)
    assert 44.0 < np.degrees(CascadedController(wind).max_tilt) < 45.0
    assert np.degrees(CascadedController(load_params()).max_tilt) == pytest.approx(15.0)  # the paper's cap


@pytest.mark.parametrize("target, held", [(100.0, True), (0.5, False)])
def test_the_integral_is_held_while_the_demand_is_saturated_and_the_error_pushes_further(target, held):
    params = load_params(WIND_PARAMS)
    ctrl, s = CascadedController(params), VehicleState.at_rest(params, np.array([[0.0, 0.0, 10.0]]))
    zero = np.zeros((1, 3))
    for _ in range(100):
        ctrl(s, np.array([[target, 0.0, 10.0]]), zero, zero, 0.0, params.step)
    assert (s.integrator[0, 0] == 0.0) == held
    if not held:
        assert s.integrator[0, 0] == pytest.approx(100 * params.step * target)

