"""Contacts: frames a motion keeps fixed, found in the data or checked when the user names them.

A contact is a prior constraint of recognition (a foot on the ground): its six Jacobian rows are
removed from the motion before any task is looked for. A frame is fixed when, over the whole
motion, its origin stays within ``5 σ_p + POSITION_TOLERANCE`` of where it started and its
rotation within ``5 σ_r + ANGLE_TOLERANCE``, with ``σ_p``, ``σ_r`` the encoder noise carried to the
frame through its Jacobian. The tolerances allow the millimetre drift of a stack-of-tasks contact
during fast motions; a stepping or kicking foot moves centimetres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.kinematics import FramePath
from taskrec.recognition.features import feature_noise

#: Drift [m] of a held contact that is still a contact.
POSITION_TOLERANCE = 5e-3
#: Rotation [rad] of a held contact that is still a contact.
ANGLE_TOLERANCE = 0.02
#: Multiple of the noise σ a fixed frame's deviation may reach.
NOISE_MULTIPLE = 5.0


@dataclass
class FrameMotion:
    """How far a frame moved from its initial placement.

    Attributes:
        displacement: Largest distance of its origin from the initial one [m].
        rotation: Largest rotation angle from the initial orientation [rad].
        position_limit: The displacement a fixed frame may show [m].
        angle_limit: The rotation a fixed frame may show [rad].
    """

    displacement: float
    rotation: float
    position_limit: float
    angle_limit: float

    @property
    def fixed(self) -> bool:
        """True when the frame moved less than both limits (it can be a contact)."""
        return self.displacement <= self.position_limit and self.rotation <= self.angle_limit


def frame_motion(path: FramePath, sigma_q: np.ndarray, slip: float = 0.0) -> FrameMotion:
    """Measure a frame's motion along ``path`` given the encoder noise per coordinate.

    ``slip`` [m] widens the position limit for a contact known to slide; such a contact may
    also turn as it slides (a foot pivots on its toe, or rolls from heel to toe), so its
    rotation is not bounded."""
    displacement = np.linalg.norm(path.translations - path.translations[0], axis=1)
    relative = np.einsum("ji,tjk->tik", path.rotations[0], path.rotations)
    angles = np.array([np.linalg.norm(pin.log3(r)) for r in relative])
    sigma = feature_noise(path.jacobians, sigma_q)
    sigma_p = float(np.linalg.norm(sigma[:3]))
    sigma_r = float(np.linalg.norm(sigma[3:]))
    return FrameMotion(
        float(displacement.max()),
        float(angles.max()),
        NOISE_MULTIPLE * sigma_p + POSITION_TOLERANCE + slip,
        NOISE_MULTIPLE * sigma_r + ANGLE_TOLERANCE if slip == 0.0 else np.inf,
    )
