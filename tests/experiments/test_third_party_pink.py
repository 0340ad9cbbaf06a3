"""The pink generator (:mod:`taskrec.experiments.third_party.pink_controller`).

Runs pink (the ``generators`` extra) on seed-0 scenario 3 of the random series: a hold of the
torso posture, a hold of the left hand's orientation, a moving right-elbow position (which pink
runs as a frame task) and a relative position of the hands (which pink cannot run).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("pink")

from taskrec.experiments.scenarios import RandomScenario, random_scenario, scenario_rng
from taskrec.experiments.third_party import pink_controller
from taskrec.experiments.third_party.job import (
    GeneratedMotion,
    GeneratorError,
    TrueTask,
    controller_job,
    run_job,
)
from taskrec.experiments.third_party.pink_controller import generate_pink
from taskrec.robot import Robot

#: Seed-0 scenario with a moving position task and holds (module doc).
INDEX = 3
#: The truth kind pink reports for each job kind it runs.
KINDS = {
    "posture": "posture",
    "orientation": "orientation",
    "position": "frame",
    "pose": "pose",
    "frame": "frame",
    "com": "com",
}


@pytest.fixture(scope="module")
def scenario(talos: Robot) -> RandomScenario:
    drawn = random_scenario(talos, scenario_rng(0, INDEX))
    kinds = [e["kind"] for e in drawn.entries]
    if "position" not in [e["kind"] for e in drawn.moving_entries] or not any(drawn.holds):
        pytest.skip(f"seed-0 scenario {INDEX} no longer has a moving position and a hold: {kinds}")
    return drawn


@pytest.fixture(scope="module")
def generated(talos: Robot, scenario: RandomScenario) -> GeneratedMotion:
    return generate_pink(talos, scenario)


def _scored(generated: GeneratedMotion) -> list[TrueTask]:
    return [task for task in generated.truth if task.scored]


def _placements(robot: Robot, q: np.ndarray, frame: str) -> list[pin.SE3]:
    """World placements of ``frame`` at every configuration of ``q`` (shape ``(T, nq)``)."""
    data, frame_id = robot.model.createData(), robot.frame_id(frame)
    found = []
    for qk in q:
        pin.framesForwardKinematics(robot.model, data, qk)
        found.append(data.oMf[frame_id].copy())
    return found


def _target_pose(target: Any) -> pin.SE3:
    return pin.SE3(np.array(target["rotation"]), np.array(target["translation"]))


def _errors(robot: Robot, q: np.ndarray, task: TrueTask) -> np.ndarray:
    """pink's error of a true task along ``q``: ``log6(M⁻¹M*)`` rows, or ``q - q*`` [rad]."""
    if task.kind == "posture":
        idx = [robot.model.joints[robot.model.getJointId(j)].idx_q for j in task.joints]
        return q[:, idx] - np.array(task.target)
    placements = _placements(robot, q, task.frames[0])
    if task.kind == "orientation":
        return np.array([pin.log3(m.rotation.T @ np.array(task.target)) for m in placements])
    rows = list(range(6)) if task.dims is None else list(task.dims)
    target = _target_pose(task.target)
    return np.array([pin.log6(m.actInv(target)).vector[rows] for m in placements])


def test_truth_lists_the_kinds_pink_ran(scenario: RandomScenario, generated: GeneratedMotion):
    ran = [e for e in scenario.entries if e["kind"] in KINDS]
    truth = _scored(generated)
    assert [t.kind for t in truth] == [KINDS[e["kind"]] for e in ran]
    assert [t.gain for t in truth] == [e["gain"] for e in ran]
    assert all(t.level == 0 and t.weight == 1.0 for t in truth)
    position = next(t for t in truth if t.kind == "frame")
    assert position.dims == (0, 1, 2) and "local axes" in position.convention
    regularizer = generated.truth[-1]
    assert not regularizer.scored and regularizer.kind == "posture" and regularizer.hold
    assert len(regularizer.joints) == generated.motion.q.shape[1] - 7
    assert regularizer.weight == pytest.approx(1e-3)
    dropped = [d["kind"] for d in generated.info["dropped"]]
    assert dropped == [e["kind"] for e in scenario.entries if e["kind"] not in KINDS]
    assert generated.info["failures"] == 0 and generated.info["versions"]["pin"] == pin.__version__


def test_motion_layout_and_feet_fixed(talos: Robot, generated: GeneratedMotion):
    motion = generated.motion
    assert motion.q.shape == (801, talos.nq)
    np.testing.assert_allclose(np.diff(motion.t), 0.005, atol=1e-12)
    for contact in generated.contacts:
        placements = _placements(talos, motion.q, contact)
        drift = [np.linalg.norm(pin.log6(placements[0].actInv(m)).vector) for m in placements]
        assert max(drift) < 1e-6, contact


def test_holds_hold(talos: Robot, generated: GeneratedMotion):
    holds = [t for t in _scored(generated) if t.hold]
    assert holds
    for task in holds:
        error = np.linalg.norm(_errors(talos, generated.motion.q, task), axis=1)
        assert error.max() < 1e-5, task.name


