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
dotted path, for cheetah3.controller_scaling. A type that renamed a field
lists it in a class attribute `RENAMED` (old name: new name), and a file
that still gives the old name is told the new one (`renamed_field`). The
compiled core's structs of these types are written from the same definition
(core/generate_config_structs.py).

This module imports nothing but the standard library, so that the build can
read the configuration types before the core exists.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import types
import typing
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
    values of a list field (or the numbers allowed, e.g. (0, 12)), each value
    then checked against the bounds and `choices`, `entries` what each value
    is (("abad", "hip", "knee")), for the message; `choices` the values a
    field may take, `noun` what one is called in the message ("unknown gait
    'x'"); `optional` lets the value be None (taken from elsewhere, e.g. the
    model), as does a type that admits None."""

    unit: str = ""
    dimension: Dimension | None = None
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None
    below: float | None = None
    length: int | tuple[int, ...] | None = None
    entries: tuple[str, ...] | None = None
    choices: tuple | None = None
    noun: str = "value"
    optional: bool = False

    def problem(self, value: Any) -> str | None:
        """Why `value` breaks these rules, or None."""
        if value is None:
            return None if self.optional else "must be given"
        if self.length is not None or isinstance(value, (list, tuple)):
            lengths = self.length if isinstance(self.length, tuple) else (self.length,)
            if self.length is not None and (not isinstance(value, (list, tuple)) or len(value) not in lengths):
                return f"needs {self._lengths(lengths)}, got {value!r}"
            for entry in value:
                if self.choices is not None and entry not in self.choices:
                    return f"each value must be one of {_listed(self.choices)}, got {entry!r}"
                if problem := self._number_problem(entry):
                    return f"each value {problem}"
            return None
        if self.choices is not None:
            if value in self.choices:
                return None
            return f"unknown {self.noun} {value!r}; choose one of {_listed(self.choices)}"
        return self._number_problem(value)

    def _lengths(self, lengths: tuple[int, ...]) -> str:
        """ "3 values (abad, hip, knee)", "4 values or none"."""
        counts = " or ".join(str(count) for count in lengths if count)
        entries = f" ({', '.join(self.entries)})" if self.entries else ""
        return f"{counts} values{entries}" + (" or none" if 0 in lengths else "")

    def _number_problem(self, value: Any) -> str | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None  # flags and strings carry no range (their type is checked apart)
        unit = f" {self.unit}" if self.unit else ""
        if not math.isfinite(value):
            return f"must be a finite number, got {value}"
        if self.minimum is not None and self.maximum is not None and not self.minimum <= value <= self.maximum:
            return f"must lie in [{self.minimum:g}, {self.maximum:g}]{unit}, got {value}"
        if self.above is not None and self.maximum is not None and not self.above < value <= self.maximum:
            return f"must lie in ({self.above:g}, {self.maximum:g}]{unit}, got {value}"
        if self.minimum is not None and self.below is not None and not self.minimum <= value < self.below:
            return f"must lie in [{self.minimum:g}, {self.below:g}){unit}, got {value}"
        if self.above is not None and self.below is not None and not self.above < value < self.below:
            return f"must lie in ({self.above:g}, {self.below:g}){unit}, got {value}"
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


def _listed(choices: tuple) -> str:
    return ", ".join(str(choice) for choice in choices)


def setting(default: Any = dataclasses.MISSING, *, default_factory: Any = dataclasses.MISSING, **rules) -> Any:
    """A dataclass field with `rules` (the keywords of FieldRules)."""
    return dataclasses.field(default=default, default_factory=default_factory, metadata={_RULES: FieldRules(**rules)})


def rules_of(field: dataclasses.Field) -> FieldRules:
    """The rules declared on `field` (none: FieldRules())."""
    return field.metadata.get(_RULES, FieldRules())


@functools.cache
def _type_hints(config_type: type) -> dict[str, Any]:
    """The resolved annotations of a configuration type (postponed ones too)."""
    try:
        return typing.get_type_hints(config_type)
    except (NameError, TypeError):  # an annotation that names what its module cannot resolve: no type checks
        return {}


# a scalar type -> what a value of it is, and whether a value is one
_SCALAR_TYPES = {
    bool: ("true or false", lambda value: isinstance(value, bool)),
    int: ("an integer", lambda value: isinstance(value, numbers.Integral) and not isinstance(value, bool)),
    float: ("a number", lambda value: isinstance(value, numbers.Real) and not isinstance(value, bool)),
    str: ("a string", lambda value: isinstance(value, str)),
}


def type_problem(value: Any, hint: Any) -> str | None:
    """Why `value` is not of the type `hint` (bool, int, float, str, an
    optional one, a list or tuple of one, or a dict of them; other types are
    not checked here), or None. YAML's `true` is a bool, not the number 1."""
    origin, arguments = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in arguments:
            return None
        inner = [argument for argument in arguments if argument is not type(None)]
        return type_problem(value, inner[0]) if len(inner) == 1 else None
    if hint in _SCALAR_TYPES:
        description, accepts = _SCALAR_TYPES[hint]
        return None if accepts(value) else f"must be {description}, got {value!r}"
    if origin in (list, tuple) and arguments and arguments[0] in _SCALAR_TYPES:
        description, accepts = _SCALAR_TYPES[arguments[0]]
        fixed = origin is tuple and arguments[-1] is not Ellipsis
        if fixed and not (isinstance(value, (list, tuple)) and len(value) == len(arguments)):
            return f"needs {len(arguments)} {_plural(description)}, got {value!r}"
        if not isinstance(value, (list, tuple)):
            return f"must be a list, got {value!r}"
        if not all(map(accepts, value)):
            return (
                f"needs {len(arguments)} {_plural(description)}, got {value!r}"
                if fixed
                else f"each value must be {description}, got {value!r}"
            )
        return None
    if origin is dict and len(arguments) == 2:
        if not isinstance(value, dict):
            return f"must be a mapping, got {value!r}"
        for key, entry in value.items():
            if problem := type_problem(key, arguments[0]) or type_problem(entry, arguments[1]):
                return f"{key}: {problem}"
    return None


