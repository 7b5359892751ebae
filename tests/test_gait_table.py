"""Gait tables and the contact schedule."""

import numpy as np
import pytest

from cheetah3.gait.gait_table import GaitTable, gait_by_name


def test_trot_contact_sequence():
    trot = gait_by_name("trot")
    # FR and HL together, then FL and HR, each for half of 0.33 s.
    for t, expected in (
        (0.01, [1, 0, 0, 1]),
        (0.16, [1, 0, 0, 1]),
        (0.17, [0, 1, 1, 0]),
        (0.32, [0, 1, 1, 0]),
        (0.34, [1, 0, 0, 1]),
    ):
        np.testing.assert_array_equal(trot.contact_state(t), expected)
    np.testing.assert_allclose(trot.stance_durations, 0.165)
    np.testing.assert_allclose(trot.swing_durations, 0.165)


def test_phase_and_time_to_touchdown():
    trot = gait_by_name("trot")
    t = 0.33 * 0.25  # halfway through the first stance of FR and HL
    np.testing.assert_allclose(trot.phase(t), [0.5, 0.5, 0.5, 0.5])
    np.testing.assert_allclose(trot.time_to_touchdown(t), [0.33 * 0.75, 0.33 * 0.25, 0.33 * 0.25, 0.33 * 0.75])


def test_contact_schedule_over_the_horizon():
    trot = gait_by_name("trot")
    schedule = trot.contact_schedule(0.0, 0.033, 10)
    np.testing.assert_array_equal(schedule[:5], [[1, 0, 0, 1]] * 5)
    np.testing.assert_array_equal(schedule[5:], [[0, 1, 1, 0]] * 5)
    shifted = trot.contact_schedule(0.033, 0.033, 10)
    np.testing.assert_array_equal(shifted[:4], schedule[1:5])
    np.testing.assert_array_equal(shifted[-1], [1, 0, 0, 1])


def test_stand_and_raised_leg():
    np.testing.assert_array_equal(gait_by_name("stand").contact_state(1.234), [1, 1, 1, 1])
    three_legs = GaitTable("three", 0.4, [0.0, 0.0, 0.333, 0.666], [0.0, 0.7, 0.7, 0.7])
    assert all(three_legs.contact_state(t)[0] == 0 for t in np.linspace(0, 1, 17))


def test_bad_tables_and_names():
    with pytest.raises(ValueError, match="unknown gait 'gallop2'"):
        gait_by_name("gallop2")


@pytest.mark.parametrize(
    "fields, message",
    [
        ({"duty_factors": [1.5] * 4}, "duty_factors: each value must lie in [0, 1], got 1.5"),
        ({"period": 0.0}, "period: must be positive, got 0.0"),
        ({"period": True}, "period: must be a number, got True"),
        ({"swing_horizontal_fraction": 1.2}, "swing_horizontal_fraction: must lie in (0, 1], got 1.2"),
        ({"offsets": [0.0, 0.5]}, "offsets: needs 4 values (FR, FL, HR, HL), got [0.0, 0.5]"),
        ({"segments": 2.5}, "segments: must be an integer, got 2.5"),
        ({"horizon": 0}, "horizon: must be at least 1, got 0"),
    ],
)
def test_a_bad_table_is_one_line_naming_the_gait_and_the_field(fields, message):
    with pytest.raises(ValueError) as error:
        GaitTable("bad", **({"period": 0.3} | fields))
    assert str(error.value) == f"gait bad: {message}"
