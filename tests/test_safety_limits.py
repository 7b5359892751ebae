"""SafetyLimits: made by keyword from the robot's model, validated where it is
made, each bad value named in one line."""

import numpy as np
import pytest

from cheetah3.hardware.safety_supervisor import SafetyLimits


def test_the_models_limits_are_valid_and_keep_the_models_numbers(description):
    limits = SafetyLimits.from_model(description, max_tilt=0.5)
    np.testing.assert_array_equal(limits.torque, description.effort_limits)
    np.testing.assert_array_equal(limits.position_upper, description.joint_upper_limits)
    assert limits.max_tilt == 0.5 and limits.max_missed_replies == 10


@pytest.mark.parametrize(
    "override, message",
    [
        ({"max_missed_replies": 0}, r"^safety_limits\.max_missed_replies: must be at least 1, got 0$"),
        ({"damping_kd": -3.0}, r"^safety_limits\.damping_kd: must be positive, got -3\.0$"),
        ({"max_tilt": float("nan")}, r"^safety_limits\.max_tilt: must be a finite number, got nan$"),
        ({"torque": np.ones(11)}, r"^safety_limits\.torque: needs 12 finite values"),
        ({"velocity": np.r_[np.ones(11), 0.0]}, r"^safety_limits\.velocity: must be positive for every joint"),
        ({"position_lower": np.full(12, 9.0)}, r"^safety_limits\.position_lower: must lie below position_upper"),
    ],
)
def test_a_bad_limit_is_one_line_naming_it(description, override, message):
    with pytest.raises(ValueError, match=message):
        SafetyLimits.from_model(description, **override)


def test_limits_are_given_by_name(description):
    with pytest.raises(TypeError):
        SafetyLimits(description.effort_limits, description.joint_lower_limits)  # the old positional form
