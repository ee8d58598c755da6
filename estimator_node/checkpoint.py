"""The estimator's checkpoint: its whole state on disk, so that a restarted estimator warm-starts.

A crashed estimator process that started cold would re-initialise the navigation filter at the next GPS
fix (level attitude, biases unknown), the battery filter from a voltage under load, and forget what the
motor-health RLS and the battery filter had learned this flight (capacity, R0 and its change test, a motor
fault). Instead
the node writes its :class:`~estimator_node.estimator.Estimator` every ``checkpoint_period`` of sim time,
atomically (a temporary file renamed over the last one), and a restarted node resumes from it: the
readings between the checkpoint and the restart are bridged as a gap by the filters' next prediction.

The file is data only: JSON whose arrays, tuples, counters and objects are tagged. Objects are rebuilt
only as instances of the estimator's own classes (``_CLASSES``), by setting their attributes, so reading
a file runs no code of its own (unlike a pickle). A file of another format, version or vehicle, or
anything malformed, is refused with :class:`CheckpointError` naming the file, before any of it is used.
"""
from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path

import numpy as np

from uav_model import airframe
from uav_model.mission import MAX_TIMEOUT

from .battery import BatteryFilter, BatteryNoise
from .battery_change import BatteryChange, BatteryChangeConfig
from .estimator import Estimator, EstimatorConfig
from .health_record import HealthRecord
from .motor_change import MotorChange
from .motor_health import MotorHealthConfig, MotorHealthEstimator, ScalarRls
from .navigation import NavigationFilter, NavigationNoise
from .spkf import SigmaPointFilter

FORMAT = "uav-risk estimator checkpoint"
VERSION = 8
_DTYPES = ("<f8", "<i8", "|b1")
_CLASSES = {cls.__name__: cls for cls in (
    Estimator, EstimatorConfig, HealthRecord, NavigationFilter, NavigationNoise, BatteryFilter, BatteryNoise,
    BatteryChange, BatteryChangeConfig, SigmaPointFilter, MotorHealthEstimator, MotorHealthConfig, ScalarRls,
    MotorChange,
    *(c for c in vars(airframe).values() if isinstance(c, type) and is_dataclass(c)))}


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed from (names the file and why)."""


@dataclass
class Checkpoint:
    time: float             # sim time up to which the estimator had processed its readings [s]
    estimator: Estimator


def save(path: Path, checkpoint: Checkpoint, vehicle: str) -> None:
    """Write ``checkpoint`` of ``vehicle`` to ``path`` atomically: a reader sees the previous or this one, whole."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"format": FORMAT, "version": VERSION, "vehicle": vehicle,
                               "time": float(checkpoint.time), "estimator": _encode(checkpoint.estimator)}))
    os.replace(tmp, path)


def load(path: Path, params, vehicle: str) -> Checkpoint:
    """Read the checkpoint at ``path`` for ``vehicle`` with ``params`` (uav_model.airframe.VehicleParams)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"checkpoint {path}: unreadable ({exc})") from None
    except RecursionError:
        raise CheckpointError(f"checkpoint {path}: nested too deeply") from None
    header = data if isinstance(data, dict) else {}
    if header.get("format") != FORMAT or header.get("version") != VERSION:
        found = (header.get("format"), header.get("version")) if header else type(data).__name__
        raise CheckpointError(f"checkpoint {path}: format {found!r}, expected {(FORMAT, VERSION)!r}")
    if header.get("vehicle") != vehicle:
        raise CheckpointError(f"checkpoint {path}: written for vehicle {header.get('vehicle')!r}, not {vehicle!r}")
    t = header.get("time")
    if not (isinstance(t, float) and 0.0 <= t <= MAX_TIMEOUT):  # a flight's longest
        raise CheckpointError(f"checkpoint {path}: time {t!r} is not a sim time in [0, {MAX_TIMEOUT:g}] s")
    try:
        estimator = _decode(header.get("estimator"))
    except (TypeError, ValueError, KeyError) as exc:
        raise CheckpointError(f"checkpoint {path}: malformed ({exc})") from None
    except RecursionError:
        raise CheckpointError(f"checkpoint {path}: nested too deeply") from None
    if not isinstance(estimator, Estimator):
        raise CheckpointError(f"checkpoint {path}: estimator is {type(estimator).__name__}, expected Estimator")
    if not _equal(estimator.params, params):
        raise CheckpointError(f"checkpoint {path}: written for other vehicle parameters")
    return Checkpoint(header["time"], estimator)


def _encode(value):
    """JSON-ready data for ``value``: plain types as they are, the rest tagged."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.ndarray):
        if value.dtype.str not in _DTYPES:
            raise TypeError(f"cannot checkpoint an array of {value.dtype}")
        return {"array": value.dtype.str, "shape": list(value.shape), "data": value.ravel().tolist()}
    if isinstance(value, np.generic):
        return _encode(value.item())
    if isinstance(value, list):
        return [_encode(v) for v in value]
    if isinstance(value, tuple):
        return {"tuple": [_encode(v) for v in value]}
    if isinstance(value, Counter):
        return {"counter": [[_encode(k), n] for k, n in value.items()]}
    if isinstance(value, dict):
        return {"dict": [[_encode(k), _encode(v)] for k, v in value.items()]}
    name = type(value).__name__
    if _CLASSES.get(name) is type(value):
        return {"object": name, "state": {k: _encode(v) for k, v in vars(value).items()}}
    raise TypeError(f"cannot checkpoint a {type(value).__qualname__}")


def _decode(data):
    """The value :func:`_encode` made ``data`` from; only the classes of ``_CLASSES`` are rebuilt."""
    if data is None or isinstance(data, (bool, int, float, str)):
        return data
    if isinstance(data, list):
        return [_decode(v) for v in data]
    if not isinstance(data, dict) or len(data) not in (1, 2, 3):
        raise ValueError(f"unexpected {type(data).__name__}")
    if "array" in data:
        if data["array"] not in _DTYPES:
            raise ValueError(f"array type {data['array']!r}")
        return np.array(data["data"], dtype=np.dtype(data["array"])).reshape([int(n) for n in data["shape"]])
    if "tuple" in data:
        return tuple(_decode(v) for v in data["tuple"])
    if "counter" in data:
        return Counter({_hashable(_decode(k)): int(n) for k, n in data["counter"]})
    if "dict" in data:
        return {_hashable(_decode(k)): _decode(v) for k, v in data["dict"]}
    if "object" in data:
        if not isinstance(data.get("state"), dict):
            raise ValueError(f"the state of a {data['object']!r} is a {type(data.get('state')).__name__}")
        cls = _CLASSES[data["object"]]
        obj = object.__new__(cls)
        obj.__dict__.update({str(k): _decode(v) for k, v in data["state"].items()})
        return obj
    raise ValueError(f"unknown tag {sorted(data)}")


def _hashable(key):
    if isinstance(key, (list, dict, np.ndarray)):
        raise ValueError(f"a {type(key).__name__} as a key")
    return key


def _equal(a, b) -> bool:
    """Equality of parameter dataclasses holding numpy arrays."""
    if is_dataclass(a) and type(a) is type(b):
        return all(_equal(getattr(a, f.name), getattr(b, f.name)) for f in fields(a))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and bool(np.array_equal(a, b))
    return a == b
