"""Contact detection by probabilistic fusion, in the spirit of the paper's
ref. [25] (Bledt et al., "Contact Model Fusion for Event-Based Locomotion
in Unstructured Terrains", ICRA 2018): three independent estimates of
whether a foot is on the ground, each a probability, fused by multiplying
their odds.

* the gait schedule: in stance the foot is expected down except near the
  ends of the stance, in swing expected up except near its ends;
* the foot height above the estimated ground;
* the vertical ground force the joint torques imply, f = -R J^-T (tau - C qdot - G)
  (eq. 4 solved for the force).

And the ground itself: a plane z = a + b x + c y through the points where
the feet last stood, for the reference height and the footholds on stairs
and slopes (the controller is told nothing of the terrain).

The laws are computed by the compiled core, in the leg controller's tick
(core/include/cheetah3/contact_detection.hpp: ContactDetector, the
probabilities, the ground forces and the plane's fit); their settings are
cheetah3.estimation.estimation_config.ContactDetectionConfig. The schedule and the foot height
are weak evidence (a foot can land early on a stair it did not know of, or
late off a step), the force implied by the torques is strong evidence. The
Python side reads the ground plane the tick publishes (plane_height).
"""

import numpy as np


def plane_height(plane: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """z of the plane (a, b, c) at (x, y)."""
    return plane[0] + plane[1] * np.asarray(x) + plane[2] * np.asarray(y)
