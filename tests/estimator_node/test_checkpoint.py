"""The estimator's checkpoint and warm start (estimator_node/checkpoint.py): what a restarted estimator
process resumes from, and what it refuses."""
from __future__ import annotations

import copy
import json
import pickle
from dataclasses import replace

import numpy as np
import pytest

from estimator_node import checkpoint
from estimator_node.estimator import Estimator, EstimatorConfig
from estimator_node.health_record import HealthRecord
from uav_direct.flown import fly
from uav_studies.evaluation import navigation_metrics
from uav_model.scenario import load_scenario
from uav_sim_node.flight import Flight


def new_estimator(params, scenario):
    return Estimator(params, HealthRecord.new_vehicle(params), EstimatorConfig(map_bounds=tuple(scenario.city.bounds)))


def test_a_warm_start_keeps_the_fault_and_the_track_where_a_cold_start_forgets_them(params, tmp_path):
    """motor_fault: the estimator has flagged motor 1 (27 s) when its process dies at 34 s; the readings
    of the next 0.1 s are lost. Resumed from the checkpoint it reports the fault at once and tracks on;
    a cold start in its place reports a healthy vehicle and a navigation filter started from scratch."""
    sc = load_scenario("motor_fault")
    flight, estimator = Flight(sc, params, sc.seed), new_estimator(params, sc)
    before = fly(flight, estimator, until=34.0)
    assert estimator.motors.fault.any()
    path = tmp_path / "estimator.ckpt"
    checkpoint.save(path, checkpoint.Checkpoint(flight.time, estimator), "uav1")
    crash = flight.time
    while flight.time < crash + 0.1:  # the vehicle flies on its last estimate; nobody reads its sensors
        flight.step()
        flight.readings()
    cold_flight = copy.deepcopy(flight)

    saved = checkpoint.load(path, params, "uav1")
    assert saved.time == pytest.approx(crash)
    warm = fly(flight, saved.estimator, until=crash + 20.0)
    assert warm.health[0].motor_fault.tolist() == estimator.motors.fault.tolist()
    m = navigation_metrics(warm, after=0.0)
    assert m.samples > 500 and m.position_rms < 1.5 and m.nees_in_band > 0.8
    assert saved.estimator.accepted["imu"] > estimator.accepted["imu"]  # the counts carry on too
    # after the first estimate past the gap the 50 Hz schedule is the one from before the crash
    slots = (np.asarray(warm.nav_t[1:]) - before.nav_t[-1]) / 0.02
    assert np.allclose(slots, np.round(slots), atol=1e-6)

    cold = fly(cold_flight, new_estimator(params, sc), until=crash + 20.0)
    assert not cold.health[0].motor_fault.any()
    assert np.trace(cold.nav_P[0][:3, :3]) > 10 * np.trace(warm.nav_P[0][:3, :3])


@pytest.mark.fast
def test_a_checkpoint_of_another_vehicle_format_or_garbage_is_refused_naming_the_file(params, tmp_path):
    sc = load_scenario("nominal")
    estimator = new_estimator(params, sc)
    path = tmp_path / "estimator.ckpt"
    checkpoint.save(path, checkpoint.Checkpoint(1.5, estimator), "uav1")
    assert not path.with_name(path.name + ".tmp").exists()  # written whole, then renamed
    assert checkpoint.load(path, params, "uav1").time == 1.5

    heavier = replace(params, frame=replace(params.frame, mass=params.frame.mass + 1.0))
    with pytest.raises(checkpoint.CheckpointError, match="other vehicle parameters"):
        checkpoint.load(path, heavier, "uav1")
    path.write_text(path.read_text().replace(f'"version": {checkpoint.VERSION}', '"version": 99'))
    with pytest.raises(checkpoint.CheckpointError, match=r"estimator.ckpt: format .*99.*, expected"):
        checkpoint.load(path, params, "uav1")
    checkpoint.save(path, checkpoint.Checkpoint(1.5, estimator), "uav2")
    with pytest.raises(checkpoint.CheckpointError, match="estimator.ckpt: written for vehicle 'uav2'"):
        checkpoint.load(path, params, "uav1")
    path.write_bytes(b"\x80\x05 not a pickle")
    with pytest.raises(checkpoint.CheckpointError, match="estimator.ckpt: unreadable"):
        checkpoint.load(path, params, "uav1")


class _Payload:
    """What a crafted pickle would run on loading: it leaves a file behind."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


@pytest.mark.fast
def test_a_crafted_checkpoint_runs_nothing(params, tmp_path):
    """A pickle whose loading would run code, and JSON that names a class outside the estimator's, are
    refused; neither runs anything (the pickle's payload would have created ``marker``)."""
    marker, path = tmp_path / "ran", tmp_path / "estimator_checkpoint.json"
    path.write_bytes(pickle.dumps({"format": 1, "time": 0.0, "estimator": _Payload(marker)}))
    with pytest.raises(checkpoint.CheckpointError, match="estimator_checkpoint.json: unreadable"):
        checkpoint.load(path, params, "uav1")
    assert pickle.loads(pickle.dumps(_Payload(marker))) and marker.exists()  # the payload is real ...
    marker.unlink()
    path.write_bytes(pickle.dumps({"format": 1, "time": 0.0, "estimator": _Payload(marker)}))
    with pytest.raises(checkpoint.CheckpointError):
        checkpoint.load(path, params, "uav1")
    assert not marker.exists()  # ... and loading the checkpoint did not run it
    crafted = {"format": checkpoint.FORMAT, "version": checkpoint.VERSION, "vehicle": "uav1", "time": 1.0,
               "estimator": {"object": "Popen", "state": {"args": ["touch", str(marker)]}}}
    path.write_text(json.dumps(crafted))
    with pytest.raises(checkpoint.CheckpointError, match="malformed .*Popen"):
        checkpoint.load(path, params, "uav1")
    assert not marker.exists()
