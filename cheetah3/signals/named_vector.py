"""Named access to the vector signals of cheetah3.signals.layouts, in the
style of Drake's named vectors: a NamedVector wraps a numpy vector (a port's
value, a row of a log, a discrete state) without copying it, and has a
getter and a setter per field (`legs.contact()`, `legs.set_contact(...)`).

A field of one entry reads as a float; a longer one as a view into the
vector (writing into the view writes the vector). Class-level `slice(name)`
and `size()` serve code that declares ports or slices whole logs: a log's
rows (n, size) slice as `log[:, LegStateVector.slice("contact")]`.
"""

from __future__ import annotations

import functools

import numpy as np

from cheetah3.signals.layouts import LAYOUTS, Layout


@functools.cache
def _slices(layout: Layout, horizon: int) -> dict[str, slice]:
    return {name: slice(start, start + size) for name, (start, size) in layout.offsets(horizon).items()}


@functools.cache
def _horizon_of(layout: Layout, size: int) -> int:
    # cached: per-step vectors (the MPC's plan) are wrapped at every update
    fixed = layout.size(1) - sum(f.size for f in layout.fields if f.per_step)
    per_step = layout.size(1) - fixed
    horizon, remainder = divmod(size - fixed, per_step)
    if remainder or horizon < 1:
        raise ValueError(f"{layout.class_name}: {size} values is no horizon's size")
    return horizon


class NamedVector:
    """A vector laid out by `LAYOUT`; see the module docstring."""

    LAYOUT: Layout
    __slots__ = ("_value", "_slices")

    def __init__(self, value: np.ndarray | None = None, horizon: int | None = None):
        """Wraps `value` (not copied), or zeros of the layout's size. A
        layout that depends on the MPC horizon takes it from `value`'s
        size, or from `horizon`."""
        layout = self.LAYOUT
        if value is None:
            value = np.zeros(self.size(horizon or 0))
        value = np.asarray(value)
        if layout.per_step and horizon is None:
            horizon = self.horizon_of(len(value))
        self._slices = self.slices(horizon or 0)
        if value.shape != (self.size(horizon or 0),):
            raise ValueError(f"{layout.class_name}: expected {self.size(horizon or 0)} values, got shape {value.shape}")
        self._value = value

    @classmethod
    def of(cls, horizon: int | None = None, **fields) -> NamedVector:
        """A new vector with the given fields set, the others zero:
        `OperatorCommandVector.of(vx=1.0, body_height=0.45)`."""
        vector = cls(horizon=horizon)
        for name, value in fields.items():
            if name not in vector._slices:
                raise KeyError(f"{cls.LAYOUT.class_name} has no field {name!r}")
            vector._value[vector._slices[name]] = value
        return vector

    @classmethod
    def slices(cls, horizon: int = 0) -> dict[str, slice]:
        """name -> slice of each field (the same dict each time: do not change it)."""
        return _slices(cls.LAYOUT, horizon if cls.LAYOUT.per_step else 0)

    @classmethod
    def slice(cls, name: str, horizon: int = 0) -> slice:
        """Where field `name` lies."""
        try:
            start, size = cls.LAYOUT.offsets(horizon)[name]
        except KeyError:
            raise KeyError(f"{cls.LAYOUT.class_name} has no field {name!r}") from None
        return slice(start, start + size)

    @classmethod
    def size(cls, horizon: int = 0) -> int:
        return cls.LAYOUT.size(horizon)

    @classmethod
    def horizon_of(cls, size: int) -> int:
        """The horizon of a per-step layout of `size` entries."""
        return _horizon_of(cls.LAYOUT, size)

    def value(self) -> np.ndarray:
        """The whole vector (not a copy)."""
        return self._value

    def __repr__(self) -> str:
        fields = ", ".join(f"{name}={self._value[part].tolist()}" for name, part in self._slices.items())
        return f"{type(self).__name__}({fields})"


def _accessors(name: str, scalar: bool):
    if scalar:

        def get(self):
            return float(self._value[self._slices[name].start])

    else:

        def get(self):
            return self._value[self._slices[name]]

    def set_(self, value) -> None:
        self._value[self._slices[name]] = value

    return get, set_


def _named_vector_class(layout: Layout) -> type[NamedVector]:
    namespace = {"LAYOUT": layout, "__slots__": (), "__doc__": layout.doc}
    for field in layout.fields:
        get, set_ = _accessors(field.name, field.size == 1 and not field.per_step)
        get.__name__, get.__doc__ = field.name, field.doc
        set_.__name__, set_.__doc__ = f"set_{field.name}", f"Sets {field.name}: {field.doc}"
        namespace[field.name], namespace[f"set_{field.name}"] = get, set_
    return type(layout.class_name, (NamedVector,), namespace)


CLASSES: dict[str, type[NamedVector]] = {layout.class_name: _named_vector_class(layout) for layout in LAYOUTS}
