"""Systems that declare their memory: each discrete or abstract state group
of a LeafSystem declared by name, with its layout (a named vector of
cheetah3.signals) where it has one, and what each of its fields holds, so
that an analysis can walk a diagram's memory without knowing its systems.

A system mixes in DeclaresState and declares each group with
`declare_discrete_state(name, initial, meaning, fields)` or
`declare_abstract_state(name, value, meaning)` in place of Drake's
DeclareDiscreteState / DeclareAbstractState (which they call, in the same
order: a declaration changes neither the order nor the content of the
state); `state_groups()` returns them, name -> StateGroup (kind, index,
layout, fields). `declared_state(diagram)` walks a diagram's subsystems,
nested diagrams included, for every declared group, and
`undeclared_state(diagram)` names the stateful systems that declare none.

What a field holds (its meaning, MEANINGS), in the words an analysis needs
to carry the robot's motion through it: a value in no frame, a torque, a
probability, joint speeds or accelerations, world points or world vectors
(3 an entry), a ground plane (a, b, c of z = a + b x + c y, world), a world
heading (rad), an angle in no frame (rad: a heading error), a canonical
robot state (RobotStateVector), the Kalman filter's state (body position and velocity, the four feet, world), a
decision (a contact decision, schedule, count, stamp or flag, or what
follows the contact schedule alone: nothing a small change of the motion
moves), a record (published for logs; nothing in the loop reads it back) or
a plant's state (the simulated world's, which the plant's coordinates
stand for). A field that is not `carried` is rewritten by the system before
it is read again on a periodic orbit (a plan the MPC replaces at its
update).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import AbstractStateIndex, BasicVector, Diagram, DiscreteStateIndex

from cheetah3.signals.named_vector import NamedVector

MEANINGS: tuple[str, ...] = (
    "value",
    "torque",
    "probability",
    "joint_speed",
    "joint_acceleration",
    "world_points",
    "world_vectors",
    "ground_plane",
    "heading",
    "angle",
    "robot_state",
    "filter",
    "decision",
    "record",
    "plant",
)


@dataclasses.dataclass(frozen=True)
class Held:
    """How a field's values are held (see the module docstring): its
    meaning (one of MEANINGS) and whether it is carried from one tick into
    the next."""

    meaning: str = "value"
    carried: bool = True

    def __post_init__(self) -> None:
        if self.meaning not in MEANINGS:
            raise ValueError(f"state meaning {self.meaning!r} is not one of {', '.join(MEANINGS)}")


@dataclasses.dataclass(frozen=True)
class StateField:
    """A named part of a state group: its `entries` in the group's vector
    and how they are held (a group without a layout is one field named
    after the group)."""

    name: str
    entries: slice
    held: Held

    @property
    def size(self) -> int:
        return self.entries.stop - self.entries.start


@dataclasses.dataclass(frozen=True)
class StateGroup:
    """One declared state group of a system: its name, kind ("discrete" or
    "abstract"), Drake index, layout (a NamedVector class, or None), size
    (entries of a discrete group; None for an abstract one) and fields."""

    name: str
    kind: str
    index: object
    layout: type[NamedVector] | None
    size: int | None
    fields: tuple[StateField, ...]

    def field(self, name: str) -> StateField:
        """The field `name` (a nested layout's as "outer.inner")."""
        for candidate in self.fields:
            if candidate.name == name:
                return candidate
        raise ValueError(f"state group {self.name!r} has no field {name!r}; it has {[f.name for f in self.fields]}")


# a field's description in a declaration: its meaning, a Held, or a nested
# layout with the descriptions of its own fields
FieldSpec = str | Held | tuple


def _held(spec: str | Held) -> Held:
    return spec if isinstance(spec, Held) else Held(spec)


def _layout_fields(
    layout: type[NamedVector], horizon: int, start: int, default: Held, specs: Mapping[str, FieldSpec], prefix: str
) -> list[StateField]:
    names = [field.name for field in layout.LAYOUT.fields]
    unknown = sorted(set(specs) - set(names))
    if unknown:
        raise ValueError(f"{layout.__name__} has no field {unknown[0]!r}; it has {', '.join(names)}")
    fields = []
    for name, entries in layout.slices(horizon).items():
        spec = specs.get(name, default)
        if isinstance(spec, tuple):
            nested, nested_specs = spec
            fields += _layout_fields(nested, 0, start + entries.start, default, nested_specs, f"{prefix}{name}.")
        else:
            fields.append(StateField(prefix + name, slice(start + entries.start, start + entries.stop), _held(spec)))
    return fields


class DiscreteGroup(int):
    """The index of a declared discrete state group: an int to the state's
    accessors (`get_mutable_value(index)`: the binding takes an int at once,
    and Drake's DiscreteStateIndex through a call of its __index__, a fifth
    of a microsecond inside the loop, where a tick makes a dozen), Drake's
    DiscreteStateIndex to DeclareStateOutputPort (DeclaresState's)."""


class AbstractGroup(int):
    """The index of a declared abstract state group (as DiscreteGroup)."""


def _drake_index(index):
    """Drake's typed index of a declared group (other indices as given)."""
    if isinstance(index, DiscreteGroup):
        return DiscreteStateIndex(int(index))
    if isinstance(index, AbstractGroup):
        return AbstractStateIndex(int(index))
    return index


class DeclaresState:
    """Mixin of a LeafSystem that declares its state by name (see the
    module docstring): list it before LeafSystem among the bases. The
    declarations return the groups' indices as DiscreteGroup and
    AbstractGroup, which DeclareStateOutputPort takes."""

    def DeclareStateOutputPort(self, name, state_index):
        """LeafSystem's, taking a DiscreteGroup or AbstractGroup too."""
        return super().DeclareStateOutputPort(name, _drake_index(state_index))

    def discrete_state_ticket(self, index):
        """LeafSystem's, taking a DiscreteGroup too."""
        return super().discrete_state_ticket(_drake_index(index))

    def abstract_state_ticket(self, index):
        """LeafSystem's, taking an AbstractGroup too."""
        return super().abstract_state_ticket(_drake_index(index))

    def _declared(self) -> dict[str, StateGroup]:
        if "_state_group_declarations" not in self.__dict__:
            self._state_group_declarations = {}
        return self._state_group_declarations

    def _record(self, group: StateGroup) -> None:
        declared = self._declared()
        if group.name in declared:
            raise ValueError(f"{type(self).__name__} declares the state group {group.name!r} twice")
        declared[group.name] = group

    def declare_discrete_state(
        self,
        name: str,
        initial: NamedVector | np.ndarray | int,
        meaning: str | Held = "value",
        fields: Mapping[str, FieldSpec] | None = None,
    ):
        """Declares the discrete state group `name` (DeclareDiscreteState)
        and returns its index (a DiscreteGroup). `initial`: a named vector (its layout and
        value), an array (its value) or a size (zeros). `meaning`: how its
        entries are held (a layout's fields not in `fields`, the whole group
        without a layout); `fields`: per layout field, its meaning, a Held
        or (nested NamedVector class, its fields' descriptions)."""
        layout = type(initial) if isinstance(initial, NamedVector) else None
        if layout is None and fields:
            raise ValueError(f"state group {name!r}: fields are described only for a group with a layout")
        if layout is not None:
            value = initial.value()
            horizon = layout.horizon_of(len(value)) if layout.LAYOUT.per_step else 0
            described = _layout_fields(layout, horizon, 0, _held(meaning), fields or {}, "")
        else:
            value = np.zeros(initial) if isinstance(initial, int) else np.asarray(initial, dtype=float)
            described = [StateField(name, slice(0, len(value)), _held(meaning))]
        index = DiscreteGroup(int(self.DeclareDiscreteState(BasicVector(np.array(value, dtype=float)))))
        self._record(StateGroup(name, "discrete", index, layout, len(value), tuple(described)))
        return index

    def declare_abstract_state(self, name: str, value: AbstractValue, meaning: str | Held = "decision"):
        """Declares the abstract state group `name` (DeclareAbstractState)
        holding `value`, and returns its index (an AbstractGroup)."""
        index = AbstractGroup(int(self.DeclareAbstractState(value)))
        self._record(StateGroup(name, "abstract", index, None, None, (StateField(name, slice(0, 0), _held(meaning)),)))
        return index

    def state_groups(self) -> Mapping[str, StateGroup]:
        """name -> StateGroup of every group declared, in declaration order."""
        return MappingProxyType(self._declared())


@dataclasses.dataclass(frozen=True)
class SystemState:
    """A system of a diagram that declares its state: its path from the
    diagram ("controller/leg_controller"), the system and its groups."""

    path: str
    system: DeclaresState
    groups: tuple[StateGroup, ...]


def _leaves(diagram: Diagram, prefix: str = ""):
    for system in diagram.GetSystems():
        path = prefix + system.get_name()
        if isinstance(system, Diagram):
            yield from _leaves(system, path + "/")
        else:
            yield path, system


def declared_state(diagram: Diagram) -> tuple[SystemState, ...]:
    """Every subsystem of `diagram` (nested diagrams walked) that declares
    state groups, ordered by path."""
    found = [
        SystemState(path, system, tuple(system.state_groups().values()))
        for path, system in _leaves(diagram)
        if isinstance(system, DeclaresState) and system.state_groups()
    ]
    return tuple(sorted(found, key=lambda state: state.path))


def undeclared_state(diagram: Diagram) -> tuple[tuple[str, object], ...]:
    """(path, system) of each subsystem of `diagram` with state that it does
    not declare (a Drake system's, e.g. the MultibodyPlant's), by path."""
    found = []
    for path, system in _leaves(diagram):
        context = system.CreateDefaultContext()
        groups = context.num_discrete_state_groups() + context.num_abstract_states()
        declared = len(system.state_groups()) if isinstance(system, DeclaresState) else 0
        if context.num_continuous_states() or groups > declared:
            found.append((path, system))
    return tuple(sorted(found, key=lambda item: item[0]))
