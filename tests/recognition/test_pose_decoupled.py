"""TSID's pose error, translation in world axes and rotation in the frame's axes taken apart
(``pose_decoupled``): a candidate of the default library, told from the SE(3) log's pose by
the look-alike rule, and recognized with its gain and target on motions made by our
controller."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from _recognition_cases import moving_names, simulate_tasks
from _synthetic import state

import taskrec
from taskrec.motion import Motion
from taskrec.recognition.candidates import Candidate, default_candidates
from taskrec.recognition.selection import conventions_only
from taskrec.tasks.pose_decoupled import decoupled_log

#: The right hand's displacement [m] and turn [rad]: a large turn, so that the two conventions
#: part ways (they differ by terms of order |θ| |Δp|).
OFFSET = {"translation": [0.1, 0.08, 0.12], "rotation": [0.5, -0.6, 0.4]}
GAIN = 2.0


def _tasks(kind: str) -> list[dict[str, Any]]:
    """The right hand's pose in convention ``kind``."""
    return [{"kind": kind, "frames": ["right_hand"], "gain": GAIN, "offset": OFFSET}]


@pytest.fixture(scope="module")
def motions(talos: taskrec.Robot) -> dict[str, Motion]:
    return {kind: simulate_tasks(talos, _tasks(kind)) for kind in ("pose", "pose_decoupled")}


def test_the_default_library_has_the_hands_decoupled_poses(talos: taskrec.Robot):
    names = {c.name for c in default_candidates(talos)}
    assert {"pose_decoupled:right_hand", "pose_decoupled:left_hand"} <= names


def test_a_decoupled_pose_is_left_to_the_look_alike_pass():
    """The selection works with the pose, which has the same rows; a decoupled pose without
    a pose candidate on its frame is selectable."""
    rows = [[1.0 if i == k else 0.0 for i in range(6)] for k in range(6)]
    right = Candidate("pose", "pose:right_hand", frames=("right_hand",))
    right_tsid = Candidate("pose_decoupled", "pose_decoupled:right_hand", frames=("right_hand",))
    left_tsid = Candidate("pose_decoupled", "pose_decoupled:left_hand", frames=("left_hand",))
    pool = [state(right, rows), state(right_tsid, rows), state(left_tsid, rows)]
    assert conventions_only(pool) == {"pose_decoupled:right_hand"}


@pytest.mark.parametrize(
    "pose_score, decoupled_score, left_out",
    [
        (1e-7, 1e-7, "pose_decoupled:right_hand"),  # both explained: the log6 pose is kept
        (4e-5, 4e-6, "pose:right_hand"),  # only the decoupled one: it is kept
        (4e-5, 3e-5, "pose_decoupled:right_hand"),  # neither: the log6 pose is kept
    ],
)
def test_the_convention_its_model_explains_is_the_one_selected(
    pose_score: float, decoupled_score: float, left_out: str
):
    """Of a frame's pose as log6 and as TSID's decoupled error (the same rows), the selection
    keeps the decoupled one only when it alone is explained by its model down to the noise (a
    TSID hand at high gain: PD fits leave 4e-6 of it and 4e-5 of its log6)."""
    rows = [[1.0 if i == k else 0.0 for i in range(6)] for k in range(6)]
    pose = Candidate("pose", "pose:right_hand", frames=("right_hand",))
    decoupled = Candidate("pose_decoupled", "pose_decoupled:right_hand", frames=("right_hand",))
    pool = [
        state(pose, rows, score=pose_score, law=False),
        state(decoupled, rows, score=decoupled_score, law=False),
    ]
    assert conventions_only(pool) == {left_out}


def test_the_decoupled_error_and_its_jacobian_at_a_known_placement(talos: taskrec.Robot):
    """Translation in world axes, rotation in local axes, and the factor ``[[R, 0], [0,
    Jlog3]]`` that takes the local twist to the error's rate."""
    target = pin.SE3(pin.exp3(np.array([0.2, -0.1, 0.3])), np.array([0.4, -0.3, 0.9]))
    frame = target * pin.SE3(pin.exp3(np.array([0.3, 0.2, -0.4])), np.array([0.05, 0.1, -0.2]))
    errors, factor = decoupled_log(frame.rotation[None], frame.translation[None], target)
    assert np.allclose(errors[0, :3], frame.translation - target.translation)
    assert np.allclose(errors[0, 3:], [0.3, 0.2, -0.4])
    assert np.allclose(factor[0, :3, :3], frame.rotation)
    assert np.allclose(factor[0, :3, 3:], 0.0)
    assert np.allclose(factor[0, 3:, 3:], pin.Jlog3(target.rotation.T @ frame.rotation))


@pytest.mark.parametrize("kind", ["pose", "pose_decoupled"])
def test_recognition_names_the_pose_convention(
    talos: taskrec.Robot, motions: dict[str, Motion], kind: str
):
    """Each convention is recognized as itself, with its gain, and its target where the frame
    ends."""
    motion = motions[kind]
    result = taskrec.recognize(talos, motion)
    name = f"{kind}:right_hand"
    assert result.complete
    assert moving_names(result) == {name}
    found = result.task(name)
    assert found.gain == pytest.approx(GAIN, rel=0.02)
    data = talos.compute_kinematics(motion.q[-1], talos.model.createData())
    end = data.oMf[talos.frame_id("right_hand")]
    target = found.target
    assert np.linalg.norm(np.subtract(target["translation"], end.translation)) < 5e-3
    turn = pin.log3(np.asarray(target["rotation"]).T @ end.rotation)
    assert np.linalg.norm(turn) < 0.02
    assert taskrec.replay(talos, result, motion).joint_rms < 1e-3
