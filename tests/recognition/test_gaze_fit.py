"""The gaze point's fit (:mod:`taskrec.recognition.gaze_fit`)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def test_gaze_fit_jacobian_matches_finite_differences() -> None:
    """The analytic Jacobian of the gaze fit's residual, in front of and behind the frame."""

    from taskrec.kinematics import FramePath
    from taskrec.recognition.gaze_fit import _jacobian, _residual

    rng = np.random.default_rng(0)
    samples = 30
    rotations = np.array([pin.exp3(rng.normal(scale=0.3, size=3)) for _ in range(samples)])
    path = FramePath(rotations, rng.normal(scale=0.1, size=(samples, 3)), np.zeros((samples, 6, 5)))
    t = np.arange(samples) * 0.02
    for x in (np.array([1.5, 0.2, -0.1, np.log(2.0)]), np.array([-0.5, 0.1, 0.0, 0.3])):
        numeric = np.zeros((3 * samples, 4))
        for i in range(4):
            step = np.zeros(4)
            step[i] = 1e-7
            numeric[:, i] = (_residual(t, path, x + step) - _residual(t, path, x - step)) / 2e-7
        np.testing.assert_allclose(_jacobian(t, path, x), numeric, atol=1e-6)
