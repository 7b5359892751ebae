"""Gait tables: which foot is on the ground when, for every behaviour.

A gait is one cycle of `period` seconds; leg i's stance starts at the fraction
`offsets[i]` of the cycle and lasts `duty_factors[i]` of it. Times given to a
table's methods count from the start of the gait's first cycle. A duty factor of
1 keeps the leg in stance (stand); 0 keeps it in the air (the raised leg of a
3-legged gait). Gaits may carry their own swing height, swing shape and body
height; the gains stay the same for every gait.
"""

import dataclasses

import numpy as np

from cheetah3 import _core
from cheetah3.config_fields import setting, validate

NUM_LEGS = 4
LEGS = ("FR", "FL", "HR", "HL")
EVENT_TIME_TOLERANCE = 1e-9  # s: an event's instant, rounded either way, counts as the new phase's (the core's too)


@dataclasses.dataclass
class GaitTable:
    """name; period (s); offsets and duty_factors (4 each, fractions of the
    cycle, legs FR, FL, HR, HL); optional swing_height and body_height (m),
    the latter held by command segments of this gait that name none;
    optional swing_horizontal_fraction: the part of the swing in which the
    foot covers its horizontal travel, in (0, 1] (None: the controller's
    SwingConfig.horizontal_fraction);
    segments: the MPC steps per cycle, so that the MPC step is
    period / segments and the gait's events fall on step boundaries (the
    paper's horizon of one cycle in 10 to 16 steps, 25 to 50 Hz);
    foothold_offsets: 8 values, (x, y) per leg in the body frame (m), added
    to the nominal footholds below the hips; top_speed: the highest forward
    speed its envelope holds with the default motors (m/s, measured by
    analysis/gait_envelope.py), beyond which a command is allowed but
    warned; None where the gait has none; horizon: the MPC steps this gait
    plans over (None: the controller's mpc.horizon), for a gait whose steps
    are finer than the others' (the pronk's).

    Each field's rules are declared beside it (cheetah3.config_fields),
    checked where a table is made: ValueError "gait NAME: field: what is
    wrong"."""

    name: str = "stand"
    period: float = setting(0.33, unit="s", above=0.0)
    offsets: list[float] = setting(default_factory=lambda: [0.0] * NUM_LEGS, length=NUM_LEGS, entries=LEGS)
    duty_factors: list[float] = setting(
        default_factory=lambda: [1.0] * NUM_LEGS, length=NUM_LEGS, entries=LEGS, minimum=0.0, maximum=1.0
    )
    swing_height: float | None = setting(None, unit="m", above=0.0)
    body_height: float | None = setting(None, unit="m", above=0.0)
    segments: int = setting(10, minimum=1)
    foothold_offsets: list[float] | None = setting(None, unit="m", length=2 * NUM_LEGS)
    swing_horizontal_fraction: float | None = setting(None, above=0.0, maximum=1.0)
    top_speed: float | None = setting(None, unit="m/s", minimum=0.0)
    horizon: int | None = setting(None, minimum=1)

    def __post_init__(self):
        try:
            validate(self)
        except ValueError as error:
            raise ValueError(f"gait {self.name}: {error}") from None
        self._offsets = np.asarray(self.offsets, dtype=float) % 1.0
        self._duty = np.asarray(self.duty_factors, dtype=float)

    @property
    def foothold_offset_array(self) -> np.ndarray:
        """(4, 2) foothold offsets (zeros when the table names none)."""
        if self.foothold_offsets is None:
            return np.zeros((NUM_LEGS, 2))
        return np.asarray(self.foothold_offsets, dtype=float).reshape(NUM_LEGS, 2)

    @property
    def mpc_step(self) -> float:
        """The MPC step that divides this gait's cycle into `segments` (s)."""
        return self.period / self.segments

    @property
    def stance_durations(self) -> np.ndarray:
        """(4,) seconds each leg spends on the ground per cycle."""
        return self._duty * self.period

    @property
    def swing_durations(self) -> np.ndarray:
        """(4,) seconds each leg spends in the air per cycle."""
        return (1.0 - self._duty) * self.period

    def cycle_progress(self, t: float) -> np.ndarray:
        """(4,) fraction of the cycle since each leg's stance began (a
        cycle's start counts as one within 1 ns, as the core's schedule
        counts it)."""
        progress = (t / self.period - self._offsets) % 1.0
        return np.where(progress > 1.0 - EVENT_TIME_TOLERANCE / self.period, 0.0, progress)

    def contact_state(self, t: float) -> np.ndarray:
        """(4,) 1.0 for legs scheduled in stance at time t, else 0.0."""
        return self.leg_state(t)[0]

    def phase(self, t: float) -> np.ndarray:
        """(4,) progress through the current stance or swing, in [0, 1)."""
        return self.leg_state(t)[1]

    def leg_state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact state (1 stance, 0 swing), phase and time to the next
        touchdown (s) of the 4 legs at time t, computed together (by the
        compiled core, whose leg controller computes them every tick)."""
        return _core.gait_leg_state(self.period, self._offsets, self._duty, float(t))

    def time_to_touchdown(self, t: float) -> np.ndarray:
        """(4,) seconds until each leg's next stance begins (for a leg in
        stance: the rest of this stance plus the swing that follows)."""
        return self.leg_state(t)[2]

    def contacts_at(self, times: np.ndarray) -> np.ndarray:
        """(n, 4) contact state of each leg at each of the n times."""
        return _core.gait_contacts_at(self.period, self._offsets, self._duty, np.asarray(times, dtype=float).ravel())

    def timing(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(period, offsets, duty factors) as the core's schedule takes them."""
        return self.period, self._offsets.copy(), self._duty.copy()

    def contact_schedule(self, t: float, dt: float, horizon: int) -> np.ndarray:
        """(horizon, 4) contact of each leg over the MPC steps starting at t,
        each step sampled at its midpoint."""
        return self.contacts_at(t + dt * (np.arange(horizon) + 0.5))


