"""Configuration types defined once: each field's rules (unit, dimension,
range) beside it, validation from them, and the compiled core's structs
written from the same definition."""

import dataclasses
import math

import numpy as np
import pytest

from cheetah3 import _core, controller_config
from cheetah3.config_fields import FORCE, LENGTH, dimensions, setting, validate
from cheetah3.controller_config import ControllerConfig, SwingConfig
from cheetah3.core_structs import core_struct
from cheetah3.estimation import estimation_config
from cheetah3.estimation.estimation_config import ContactDetectionConfig, FilterNoise

CORE_STRUCTS = controller_config.CORE_STRUCTS + estimation_config.CORE_STRUCTS


@dataclasses.dataclass
class Leg:
    length: float = setting(0.3, unit="m", dimension=LENGTH, above=0.0)
    gains: list[float] = setting(default_factory=lambda: [1.0, 2.0], length=2, minimum=0.0)
    note: str = "front"


@dataclasses.dataclass
class Robot:
    leg: Leg = dataclasses.field(default_factory=Leg)
    legs: list[Leg] = dataclasses.field(default_factory=list)
    hips: list[float] = setting(default_factory=list, length=(0, 2), entries=("left", "right"))
    steps: int = setting(1, minimum=1)
    walking: bool = True
    weight: float = setting(400.0, unit="N", dimension=FORCE, minimum=0.0, maximum=1000.0)
    reach: float | None = setting(None, unit="m", above=0.0, optional=True)

    def check(self) -> None:
        if self.reach is not None and self.reach < self.leg.length:
            raise ValueError(f"reach: must be at least leg.length ({self.leg.length} m), got {self.reach}")


@pytest.mark.parametrize(
    "robot, message",
    [
        (Robot(leg=Leg(length=0.0)), "robot.leg.length: must be positive, got 0.0"),
        (Robot(leg=Leg(length=float("nan"))), "robot.leg.length: must be a finite number, got nan"),
        (Robot(leg=Leg(gains=[1.0])), "robot.leg.gains: needs 2 values, got [1.0]"),
        (Robot(leg=Leg(gains=[1.0, -1.0])), "robot.leg.gains: each value must not be negative, got -1.0"),
        (Robot(weight=1200.0), "robot.weight: must lie in [0, 1000] N, got 1200.0"),
        (Robot(reach=0.1), "robot.reach: must be at least leg.length (0.3 m), got 0.1"),
        (Robot(weight=True), "robot.weight: must be a number, got True"),
        (Robot(steps=1.5), "robot.steps: must be an integer, got 1.5"),
        (Robot(walking="yes"), "robot.walking: must be true or false, got 'yes'"),
        (Robot(leg=Leg(gains=[1.0, True])), "robot.leg.gains: each value must be a number, got [1.0, True]"),
        (Robot(legs=[Leg(), Leg(length=-1.0)]), "robot.legs[1].length: must be positive, got -1.0"),
        (Robot(hips=[0.1, math.inf]), "robot.hips[1]: must be a finite number, got inf"),
        (Robot(hips=[0.1]), "robot.hips: needs 2 values (left, right) or none, got [0.1]"),
    ],
)
def test_validation_names_the_field_and_the_rule(robot, message):
    with pytest.raises(ValueError) as error:
        validate(robot, "robot")
    assert str(error.value) == message


def test_a_valid_configuration_passes_and_optional_fields_may_be_none():
    validate(Robot(), "robot")
    validate(Robot(reach=0.5), "robot")
    validate(ControllerConfig(), "controller")


def test_dimensions_come_from_the_fields_of_nested_types():
    assert dimensions(Robot) == {"leg.length": LENGTH, "weight": FORCE}
    scaled = dimensions(ControllerConfig)
    assert scaled["contact_detection.force_threshold"] == FORCE
    assert scaled["swing.swing_height"] == LENGTH
    assert "mpc.mu" not in scaled and "mpc.mass" not in scaled  # dimensionless, or taken from the model


@pytest.mark.parametrize("config_type", CORE_STRUCTS)
def test_the_core_struct_has_the_same_fields_and_defaults(config_type):
    """The C++ struct is written from the dataclass: same names, same defaults."""
    core, config = getattr(_core, config_type.__name__)(), config_type()
    for field in dataclasses.fields(config_type):
        assert np.array_equal(getattr(core, field.name), getattr(config, field.name)), field.name
    public = {name for name in dir(core) if not name.startswith("_")}
    assert public == {field.name for field in dataclasses.fields(config_type)}


def test_a_configuration_copies_into_its_core_struct():
    detection = core_struct(ContactDetectionConfig(force_threshold=55.0, early_touchdown=True))
    assert detection.force_threshold == 55.0 and detection.early_touchdown is True
    assert core_struct(FilterNoise(slip_speed=0.7)).slip_speed == 0.7
    swing = core_struct(SwingConfig(natural_frequency=[30.0, 40.0, 50.0], stance_width=0.3))
    np.testing.assert_array_equal(swing.natural_frequency, [30.0, 40.0, 50.0])
    assert swing.stance_width == 0.3 and core_struct(SwingConfig()).stance_width is None


def test_the_leg_law_reads_the_controllers_configurations_not_copies_of_their_fields():
    """The core's leg law holds the generated SwingConfig, StanceConfig and
    ContactDetectionConfig: late_touchdown_speed has one owner, the
    contact detector's configuration."""
    law = _core.LegControlConfig()
    law.contact_detection = core_struct(ContactDetectionConfig(late_touchdown_speed=0.9))
    law.swing = core_struct(SwingConfig(raised_foot_depth=0.2))
    assert law.contact_detection.late_touchdown_speed == 0.9 and law.swing.raised_foot_depth == 0.2
    public = {name for name in dir(law) if not name.startswith("_")}
    assert public == {"swing", "stance", "contact_detection", "period", "gravity", "effort_limits", "hip_positions"}
