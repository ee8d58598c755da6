"""Node parameters written once, on the config dataclass each one fills.

As in PX4's parameter files (description, type, default, min, max, unit), a field made with
:func:`parameter` carries its description, unit and range beside its default. The ROS side
(uav_interfaces.ros.declare_config) declares each such field on a node with a ``ParameterDescriptor``
and builds the config back by keyword; uav_setup/node_config.py writes the shipped ``config/<node>.yaml``
(ros2/demos' ``params.yaml``) from the same fields, and the direct loop builds the same configs without
ROS. So a default, a range or a description lives in one place.
"""
from __future__ import annotations

from dataclasses import MISSING, Field, dataclass, field, fields


@dataclass(frozen=True)
class ParameterSpec:
    """What a node parameter means and which values it takes."""

    description: str
    unit: str = ""
    low: float | None = None            # inclusive bounds of a number
    high: float | None = None
    choices: tuple[str, ...] = ()      # the values a string may take

    def error(self, name: str, value) -> str:
        """Why ``value`` is not a valid value of parameter ``name``, or the empty string."""
        if self.choices and value not in self.choices:
            return f"parameter '{name}' must be one of {list(self.choices)}, got {value!r}"
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if (self.low is not None and not value >= self.low) or (self.high is not None and not value <= self.high):
                return f"parameter '{name}' must lie in [{self.low}, {self.high}] {self.unit}".rstrip() + f", got {value!r}"
        return ""

    def text(self) -> str:
        """The description with its unit and range, for descriptors and the shipped YAML."""
        extra = [f"[{self.unit}]"] if self.unit else []
        if self.low is not None or self.high is not None:
            extra.append(f"range {_number(self.low, '-inf')} .. {_number(self.high, 'inf')}")
        if self.choices:
            extra.append("one of " + ", ".join(self.choices))
        return self.description + (f" ({'; '.join(extra)})" if extra else "")


def parameter(default, description: str, unit: str = "", low: float | None = None, high: float | None = None,
              choices: tuple[str, ...] = ()):
    """A dataclass field that is also a node parameter (see :class:`ParameterSpec`)."""
    spec = ParameterSpec(description, unit, low, high, tuple(choices))
    if isinstance(default, (list, tuple)):
        value = tuple(default)
        return field(default_factory=lambda: value, metadata={"parameter": spec})
    return field(default=default, metadata={"parameter": spec})


def vehicle_params_parameter():
    """The vehicle parameter file, a parameter of every node that models the vehicle."""
    return parameter("", "vehicle parameter file; empty: the shipped Tarot T18 (uav_model/airframes/tarot_t18.yaml)")


def plan_key_parameter():
    """The vehicle's plan key (uav_interfaces/plan_auth.py), a parameter of each node that signs or checks plans."""
    return parameter("", "the vehicle's plan key; empty: ~/.config/uav_risk/keys/<vehicle>.key (UAV_KEY_DIR)")


def parameter_fields(cls) -> list[tuple[Field, ParameterSpec]]:
    """The fields of config class ``cls`` that are node parameters, in declaration order."""
    return [(f, f.metadata["parameter"]) for f in fields(cls) if "parameter" in f.metadata]


def spec_of(cls, name: str) -> ParameterSpec:
    """The spec of parameter field ``name`` of config class ``cls``."""
    return next(spec for f, spec in parameter_fields(cls) if f.name == name)


def default_of(f: Field):
    """The default value of field ``f``, from its factory if it has one."""
    return f.default_factory() if f.default_factory is not MISSING else f.default


def build(cls, values: dict, prefix: str = ""):
    """``cls`` from ``values`` keyed by parameter name (``prefix`` + field), each checked against its spec.

    Raises ValueError naming the parameter and the value.
    """
    kwargs = {}
    for f, spec in parameter_fields(cls):
        name = prefix + f.name
        value = values.get(name, default_of(f))
        if isinstance(default_of(f), tuple):
            value = tuple(value)
        elif isinstance(default_of(f), float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        problem = spec.error(name, value)
        if problem:
            raise ValueError(problem)
        kwargs[f.name] = value
    return cls(**kwargs)


def setting(cls, text: str) -> tuple[str, object]:
    """A command line's ``NAME=VALUE`` for a scalar parameter field of config class ``cls``, the value of
    the field's type (``true``/``false`` for a flag) and checked against its spec.

    Raises ValueError naming the parameter and the value.
    """
    name, sep, raw = text.partition("=")
    scalars = {f.name: default_of(f) for f, _ in parameter_fields(cls) if not isinstance(default_of(f), tuple)}
    if not sep or name not in scalars:
        raise ValueError(f"{text!r} is not NAME=VALUE with NAME one of {sorted(scalars)}")
    kind = type(scalars[name])
    try:
        if kind is bool:
            value: object = {"true": True, "false": False}[raw.lower()]
        else:
            value = kind(raw)
    except (KeyError, ValueError):
        raise ValueError(f"parameter '{name}' takes a {kind.__name__}"
                         + (" (true or false)" if kind is bool else "") + f", got {raw!r}") from None
    problem = spec_of(cls, name).error(name, value)
    if problem:
        raise ValueError(problem)
    return name, value


def _number(value: float | None, unbounded: str) -> str:
    return unbounded if value is None else str(value) if isinstance(value, int) else f"{value:g}"
