"""Configuration types defined once: each field's rules (unit, dimension,
range) beside it, validation from them, and the compiled core's structs
written from the same definition."""

import dataclasses

import pytest

from cheetah3 import _core
from cheetah3.config_fields import FORCE, LENGTH, dimensions, setting, validate
from cheetah3.controller_config import ControllerConfig
from cheetah3.core_structs import core_struct
from cheetah3.estimation.estimation_config import CORE_STRUCTS, ContactDetectionConfig, FilterNoise


@dataclasses.dataclass
class Leg:
    length: float = setting(0.3, unit="m", dimension=LENGTH, above=0.0)
    gains: list[float] = setting(default_factory=lambda: [1.0, 2.0], length=2, minimum=0.0)
    note: str = "front"


@dataclasses.dataclass
class Robot:
    leg: Leg = dataclasses.field(default_factory=Leg)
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
    core = getattr(_core, config_type.__name__)()
    for field in dataclasses.fields(config_type):
        assert getattr(core, field.name) == field.default, field.name
    public = {name for name in dir(core) if not name.startswith("_")}
    assert public == {field.name for field in dataclasses.fields(config_type)}


def test_a_configuration_copies_into_its_core_struct():
    detection = core_struct(ContactDetectionConfig(force_threshold=55.0, early_touchdown=True))
    assert detection.force_threshold == 55.0 and detection.early_touchdown is True
    assert core_struct(FilterNoise(slip_speed=0.7)).slip_speed == 0.7
