"""The state estimator's configuration: the contact detector's settings and
the position/velocity filter's noises, each field with its unit, dimension
and range (cheetah3.config_fields). These are the one definition of both
types: the compiled core's structs of the same names and fields, their
defaults and their bindings are written from this file when the core is
built (core/generate_config_structs.py), and cheetah3.core_structs copies a
configuration into its core struct. This module imports nothing but the
standard library and cheetah3.config_fields, so that the build can read it
before the core exists.
"""

import dataclasses

from cheetah3.config_fields import FORCE, LENGTH, SPEED, setting


@dataclasses.dataclass
class ContactDetectionConfig:
    """The contact detector's settings (the fusion of ref. [25]).

    enabled: false passes the gait schedule through unchanged.
    early_touchdown: also put a swing foot that lands early in stance at
    once. Off by default: together with the late-touchdown search it made a
    2 m/s bound fall (at 3.7 s; either one alone keeps it up), and the blind
    stairs succeed in about half the debris layouts with it or without it.
    phase_sigma: width of the schedule's uncertainty at the ends of stance
    and swing (fraction of the phase). height_sigma (m) and height_offset (m):
    the foot counts as down below about height_offset above the ground.
    force_threshold and force_sigma (N): the vertical force at which contact
    is as likely as not, and its spread. late_touchdown_speed (m/s): how fast
    a late foot keeps moving down; max_extension (m): how far below its
    planned foothold it searches before it is put in stance anyway.
    early_phase: a swing foot can land early from this swing phase on, and
    only between early_min_height and early_height (m) above the ground
    plane: on level ground a foot that lands a little before its time, at
    the plane, stays on schedule (switching it to stance early cost a 1 m/s
    bound 10 % of its speed); one stopped above the plane (a stair) does not.
    early_liftoff: a stance foot found more than liftoff_height (m) above
    the ground plane with less than force_threshold under it has left the
    ground before its time (it slipped, or the leg ran out of reach at the
    end of a fast stance); it is out of stance until it touches down again,
    so that the MPC plans no force for it and its leg is not driven by
    eq. 4 against nothing (in a 3 m/s gallop such legs whipped at 27 rad/s).
    standing_speed (m/s): a foot in stance, loaded, and slower than this
    (world frame) marks the ground where it stands, for the ground plane.
    """

    enabled: bool = True
    early_touchdown: bool = False
    phase_sigma: float = setting(0.1, above=0.0, maximum=1.0)
    height_sigma: float = setting(0.015, unit="m", dimension=LENGTH, above=0.0)
    height_offset: float = setting(0.02, unit="m", dimension=LENGTH, minimum=0.0)
    force_threshold: float = setting(40.0, unit="N", dimension=FORCE, minimum=0.0)
    force_sigma: float = setting(15.0, unit="N", dimension=FORCE, above=0.0)
    late_touchdown_speed: float = setting(0.6, unit="m/s", dimension=SPEED, minimum=0.0)
    max_extension: float = setting(0.12, unit="m", dimension=LENGTH, minimum=0.0)
    early_phase: float = setting(0.5, minimum=0.0, maximum=1.0)
    early_height: float = setting(0.2, unit="m", dimension=LENGTH, above=0.0)
    early_min_height: float = setting(0.015, unit="m", dimension=LENGTH, minimum=0.0)
    early_liftoff: bool = True
    liftoff_height: float = setting(0.04, unit="m", dimension=LENGTH, above=0.0)
    standing_speed: float = setting(0.3, unit="m/s", dimension=SPEED, above=0.0)

    def check(self) -> None:
        """The rules between fields (validate() checks each field first)."""
        if not self.early_min_height < self.early_height:
            raise ValueError(
                f"early_min_height: must be below early_height ({self.early_height} m), got {self.early_min_height}"
            )


@dataclasses.dataclass
class FilterNoise:
    """Noise settings of the position/velocity filter (the MIT defaults):
    process noise scales for position, velocity and feet; measurement noises
    of foot position and velocity; trust window (fraction of a stance at
    each end with reduced trust), the suspicion factor, and the speed at
    which a stance foot's disagreement with the others counts as a slip."""

    process_position: float = setting(0.02, above=0.0)
    process_velocity: float = setting(0.02, above=0.0)
    process_foot: float = setting(0.002, above=0.0)
    measurement_position: float = setting(0.001, above=0.0)
    measurement_velocity: float = setting(0.1, above=0.0)
    trust_window: float = setting(0.2, minimum=0.0, maximum=0.5)
    suspicion: float = setting(100.0, minimum=0.0)
    slip_speed: float = setting(0.3, unit="m/s", dimension=SPEED, above=0.0)


# the configuration types the compiled core holds as structs of its own
CORE_STRUCTS = (ContactDetectionConfig, FilterNoise)
