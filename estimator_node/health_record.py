"""Per-vehicle health record: what one mission learned about the components, for the next (paper 3, 4.5).

A small JSON file: pack capacity Q and internal resistance R0, and per motor the winding resistance and
viscous friction, each with a standard deviation, plus a mission counter. The estimator loads it at
start-up (a missing file means a new vehicle: the nominal parameters with the ``NEW_VEHICLE_STD``
relative spreads) and writes it back at the end of the mission.

What is written back is the estimators' posterior: Q and R0 from the battery filter's states (which
started from the record, so a short mission that says little about Q leaves it nearly unchanged), the
motor parameters from the RLS estimates of the motors that ran.
"""
from __future__ import annotations

import json
import os
import reprlib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from uav_model.airframe import VehicleParams

NEW_VEHICLE_STD = {"capacity": 0.10, "r0": 0.30, "resistance": 0.05, "friction": 0.5}


@dataclass
class HealthRecord:
    capacity: float            # Q [A s]
    capacity_std: float
    r0: float                  # [ohm]
    r0_std: float
    motor_resistance: list[float]
    motor_resistance_std: list[float]
    motor_friction: list[float]  # D_f [N m s/rad]
    motor_friction_std: list[float]
    missions: int = 0
    notes: list[str] = field(default_factory=list)

    @classmethod
    def new_vehicle(cls, params: VehicleParams) -> "HealthRecord":
        m, b, s = params.motors, params.battery, NEW_VEHICLE_STD
        n = m.count
        return cls(b.capacity, s["capacity"] * b.capacity, b.r0, s["r0"] * b.r0,
                   [m.resistance] * n, [s["resistance"] * m.resistance] * n,
                   [m.viscous_friction] * n, [s["friction"] * m.viscous_friction] * n)

    @classmethod
    def load(cls, path: str | Path, params: VehicleParams) -> "HealthRecord":
        """The record at ``path``, or a new vehicle's if there is none; a malformed file raises ValueError."""
        path = Path(path)
        if not path.exists():
            return cls.new_vehicle(params)
        try:
            raw = json.loads(path.read_text(encoding="utf-8"))
            record = cls(**raw) if isinstance(raw, dict) else None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, TypeError) as exc:
            raise ValueError(f"health record {path}: {exc}") from None
        except RecursionError:
            raise ValueError(f"health record {path}: nested too deeply") from None
        if record is None:
            raise ValueError(f"health record {path}: must be a JSON object, got {type(raw).__name__}")
        n = params.motors.count
        for name in ("motor_resistance", "motor_resistance_std", "motor_friction", "motor_friction_std"):
            values = getattr(record, name)
            if not (isinstance(values, list) and len(values) == n and all(_positive(v) for v in values)):
                raise ValueError(f"health record {path}: {name} must be {n} positive numbers, got {reprlib.repr(values)}")
        for name in ("capacity", "capacity_std", "r0", "r0_std"):
            value = getattr(record, name)
            if not _positive(value):
                raise ValueError(f"health record {path}: {name} must be a positive number, got {reprlib.repr(value)}")
        if not (isinstance(record.missions, int) and record.missions >= 0):
            raise ValueError(f"health record {path}: missions must be a count, got {reprlib.repr(record.missions)}")
        return record

    def save(self, path: str | Path) -> None:
        """Write atomically (a crash mid-write leaves the previous record)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(asdict(self), indent=2) + "\n")
        os.replace(tmp, path)


def _positive(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and bool(np.isfinite(value)) and value > 0