def _gait_library() -> dict[str, GaitTable]:
    """The paper's eight behaviours. Timings from the paper's text where it
    gives them (bound: 90 ms stance, 210 ms swing; pronk: 150 ms stance,
    350 ms flight), otherwise from the MIT code's 10-segment tables of 33 ms
    segments (MIT Cheetah-Software's `OffsetDurationGait` tables in
    `ConvexMPCLocomotion.cpp`)."""
    return {
        "stand": GaitTable("stand", 0.33, [0.0] * 4, [1.0] * 4),
        # Diagonal pairs (FR, HL) and (FL, HR) half a cycle apart.
        "trot": GaitTable("trot", 0.33, [0.0, 0.5, 0.5, 0.0], [0.5] * 4, top_speed=1.5),
        # The trot with a flight phase: 4 of 10 segments on the ground.
        "flying_trot": GaitTable("flying_trot", 0.33, [0.0, 0.5, 0.5, 0.0], [0.4] * 4, top_speed=2.0),
        # Lateral pairs (FR, HR) and (FL, HL).
        "pace": GaitTable("pace", 0.33, [0.5, 0.0, 0.5, 0.0], [0.5] * 4, top_speed=1.25),
        # Front pair, then hind pair: 90 ms stance, 210 ms swing (3.3 Hz).
        "bound": GaitTable("bound", 0.3, [0.5, 0.5, 0.0, 0.0], [0.3] * 4, top_speed=2.5),
        # All four together: 150 ms stance, 350 ms flight; 20 steps of 25 ms
        # (40 Hz), planned over 16 of them (0.4 s, the paper's longest
        # horizon): at 10 steps of 50 ms (20 Hz, below the paper's 25-50 Hz)
        # the stance's three steps left the body pitched 6 to 14 deg at
        # 0.5 m/s, a lift-off nose-down rate the flight could not undo.
        "pronk": GaitTable("pronk", 0.5, [0.0] * 4, [0.3] * 4, top_speed=0.5, segments=20, horizon=16),
        # A rotary gallop: HL, HR, then FR, FL (the footfalls go round the
        # body), each 3 of 10 segments of a 0.27 s cycle on the ground, the
        # swing covering its horizontal travel in its first 90 %; a cycle
        # starts with the hind feet, which a bound's cycle leaves longest in
        # the air. Each foot lands 5 cm inside its hip (0.246 m between left
        # and right feet): a lone stance foot then rolls the body less. With
        # 30 rad/s legs, on the estimator, staircases to 6 m/s held 6 m/s in
        # 8 of 8 (sensor seeds; feet under the hips: 5 of 8, two falls).
        "gallop": GaitTable(
            "gallop",
            0.27,
            [0.3, 0.5, 0.2, 0.0],
            [0.3] * 4,
            swing_horizontal_fraction=0.9,
            foothold_offsets=[0.0, 0.05, 0.0, -0.05, 0.0, 0.05, 0.0, -0.05],
            top_speed=3.0,  # 6 m/s with 30 rad/s legs (actuators.voltage 130)
        ),
        # FR held up; the other three step in turn, two on the ground at a
        # time (the MIT GaitScheduler's THREE_FOOT timing: 0.4 s, 2/3 duty),
        # with the front-left foot brought under the body's centre line.
        "three_legged": GaitTable(
            "three_legged",
            0.4,
            [0.0, 2.0 / 3.0, 0.0, 1.0 / 3.0],
            [0.0] + [2.0 / 3.0] * 3,
            foothold_offsets=[0.0, 0.0, 0.0, -0.17, 0.0, 0.0, 0.0, 0.0],
            top_speed=0.5,
        ),
    }


GAITS: dict[str, GaitTable] = _gait_library()


def gait_by_name(name: str, gaits: dict[str, GaitTable] = GAITS) -> GaitTable:
    """The gait table called `name` in `gaits` (a robot's tables; default:
    the Cheetah 3's); ValueError naming the known gaits otherwise."""
    try:
        return gaits[name]
    except KeyError:
        raise ValueError(f"unknown gait {name!r}; known gaits: {', '.join(sorted(gaits))}") from None
