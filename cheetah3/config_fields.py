"""Fields of a configuration dataclass that carry their own rules: units,
physical dimension (for scaling to another robot) and the range a value must
lie in, declared where the field is, so that a configuration type is defined
once, with its validation beside it.

    @dataclasses.dataclass
    class StanceConfig:
        foot_damping: float = setting(40.0, unit="N s/m", dimension=(1, 0, -1), minimum=0.0)

`validate(config, "controller")` checks every field of a configuration (and
of the configurations nested in it) against its declared range and then runs
the type's own `check()` for the rules that tie fields together (a
ValueError "field: what is wrong"), raising one
ValueError that names the field (`controller.stance.foot_damping: must not be
negative, got -1.0`). `dimensions(config)` lists the dimensional fields by
dotted path, for cheetah3.controller_scaling. The compiled core's structs of
these types are written from the same definition (core/generate_config_structs.py).

This module imports nothing but the standard library, so that the build can
read the configuration types before the core exists.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

# (mass, length, time) powers of a dimensional quantity
Dimension = tuple[int, int, int]
FORCE: Dimension = (1, 1, -2)
LENGTH: Dimension = (0, 1, 0)
TIME: Dimension = (0, 0, 1)
RATE: Dimension = (0, 0, -1)
SPEED: Dimension = (0, 1, -1)
JOINT_STIFFNESS: Dimension = (1, 2, -2)  # N m / rad
JOINT_DAMPING: Dimension = (1, 2, -1)  # N m s / rad
LINEAR_DAMPING: Dimension = (1, 0, -1)  # N s / m
_RULES = "cheetah3.rules"


@dataclasses.dataclass(frozen=True)
class FieldRules:
    """What a field's value means and must satisfy. `minimum`/`maximum` are
    inclusive bounds, `above`/`below` exclusive ones; `length` the number of
    values of a list field (each value then checked against the bounds);
    `optional` lets the value be None (taken from elsewhere, e.g. the model)."""

    unit: str = ""
    dimension: Dimension | None = None
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None
    below: float | None = None
    length: int | None = None
    choices: tuple[str, ...] | None = None
    optional: bool = False

    def problem(self, value: Any) -> str | None:
        """Why `value` breaks these rules, or None."""
        if value is None:
            return None if self.optional else "must be given"
        if self.choices is not None:
            return None if value in self.choices else f"unknown value {value!r}; choose one of {self.choices}"
        if self.length is not None:
            if not isinstance(value, (list, tuple)) or len(value) != self.length:
                return f"needs {self.length} values, got {value!r}"
            for entry in value:
                if problem := self._number_problem(entry):
                    return f"each value {problem}"
            return None
        return self._number_problem(value)

    def _number_problem(self, value: Any) -> str | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None  # flags and strings carry no range
        unit = f" {self.unit}" if self.unit else ""
        if not math.isfinite(value):
            return f"must be a finite number, got {value}"
        if self.minimum is not None and self.maximum is not None and not self.minimum <= value <= self.maximum:
            return f"must lie in [{self.minimum:g}, {self.maximum:g}]{unit}, got {value}"
        if self.above is not None and self.maximum is not None and not self.above < value <= self.maximum:
            return f"must lie in ({self.above:g}, {self.maximum:g}]{unit}, got {value}"
        if self.above is not None and not value > self.above:
            return (
                f"must be positive, got {value}"
                if self.above == 0
                else f"must exceed {self.above:g}{unit}, got {value}"
            )
        if self.minimum is not None and not value >= self.minimum:
            if self.minimum == 0:
                return f"must not be negative, got {value}"
            return f"must be at least {self.minimum:g}{unit}, got {value}"
        if self.maximum is not None and not value <= self.maximum:
            return f"must be at most {self.maximum:g}{unit}, got {value}"
        if self.below is not None and not value < self.below:
            return f"must be below {self.below:g}{unit}, got {value}"
        return None


def setting(default: Any = dataclasses.MISSING, *, default_factory: Any = dataclasses.MISSING, **rules) -> Any:
    """A dataclass field with `rules` (the keywords of FieldRules)."""
    return dataclasses.field(default=default, default_factory=default_factory, metadata={_RULES: FieldRules(**rules)})


def rules_of(field: dataclasses.Field) -> FieldRules:
    """The rules declared on `field` (none: FieldRules())."""
    return field.metadata.get(_RULES, FieldRules())


def validate(config: Any, where: str) -> None:
    """Checks `config` (a configuration dataclass) and the configurations
    nested in it; ValueError naming the first field that breaks its rules,
    `where` the path of `config` itself (e.g. "controller")."""
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        path = f"{where}.{field.name}"
        if dataclasses.is_dataclass(value):
            validate(value, path)
            continue
        if problem := rules_of(field).problem(value):
            raise ValueError(f"{path}: {problem}")
    check = getattr(config, "check", None)
    if check is not None:
        try:
            check()
        except ValueError as error:  # "field: what is wrong", of this configuration
            raise ValueError(f"{where}.{error}") from None


def is_multiple(value: float, base: float) -> bool:
    """Whether `value` is a whole number (at least 1) of `base` (to 1e-6)."""
    ratio = value / base
    return abs(ratio - round(ratio)) < 1e-6 and round(ratio) >= 1


def dimensions(config_type: type, prefix: str = "") -> dict[str, Dimension]:
    """Dotted path -> (mass, length, time) powers of every dimensional field
    of `config_type` and of the configuration types nested in it."""
    result = {}
    for field in dataclasses.fields(config_type):
        path = f"{prefix}{field.name}"
        nested = field.type if isinstance(field.type, type) else None
        if field.default_factory is not dataclasses.MISSING and dataclasses.is_dataclass(
            default := field.default_factory()
        ):
            result.update(dimensions(type(default), f"{path}."))
        elif nested is not None and dataclasses.is_dataclass(nested):
            result.update(dimensions(nested, f"{path}."))
        elif (dimension := rules_of(field).dimension) is not None:
            result[path] = dimension
    return result
