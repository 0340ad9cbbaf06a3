"""placo as a motion generator (:mod:`taskrec.experiments.third_party.placo_controller`).

The truth tests need no placo. The end-to-end tests run placo in its own environment and are
skipped until it is made, once (it downloads about 1 GB):
``python -c "from taskrec.experiments.third_party.placo_controller import placo_python;
placo_python()"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from taskrec.experiments.scenario_checks import build_stack
from taskrec.experiments.scenarios import POSTURE, RandomScenario
from taskrec.experiments.third_party.job import (
    GeneratedMotion,
    GeneratorError,
    controller_job,
    run_job,
)
from taskrec.experiments.third_party.placo_controller import (
    PLACO_DEFAULT_REGULARIZATION,
    PLACO_SCRIPT,
    RELATIVE_IN_A,
    generate_placo,
    placo_options,
    placo_python,
    placo_ready,
    placo_truth,
)
from taskrec.motion import Motion
from taskrec.robot import Robot

DT = 0.005
MAKE_ENV = (
    'python -c "from taskrec.experiments.third_party.placo_controller import placo_python; '
    'placo_python()"'
)
needs_placo = pytest.mark.skipif(
    not placo_ready(), reason=f"the placo environment is not made; make it with {MAKE_ENV}"
)

HAND = {
    "name": "position:right_hand",
    "kind": "position",
    "frames": ["right_hand"],
    "gain": 5.0,
    "offset": [0.08, -0.03, 0.05],
}
LEFT_POSE = {
    "name": "pose:left_hand",
    "kind": "pose",
    "frames": ["left_hand"],
    "gain": 3.0,
    "offset": {"translation": [0.05, 0.02, 0.03], "rotation": [0.1, 0.0, 0.1]},
}
LEFT_ORIENTATION_HOLD = {
    "name": "orientation:left_hand",
    "kind": "orientation",
    "frames": ["left_hand"],
    "gain": 3.0,
}
GAZE = {"name": "gaze:head", "kind": "gaze", "frames": ["head"], "gain": 2.0, "point": [2, 0, 1.3]}
HANDS = {
    "name": "relative_position:left_hand,right_hand",
    "kind": "relative_position",
    "frames": ["left_hand", "right_hand"],
    "gain": 4.0,
    "offset": [0.0, 0.1, 0.0],
}
COM_HOLD = {"name": "com[xy]", "kind": "com", "dims": [0, 1], "gain": 2.0}
NECK = {
    "name": "posture:neck",
    "kind": "posture",
    "joints": ["head_1_joint", "head_2_joint"],
    "gain": 2.0,
    "offset": [0.1, 0.1],
}


def _scenario(robot: Robot, entries: list[dict[str, Any]], duration: float) -> RandomScenario:
    """A hand-made scenario (no draw, no simulation): ``entries`` below both feet, at 5 ms;
    an entry without ``offset`` or ``point`` holds its initial value."""
    q0 = robot.posture(POSTURE)
    stack = build_stack(robot, entries, q0, DT)
    return RandomScenario(
        entries=entries,
        holds=[not ("offset" in e or "point" in e) for e in entries],
        targets=[task.spec() for task in stack.tasks[2:]],
        q0=q0,
        dt=DT,
        duration=duration,
        motion=Motion(np.zeros(1), q0[None].copy(), robot.name, robot.joint_names),
    )


# --- truth (no placo) ----------------------------------------------------------------------


def test_truth_maps_each_kind_in_placo_conventions(talos: Robot) -> None:
    entries = [HAND, LEFT_POSE, GAZE, HANDS, COM_HOLD, NECK]
    job = controller_job(talos, _scenario(talos, entries, 0.1), DT)
    truth = placo_truth(job)
    kinds = [(t.name, t.kind, t.level) for t in truth]
    assert kinds == [
        ("position:right_hand", "position", 0),
        ("pose:left_hand", "position", 1),
        ("pose:left_hand", "orientation", 1),
        ("relative_position:left_hand,right_hand", RELATIVE_IN_A, 1),
        ("com[xy]", "com", 1),
        ("posture:neck", "posture", 1),
        ("regularization", "regularization", 1),
    ]
    hand, pose_position, pose_orientation, hands, com, neck, regularization = truth
    assert hand.weight == 1.0 and hand.gain == 5.0 and hand.frames == ("gripper_right_base_link",)
    assert pose_position.gain == pose_orientation.gain == 3.0
    target = job["tasks"][1]["target"]
    assert pose_position.target == target["translation"]
    assert pose_orientation.target == target["rotation"]
    assert "world axes" in pose_orientation.convention and "not log6" in pose_orientation.convention
    assert com.hold and com.dims == (0, 1) and neck.joints == ("head_1_joint", "head_2_joint")
    assert all(t.scored for t in truth[:-1])
    assert not regularization.scored and regularization.weight == PLACO_DEFAULT_REGULARIZATION
    # placo's relative position is frame B's origin in frame A's axes, its target converted at q0
    data = talos.compute_kinematics(np.asarray(job["q0"]), talos.model.createData())
    rotation_a = data.oMf[talos.frame_id("left_hand")].rotation
    world = np.asarray(job["tasks"][3]["target"])
    np.testing.assert_allclose(hands.target, rotation_a.T @ world, atol=1e-12)
    assert "frame A's axes" in hands.convention


def test_truth_options_soft_drop_and_regularization(talos: Robot) -> None:
    entries = [GAZE, HANDS, HAND]
    scenario = _scenario(talos, entries, 0.1)
    first_dropped = placo_truth(controller_job(talos, scenario, DT))
    assert [(t.kind, t.level) for t in first_dropped] == [
        (RELATIVE_IN_A, 0),
        ("position", 1),
        ("regularization", 1),
    ]
    options = {"hard_first": False, "relative_position": "drop", "regularization": 1e-4}
    soft = placo_truth(controller_job(talos, scenario, DT, options=options))
    assert [(t.kind, t.level, t.weight) for t in soft] == [
        ("position", 0, 1.0),
        ("regularization", 0, 1e-4),
    ]


def test_unknown_options_are_refused() -> None:
    with pytest.raises(GeneratorError, match="unknown placo options"):
        placo_options({"gain": 1.0})
    with pytest.raises(GeneratorError, match="relative_position"):
        placo_options({"relative_position": "world"})
    assert placo_options(None)["hard_first"] is True


# --- end to end (placo's environment) ------------------------------------------------------


@pytest.fixture(scope="module")
def hard_hand(talos: Robot) -> GeneratedMotion:
    """A hard moving right-hand position, a soft left-hand orientation hold, a soft neck
    posture and a gaze (dropped), 1 s at 5 ms."""
    entries = [HAND, LEFT_ORIENTATION_HOLD, NECK, GAZE]
    return generate_placo(talos, _scenario(talos, entries, 1.0), DT)


def _placements(robot: Robot, q: np.ndarray, frame: str) -> list[pin.SE3]:
    data = robot.model.createData()
    fid = robot.frame_id(frame)
    out = []
    for qk in q:
        robot.compute_kinematics(qk, data)
        out.append(pin.SE3(data.oMf[fid]))
    return out


@needs_placo
def test_feet_stay_fixed(talos: Robot, hard_hand: GeneratedMotion) -> None:
    q = hard_hand.motion.q
    assert q.shape == (201, talos.nq)
    np.testing.assert_allclose(hard_hand.motion.t, np.arange(201) * DT, atol=1e-12)
    for foot in ("left_foot", "right_foot"):
        path = _placements(talos, q, foot)
        shift = max(np.linalg.norm(m.translation - path[0].translation) for m in path)
        turn = max(np.linalg.norm(pin.log3(path[0].rotation.T @ m.rotation)) for m in path)
        assert shift < 1e-6 and turn < 1e-6


@needs_placo
def test_hard_position_shrinks_by_one_minus_gain_dt(
    talos: Robot, hard_hand: GeneratedMotion
) -> None:
    hand = hard_hand.truth[0]
    assert (hand.kind, hand.level, hand.gain) == ("position", 0, 5.0)
    path = _placements(talos, hard_hand.motion.q, "right_hand")
    error = np.array([np.linalg.norm(m.translation - hand.target) for m in path])
    assert error[0] > 0.09
    keep = error[:-1] > 0.1 * error[0]
    ratio = error[1:][keep] / error[:-1][keep]
    np.testing.assert_allclose(ratio, 1.0 - 5.0 * DT, atol=1e-4)


@needs_placo
def test_a_hold_holds_and_info_tells_the_configuration(
    talos: Robot, hard_hand: GeneratedMotion
) -> None:
    hold = next(t for t in hard_hand.truth if t.name == "orientation:left_hand")
    assert hold.hold and hold.level == 1
    target = np.asarray(hold.target)
    path = _placements(talos, hard_hand.motion.q, "left_hand")
    assert max(np.linalg.norm(pin.log3(target.T @ m.rotation)) for m in path) < 1e-4
    info = hard_hand.info
    assert info["versions"]["placo"] == "0.10.2" and info["versions"]["pin"] == "3.8.0"
    assert info["steps"] == 200 and info["failures"] == 0
    assert [(t["name"], t["priority"]) for t in info["tasks"]] == [
        ("position:right_hand", "hard"),
        ("orientation:left_hand", "soft"),
        ("posture:neck", "soft"),
    ]
    assert info["dropped"] == [
        {"name": "gaze:head", "kind": "gaze", "reason": "placo 0.10.2 has no gaze task"}
    ]
    assert info["solver"]["regularization"] == PLACO_DEFAULT_REGULARIZATION


@needs_placo
def test_a_frame_the_urdf_lacks_is_added_and_logging_is_subsampled(talos: Robot) -> None:
    robot = talos.copy()
    parent = robot.model.getJointId("arm_right_7_joint")
    placement = pin.SE3(pin.exp3(np.array([0.3, -0.2, 0.5])), np.array([0.02, -0.05, -0.12]))
    robot.model.addFrame(pin.Frame("tool_tip", parent, 0, placement, pin.OP_FRAME))
    tool = {"name": "position:tool", "kind": "position", "frames": ["tool_tip"], "gain": 4.0,
            "offset": [0.05, 0.0, 0.05]}  # fmt: skip
    made = generate_placo(robot, _scenario(robot, [tool], 0.2), DT, log_every=4)
    assert made.info["frames_added"] == ["tool_tip"]
    np.testing.assert_allclose(made.motion.t, np.arange(11) * 4 * DT, atol=1e-12)
    path = _placements(robot, made.motion.q, "tool_tip")
    error = np.array([np.linalg.norm(m.translation - made.truth[0].target) for m in path])
    np.testing.assert_allclose(error[1:] / error[:-1], (1.0 - 4.0 * DT) ** 4, atol=2e-4)


@needs_placo
def test_the_script_refuses_a_bad_job(talos: Robot) -> None:
    job = controller_job(talos, _scenario(talos, [HAND], 0.05), DT, options={"gain": 2.0})
    with pytest.raises(GeneratorError, match="unknown options"):
        run_job(placo_python(), PLACO_SCRIPT, job, talos)


@needs_placo
def test_relative_position_follows_the_law_in_frame_a_axes(talos: Robot) -> None:
    made = generate_placo(talos, _scenario(talos, [HANDS], 0.5), DT)
    relative = made.truth[0]
    assert relative.kind == RELATIVE_IN_A
    data = talos.model.createData()
    errors = []
    for q in made.motion.q:
        talos.compute_kinematics(q, data)
        a, b = data.oMf[talos.frame_id("left_hand")], data.oMf[talos.frame_id("right_hand")]
        in_a = a.rotation.T @ (b.translation - a.translation)
        errors.append(np.linalg.norm(in_a - relative.target))
    error = np.asarray(errors)
    keep = error[:-1] > 0.1 * error[0]
    np.testing.assert_allclose(error[1:][keep] / error[:-1][keep], 1.0 - 4.0 * DT, atol=1e-4)