def _plural(description: str) -> str:
    """ "a number" -> "numbers"."""
    return description.split(" ", 1)[1] + "s"


def _allows_none(hint: Any) -> bool:
    return typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in typing.get_args(hint)


def field_problem(config_type: type, field: dataclasses.Field, value: Any) -> str | None:
    """Why `value` cannot be `field` of `config_type`: its type, then its rules."""
    hint = _type_hints(config_type).get(field.name)
    if value is None and hint is not None and _allows_none(hint):
        return None
    if hint is not None and (problem := type_problem(value, hint)):
        return problem
    return rules_of(field).problem(value)


def renamed_field(config_type: type, name: str) -> str | None:
    """The present name of the field of `config_type` once called `name`
    (the type's `RENAMED` mapping, old name: new name), or None."""
    return getattr(config_type, "RENAMED", {}).get(name)


def _join(where: str, name: str) -> str:
    return f"{where}.{name}" if where else name


def validate(config: Any, where: str = "") -> None:
    """Checks `config` (a configuration dataclass) and the configurations
    nested in it, lists of them included (`commands[0].gait`): each field's
    type and rules, each list's numbers finite, then each type's own
    `check()` for the rules that tie fields together; ValueError naming the
    first field that breaks its rules, `where` the path of `config` itself
    (e.g. "controller"; "" for a file's top level)."""
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        path = _join(where, field.name)
        if dataclasses.is_dataclass(value):
            validate(value, path)
            continue
        if isinstance(value, (list, tuple)):
            for index, entry in enumerate(value):
                if dataclasses.is_dataclass(entry):
                    validate(entry, f"{path}[{index}]")
                elif _is_number(entry) and not math.isfinite(entry):
                    raise ValueError(f"{path}[{index}]: must be a finite number, got {entry}")
        if problem := field_problem(type(config), field, value):
            raise ValueError(f"{path}: {problem}")
    check = getattr(config, "check", None)
    if check is not None:
        try:
            check()
        except ValueError as error:  # "field: what is wrong", of this configuration
            raise ValueError(_join(where, str(error))) from None


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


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
