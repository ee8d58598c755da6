"""Bad input: every rejected reading is counted with its reason and changes nothing; the record file."""
from __future__ import annotations

import json

import numpy as np
import pytest

from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_model.readings import BatteryReading, EscReading, GpsReading, ImuReading, MagReading

pytestmark = pytest.mark.fast
FIELD = np.array([0.0, 2.3e-5, -4.1e-5])
LEVEL_IMU = (np.array([0.0, 0.0, 9.81]), np.zeros(3))


@pytest.fixture
def estimator(params):
    e = Estimator(params, HealthRecord.new_vehicle(params), EstimatorConfig(map_bounds=(-10.0, 100.0, -10.0, 100.0)))
    e.ingest(MagReading(0.01, FIELD))
    e.ingest(GpsReading(0.02, np.zeros(3), np.zeros(3)))
    for k in range(3, 20):
        e.ingest(ImuReading(k * 0.01, *LEVEL_IMU))
    return e


@pytest.mark.parametrize("reading, reason", [
    (ImuReading(1.0, np.array([np.nan, 0.0, 9.81]), np.zeros(3)), "non-finite accel"),
    (ImuReading(0.1, *LEVEL_IMU), "not after the last"),
    (ImuReading(1.0, np.array([0.0, 0.0, 500.0]), np.zeros(3)), "range"),
    (GpsReading(1.0, np.array([5000.0, 0.0, 10.0]), np.zeros(3)), "outside the map"),
    (GpsReading(1.0, np.array([0.0, 0.0, 9000.0]), np.zeros(3)), "altitude"),
    (GpsReading(1.0, np.zeros(3), np.array([0.0, np.inf, 0.0])), "non-finite velocity"),
    (BatteryReading(1.0, -3.0, 10.0), "voltage"),
    (BatteryReading(1.0, 40.0, 10.0, 7.0), "onboard_soc 7 outside"),
    (BatteryReading(1.0, 40.0, 10.0, np.inf), "onboard_soc inf outside"),
    (EscReading(1.0, np.ones(7), np.ones(7), np.ones(7)), "voltage has shape (7,), expected (8,)"),
    (MagReading(1.0, np.zeros(2)), "field has shape (2,), expected (3,)"),
])
def test_a_bad_reading_is_rejected_counted_and_changes_nothing(estimator, reading, reason):
    x, p = estimator.nav.x.copy(), estimator.nav.P.copy()
    assert estimator.ingest(reading) == []
    ((stream, why), count), = estimator.rejected.items()
    assert count == 1 and reason in why and stream == type(reading).__name__.removesuffix("Reading").lower()
    assert np.array_equal(estimator.nav.x, x) and np.array_equal(estimator.nav.P, p)
    estimator.ingest(ImuReading(2.0, *LEVEL_IMU))  # and it keeps going
    assert estimator.accepted["imu"] == 18


def test_a_gps_jump_is_gated_out(estimator):
    for k in range(20, 101):
        estimator.ingest(ImuReading(k * 0.01, *LEVEL_IMU))
    estimator.ingest(GpsReading(1.0, np.array([60.0, 0.0, 0.0]), np.zeros(3)))  # 20 sigma off
    assert estimator.rejected[("gps", "innovation outside the gate")] == 1
    assert np.linalg.norm(estimator.nav.x[:3]) < 1.0


def test_health_record_round_trip_and_errors_name_the_field(params, tmp_path):
    path = tmp_path / "uav1.json"
    record = HealthRecord.load(path, params)  # none yet: a new vehicle
    assert record.missions == 0 and record.r0 == params.battery.r0
    record.motor_resistance[1] = 0.5
    record.save(path)
    assert HealthRecord.load(path, params).motor_resistance[1] == 0.5
    raw = json.loads(path.read_text())
    raw["motor_resistance"] = raw["motor_resistance"][:7]
    path.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match="motor_resistance must be 8 positive numbers"):
        HealthRecord.load(path, params)
    raw = dict(vars(record))
    raw["r0"] = "low"
    path.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match="r0 must be a positive number, got 'low'"):
        HealthRecord.load(path, params)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="uav1.json"):
        HealthRecord.load(path, params)
