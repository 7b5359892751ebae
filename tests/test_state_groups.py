"""Systems that declare their memory (cheetah3.state_groups) and the
stride maps' section coordinates walking those declarations
(analysis.gait_orbit.section_coordinates): the declarations are the state
as Drake holds it, a new declared group enters the coordinates with no
edit to the analysis, and the walk works on MuJoCo's plant too."""

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem

from analysis.gait_orbit import (
    PLANT_COORDINATES,
    GaitCase,
    GaitReturnMap,
    MemoryPart,
    _body_relative,
    _world,
    coordinates_from_robot_state,
    section_coordinates,
)
from cheetah3.controller.leg_controller import LegController
from cheetah3.diagrams.runner import build_diagram
from cheetah3.signals import EstimatorStateVector, FilterStateVector, MpcPlanVector, TickMemoryVector
from cheetah3.state_groups import DeclaresState, Held, declared_state, undeclared_state

TROT = GaitCase("cheetah3", "trot", 0.5)
DUMMY = np.array([0.25, -0.5])


class LegControllerWithDummy(LegController):
    """A leg controller with one more declared group, "dummy" (2 values
    that nothing updates: a memory carried from tick to tick unchanged)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.declare_discrete_state("dummy", DUMMY)


def test_the_declarations_are_the_state_as_drake_holds_it():
    """Every declared group is the context's group of its index, in
    declaration order, of its size and initial value; the layouts' fields
    are named (nested ones as outer.inner) at their entries; only the
    MultibodyPlant (Drake's, which declares nothing) is left undeclared."""
    run = build_diagram(TROT.scenario(1.0))
    context = run.diagram.CreateDefaultContext()
    states = {state.path: state for state in declared_state(run.diagram)}
    assert set(states) == {"controller/gait_clock", "controller/leg_controller", "controller/mpc"}
    for state in states.values():
        system_context = state.system.GetMyContextFromRoot(context)
        discrete = [group for group in state.groups if group.kind == "discrete"]
        assert [int(group.index) for group in discrete] == list(range(system_context.num_discrete_state_groups()))
        for group in discrete:
            assert group.size == system_context.get_discrete_state(group.index).size()
            assert sum(field.size for field in group.fields) == group.size
    legs = states["controller/leg_controller"].system.state_groups()
    groups = ["joint_torques", "leg_state", "swing_targets", "foot_forces", "tick_memory", "non_finite_ticks"]
    assert list(legs) == groups
    memory = legs["tick_memory"]
    assert memory.layout is TickMemoryVector
    stood = memory.field("detector.stood")
    assert stood.held == Held("world_points")
    # after liftoff (12) and last_contact (4), the detector's contact, probability and scheduled (4 each)
    assert stood.entries == slice(28, 40)
    leg_context = states["controller/leg_controller"].system.GetMyContextFromRoot(context)
    held = leg_context.get_discrete_state(memory.index).get_value()
    np.testing.assert_array_equal(held[memory.field("last_contact").entries], -1.0)  # the declared initial value
    plan = states["controller/mpc"].system.state_groups()["plan"]
    assert plan.field("heading").entries == MpcPlanVector.slice("heading", run.controller.horizon)
    assert not plan.field("forces").held.carried
    assert [path for path, _ in undeclared_state(run.diagram)] == ["station/plant"]


def test_a_declaration_is_checked():
    class Twice(DeclaresState, LeafSystem):
        def __init__(self, fields):
            super().__init__()
            self.declare_discrete_state("memory", TickMemoryVector(), fields=fields)

    with pytest.raises(ValueError, match="TickMemoryVector has no field 'lift_off'"):
        Twice({"lift_off": "world_points"})
    with pytest.raises(ValueError, match="'speed' is not one of"):
        Twice({"liftoff": "speed"})
    system = Twice({})
    with pytest.raises(ValueError, match="declares the state group 'memory' twice"):
        system.declare_discrete_state("memory", 3)


def test_the_filters_state_is_held_relative_to_the_body_by_its_layout():
    """A "filter" part (FilterStateVector): its body position relative to
    the plant's body and its velocity in the heading frame, each foot
    relative to the filter's body; and back to the values, exactly."""
    part = MemoryPart(
        "state_estimator.estimator_state.filter",
        "state_estimator",
        "estimator_state",
        EstimatorStateVector.slice("filter"),
        "filter",
    )
    plant = np.zeros(len(PLANT_COORDINATES))
    plant[[0, 1, 2, 5]] = [3.0, -1.0, 0.45, np.pi / 2]  # x, y, z and a quarter turn of yaw
    values = np.arange(FilterStateVector.size(), dtype=float) / 10.0
    body = values[FilterStateVector.slice("position")]
    coordinates = _body_relative(part, values, plant)
    turn_back = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # Rz(pi / 2)^T
    np.testing.assert_allclose(coordinates[FilterStateVector.slice("position")], turn_back @ (body - plant[:3]))
    np.testing.assert_allclose(
        coordinates[FilterStateVector.slice("velocity")], turn_back @ values[FilterStateVector.slice("velocity")]
    )
    feet = values[FilterStateVector.slice("feet")].reshape(-1, 3)
    np.testing.assert_allclose(
        coordinates[FilterStateVector.slice("feet")].reshape(-1, 3), (feet - body) @ turn_back.T, atol=1e-15
    )
    np.testing.assert_allclose(_world(part, coordinates, plant), values, rtol=0, atol=1e-14)


@pytest.mark.closed_loop
def test_a_new_state_group_enters_the_section_coordinates(monkeypatch):
    """A leg controller with one more declared group: its two values are
    two more coordinates of the section, named after it, read from the
    context at the section and written into it by the map (nothing updates
    them, so they return as they were set), and they move nothing else."""
    plain = section_coordinates(build_diagram(TROT.scenario(1.0)).diagram)
    monkeypatch.setattr("cheetah3.diagrams.controller.LegController", LegControllerWithDummy)
    return_map = GaitReturnMap(TROT, settle=1.0)
    names = return_map.coordinates.names
    dummy = [names.index("controller/leg_controller.dummy[0]"), names.index("controller/leg_controller.dummy[1]")]
    assert len(names) == len(plain.names) + 2
    assert [name for i, name in enumerate(names) if i not in dummy] == list(plain.names)
    np.testing.assert_array_equal(return_map.settled[dummy], DUMMY)
    unmoved = return_map(return_map.settled)
    changed = return_map.settled.copy()
    changed[dummy] = [1.5, 2.0]
    returned = return_map(changed)
    np.testing.assert_array_equal(returned[dummy], [1.5, 2.0])
    others = [i for i in range(len(names)) if i not in dummy]
    np.testing.assert_array_equal(returned[others], unmoved[others])


@pytest.mark.closed_loop
def test_the_walk_works_on_a_mujoco_plant():
    """On MuJoCo the same memory is walked (the MujocoPlant's own groups are
    the plant's coordinates, or logs); the plant's coordinates are its
    robot_state's; the map returns the settled orbit within 1 % of each
    coordinate's scale, and moving the robot 0.36 m across the ground at
    the section changes no other coordinate's return (to 1e-9)."""
    return_map = GaitReturnMap(GaitCase("cheetah3", "trot", 0.5, physics="mujoco"), settle=1.0)
    drake = section_coordinates(build_diagram(TROT.scenario(1.0)).diagram)
    assert return_map.coordinates.names == drake.names
    assert return_map.undeclared == ()
    plant = return_map._plant.plant
    truth = plant.GetOutputPort("robot_state").Eval(plant.GetMyContextFromRoot(return_map._section))
    np.testing.assert_array_equal(return_map.settled[:36], coordinates_from_robot_state(truth))
    coordinates = return_map.coordinates
    kept = [i for i in range(len(return_map.settled)) if i not in coordinates.neutral]
    unmoved = return_map(return_map.settled)
    assert np.max(np.abs(unmoved - return_map.settled)[kept] / coordinates.scales[kept]) < 0.01
    moved = return_map.settled.copy()
    moved[[0, 1]] += [0.3, -0.2]
    assert np.abs(return_map(moved)[kept] - unmoved[kept]).max() < 1e-9
