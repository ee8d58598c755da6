"""The estimator's checkpoint: its whole state on disk, so that a restarted estimator warm-starts.

A crashed estimator process that started cold would re-initialise the navigation filter at the next GPS
fix (level attitude, biases unknown), the battery filter from a voltage under load, and forget what the
motor-health RLS and the battery filter had learned this flight (capacity, R0, a motor fault). Instead
the node writes its :class:`~estimator_node.estimator.Estimator` every ``checkpoint_period`` of sim time,
atomically (a temporary file renamed over the last one), and a restarted node resumes from it: the
readings between the checkpoint and the restart are bridged as a gap by the filters' next prediction.

The file is the estimator's own state, pickled, written and read by the same code in the vehicle's run
folder; a checkpoint of another format, vehicle or code is refused (:class:`CheckpointError`), never
half-used.
"""
from __future__ import annotations

import os
import pickle
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path

import numpy as np

from .estimator import Estimator

FORMAT = 1


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed from (names the file and why)."""


@dataclass
class Checkpoint:
    time: float             # sim time up to which the estimator had processed its readings [s]
    estimator: Estimator


def save(path: Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically: a reader sees the previous or this one, whole."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        pickle.dump({"format": FORMAT, "time": checkpoint.time, "estimator": checkpoint.estimator}, f,
                    protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, path)


def load(path: Path, params) -> Checkpoint:
    """Read the checkpoint at ``path`` for a vehicle with ``params`` (uav_sim_node.params.VehicleParams)."""
    try:
        with open(path, "rb") as f:
            data = pickle.load(f)
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise CheckpointError(f"checkpoint {path}: unreadable ({exc})") from exc
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise CheckpointError(f"checkpoint {path}: format {found!r}, expected {FORMAT}")
    estimator = data.get("estimator")
    if not isinstance(estimator, Estimator):
        raise CheckpointError(f"checkpoint {path}: estimator is {type(estimator).__name__}, expected Estimator")
    if not _equal(estimator.params, params):
        raise CheckpointError(f"checkpoint {path}: written for other vehicle parameters")
    return Checkpoint(float(data["time"]), estimator)


def _equal(a, b) -> bool:
    """Equality of parameter dataclasses holding numpy arrays."""
    if is_dataclass(a) and type(a) is type(b):
        return all(_equal(getattr(a, f.name), getattr(b, f.name)) for f in fields(a))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and bool(np.array_equal(a, b))
    return a == b