def test_position_follows_pinks_local_law_not_the_world_one(
    talos: Robot, generated: GeneratedMotion
):
    """pink's error (local log6 rows) shrinks by ``1 - α`` per step up to the QP's second-order
    and regularizer residue (< 1 µm); the world error ``p - p*`` does not, as the elbow turns."""
    task = next(t for t in _scored(generated) if t.kind == "frame" and not t.hold)
    alpha = task.gain * generated.control_period
    local = _errors(talos, generated.motion.q, task)
    target = _target_pose(task.target)
    placements = _placements(talos, generated.motion.q, task.frames[0])
    world = np.array([m.translation - target.translation for m in placements])
    local_gap = np.linalg.norm(local[1:] - (1 - alpha) * local[:-1], axis=1).max()
    world_gap = np.linalg.norm(world[1:] - (1 - alpha) * world[:-1], axis=1).max()
    turned = np.linalg.norm(pin.log3(placements[0].rotation.T @ placements[-1].rotation))
    assert np.linalg.norm(local[-1]) < 1e-3 * np.linalg.norm(local[0])
    assert local_gap < 1e-6
    assert turned > 0.03 and world_gap > 5 * local_gap and world_gap > 3e-6


def _short(scenario: RandomScenario, duration: float) -> RandomScenario:
    return dataclasses.replace(scenario, duration=duration)


def test_log_every_keeps_the_first_and_every_nth_step(talos: Robot, scenario: RandomScenario):
    short = generate_pink(talos, _short(scenario, 0.1), log_every=4)
    np.testing.assert_allclose(short.motion.t, [0.0, 0.02, 0.04, 0.06, 0.08, 0.1], atol=1e-12)
    np.testing.assert_allclose(short.motion.q[0], scenario.q0, atol=1e-12)
    assert short.info["steps"] == 20


def test_failing_script_raises_generator_error(talos: Robot, scenario: RandomScenario):
    with pytest.raises(GeneratorError, match="not installed"):
        generate_pink(talos, _short(scenario, 0.02), options={"solver": "no-such-solver"})
    with pytest.raises(GeneratorError, match="not in"):
        generate_pink(talos, _short(scenario, 0.02), control_period=0.5)


def test_missing_pink_is_a_generator_error(monkeypatch: pytest.MonkeyPatch):
    real = pink_controller.importlib.util.find_spec
    monkeypatch.setattr(
        pink_controller.importlib.util,
        "find_spec",
        lambda name, *a: None if name == "daqp" else real(name, *a),
    )
    with pytest.raises(GeneratorError, match="pip install"):
        pink_controller.pink_python()


def test_frame_rows_and_com_axes_follow_their_gains(talos: Robot, scenario: RandomScenario):
    """A job's frame task (rows of log6, pose target) and com[xy] task, run for 0.2 s: each
    error shrinks by ``1 - α`` per step on its rows, the truth names them as pink ran them."""
    job = controller_job(talos, _short(scenario, 0.2), 0.005)
    hand = talos.frame_name("right_hand")
    start = talos.compute_kinematics(scenario.q0, talos.model.createData())
    goal = start.oMf[talos.frame_id("right_hand")] * pin.exp6(np.array([0.05, 0, 0.03, 0, 0.2, 0]))
    com = np.asarray(start.com[0])[:2] + np.array([0.01, -0.005])
    job["tasks"] = [
        {"name": "frame:right_hand", "kind": "frame", "frames": [hand], "joints": [],
         "dims": [0, 1, 2, 4], "gain": 4.0, "hold": False,
         "target": {"translation": goal.translation.tolist(), "rotation": goal.rotation.tolist()}},
        {"name": "com[xy]", "kind": "com", "frames": [], "joints": [], "dims": [0, 1],
         "gain": 2.0, "hold": False, "target": com.tolist()},
    ]  # fmt: skip
    motion, info = run_job(pink_controller.pink_python(), pink_controller.SCRIPT, job, talos)
    truth = pink_controller.pink_truth(job)
    assert [(t.kind, t.dims) for t in truth[:2]] == [("frame", (0, 1, 2, 4)), ("com", (0, 1))]
    assert info["dropped"] == [] and len(motion.t) == 41
    data, errors = talos.model.createData(), []
    for q in motion.q:
        pin.framesForwardKinematics(talos.model, data, q)
        pin.centerOfMass(talos.model, data, q)
        frame_error = pin.log6(data.oMf[talos.frame_id(hand)].actInv(goal)).vector[[0, 1, 2, 4]]
        errors.append((frame_error, np.asarray(data.com[0])[:2] - com))
    for index, task in enumerate(truth[:2]):
        e = np.array([pair[index] for pair in errors])
        alpha = float(task.gain) * 0.005
        gap = np.linalg.norm(e[1:] - (1 - alpha) * e[:-1], axis=1)
        assert gap.max() < 1e-2 * alpha * np.linalg.norm(e[0]), task.name
