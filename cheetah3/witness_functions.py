"""WithoutWitnessFunctions: the mixin of a Python LeafSystem that has no
witness functions, which keeps Drake's per-step query for them in C++.

The simulator asks the diagram for its active witness functions again after
every step with an unrestricted update (the simulated sensors' RandomSources
make one every tick). pydrake's LeafSystem answers through a trampoline that
looks for a Python override named DoGetWitnessFunctions; in a class with
none the lookup fails (an AttributeError made and cleared, about a
microsecond a system, every tick), since pybind11 remembers a name as not
overridden only when it resolves to a compiled function. Naming Drake's
compiled System.GetWitnessFunctions there makes the first lookup the last:
the trampoline then runs Drake's own DoGetWitnessFunctions (none) in C++.

A system mixes it in ahead of LeafSystem:
`class LegController(DeclaresState, WithoutWitnessFunctions, LeafSystem)`.
"""

from pydrake.systems.framework import System


class WithoutWitnessFunctions:
    """See the module docstring."""

    DoGetWitnessFunctions = System.GetWitnessFunctions


__all__ = ["WithoutWitnessFunctions"]
