"""The TSID generator (:mod:`taskrec.experiments.third_party.tsid_controller`).

The truth of a job is checked always; the end-to-end tests run TSID and need its environment,
made once (it compiles libtsid, about 10 min on two cores) by
``python -c "from taskrec.experiments.third_party.tsid_controller import tsid_python;
tsid_python()"``; they are skipped until then.
"""

from __future__ import annotations

import ast
from typing import Any

import numpy as np
import pytest

from taskrec.experiments.scenario_checks import build_stack
from taskrec.experiments.scenarios import POSTURE, RandomScenario
from taskrec.experiments.third_party.job import GeneratedMotion, controller_job
from taskrec.experiments.third_party.tsid_controller import (
    TSID_DEFAULTS,
    TSID_SCRIPT,
    generate_tsid,
    pd_gains,
    tsid_environment_ready,
    tsid_truth,
)
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.tasks import TASK_KINDS

HAND = {
    "name": "position:right_hand",
    "kind": "position",
    "frames": ["right_hand"],
    "gain": 5.0,
    "offset": [0.08, -0.03, 0.05],
}
MIXED = [
    {"name": "com[xy]", "kind": "com", "dims": [0, 1], "gain": 2.0},
    {
        "name": "pose:left_hand",
        "kind": "pose",
        "frames": ["left_hand"],
        "gain": 3.0,
        "offset": {"translation": [0.05, 0.02, 0.03], "rotation": [0.0, 0.1, 0.1]},
    },
    {
        "name": "orientation:head",
        "kind": "orientation",
        "frames": ["head"],
        "gain": 4.0,
        "offset": [0.0, 0.1, 0.05],
    },
    {
        "name": "relative_position:left_hand,right_hand",
        "kind": "relative_position",
        "frames": ["left_hand", "right_hand"],
        "gain": 1.0,
    },
    {
        "name": "posture:arm_right_4_joint",
        "kind": "posture",
        "joints": ["arm_right_4_joint"],
        "gain": 2.5,
        "offset": [0.2],
    },
]
FOOT_TOLERANCE = 1e-4  # m

needs_tsid = pytest.mark.skipif(
    not tsid_environment_ready(),
    reason="TSID's environment is not made: run python -c 'from taskrec.experiments."
    "third_party.tsid_controller import tsid_python; tsid_python()' (compiles ~10 min)",
)


def _scenario(robot: Robot, entries: list[dict[str, Any]], duration: float) -> RandomScenario:
    """A hand-made scenario (no draw, no simulation): ``entries`` below both feet; an entry
    without an offset holds its initial value."""
    q0 = robot.posture(POSTURE)
    stack = build_stack(robot, entries, q0, 0.005)
    return RandomScenario(
        entries=entries,
        holds=["offset" not in e for e in entries],
        targets=[task.spec() for task in stack.tasks[2:]],
        q0=q0,
        dt=0.005,
        duration=duration,
        motion=Motion(np.zeros(1), q0[None, :], robot.name, robot.joint_names),
    )


def test_truth_kinds_gains_and_conventions(talos: Robot) -> None:
    job = controller_job(talos, _scenario(talos, MIXED, 1.0), 0.001, 5)
    truth = tsid_truth(job)
    assert [t.name for t in truth] == [
        "com[xy]",
        "pose:left_hand",
        "orientation:head",
        "posture:arm_right_4_joint",
        "regularizer",
    ]
    assert [t.kind for t in truth] == ["com", "pose_decoupled", "orientation", "posture", "posture"]
    assert "pose_decoupled" in TASK_KINDS  # a task kind, and a candidate, of recognition
    assert all(t.level == 0 and t.gain is None and t.convention for t in truth)
    com, pose = truth[0], truth[1]
    assert com.dims == (0, 1) and com.hold and not pose.hold
    assert com.stiffness == pytest.approx(4.0) and com.damping == pytest.approx(4.0)
    assert pose.frames == ("gripper_left_base_link",)
    assert truth[3].joints == ("arm_right_4_joint",)
    regularizer = truth[-1]
    assert not regularizer.scored and regularizer.hold
    assert regularizer.weight == TSID_DEFAULTS["regularizer_weight"]
    assert len(regularizer.joints) == talos.nv - 6 and "root_joint" not in regularizer.joints
    assert all(t.scored for t in truth[:-1])


def test_truth_follows_options(talos: Robot) -> None:
    options = {"zeta": 0.5, "weight": 10.0, "regularizer_weight": 1e-4}
    job = controller_job(talos, _scenario(talos, [HAND], 1.0), 0.001, 5, options)
    hand, regularizer = tsid_truth(job)
    assert (hand.kind, hand.dims, hand.weight) == ("position", None, 10.0)
    assert (hand.stiffness, hand.damping) == pytest.approx((25.0, 5.0))
    assert regularizer.weight == 1e-4
    assert tsid_truth(job, {})[0].weight == TSID_DEFAULTS["weight"]
    assert pd_gains(2.0, 1.0) == (4.0, 4.0)


def test_script_is_standalone_and_shares_defaults() -> None:
    tree = ast.parse(TSID_SCRIPT.read_text())
    imported = {
        alias.name.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    } | {
        node.module.split(".")[0]
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        if node.module
    }
    assert "taskrec" not in imported and {"tsid", "pinocchio", "numpy"} <= imported
    defaults = next(
        ast.literal_eval(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.AnnAssign)
        and isinstance(node.target, ast.Name)
        and node.target.id == "DEFAULTS"
        and node.value is not None
    )
    assert {k: defaults[k] for k in TSID_DEFAULTS} == TSID_DEFAULTS


def _feet_drift(robot: Robot, generated: GeneratedMotion) -> float:
    """The largest distance [m] of a contact frame from its initial position."""
    data = robot.model.createData()
    ids = [robot.frame_id(c) for c in generated.contacts]
    start = None
    worst = 0.0
    for q in generated.motion.q:
        robot.compute_kinematics(q, data)
        now = np.array([data.oMf[i].translation for i in ids])
        start = now if start is None else start
        worst = max(worst, float(np.abs(now - start).max()))
    return worst


def _errors(robot: Robot, scenario: RandomScenario, motion: Motion, index: int) -> np.ndarray:
    """Task ``index``'s error (our convention) at each sample, shape ``(T, dim)``."""
    task = build_stack(robot, scenario.entries, scenario.q0, scenario.dt).tasks[2 + index]
    data = robot.model.createData()
    out = []
    for q in motion.q:
        robot.compute_kinematics(q, data)
        out.append(task.error(robot, data))
    return np.array(out)


@needs_tsid
def test_position_alone_is_critically_damped(talos: Robot) -> None:
    scenario = _scenario(talos, [HAND], 1.5)
    generated = generate_tsid(talos, scenario)
    motion = generated.motion
    assert motion.t.shape == (301,) and motion.t[1] == pytest.approx(0.005)
    assert generated.info["qp_failures"] == 0 and generated.info["dropped"] == []
    assert generated.info["joint_bounds"]
    assert [t.kind for t in generated.truth] == ["position", "posture"]
    assert _feet_drift(talos, generated) < FOOT_TOLERANCE
    e = _errors(talos, scenario, motion, 0)
    lam = HAND["gain"]
    closed = e[0] * ((1 + lam * motion.t) * np.exp(-lam * motion.t))[:, None]
    assert np.abs(e - closed).max() < 0.02 * np.abs(e[0]).max()
    h = motion.t[1] - motion.t[0]
    velocity = (e[2:] - e[:-2]) / (2 * h)
    acceleration = (e[2:] - 2 * e[1:-1] + e[:-2]) / h**2
    rows = np.column_stack([e[1:-1].ravel(), velocity.ravel()])
    kp, kd = np.linalg.lstsq(rows, -acceleration.ravel(), rcond=None)[0]
    truth = generated.truth[0]
    assert kp == pytest.approx(truth.stiffness, rel=0.05)
    assert kd == pytest.approx(truth.damping, rel=0.05)


@needs_tsid
def test_mixed_stack_holds_feet_and_reports_drops(talos: Robot) -> None:
    scenario = _scenario(talos, MIXED, 1.0)
    generated = generate_tsid(talos, scenario)
    info = generated.info
    assert [d["name"] for d in info["dropped"]] == ["relative_position:left_hand,right_hand"]
    assert [t["name"] for t in info["tasks"]] == [t.name for t in generated.truth[:-1]]
    assert info["versions"]["tsid"] == "1.10.0" and info["versions"]["pin"] == "4.0.0"
    assert _feet_drift(talos, generated) < FOOT_TOLERANCE
    com = _errors(talos, scenario, generated.motion, 0)
    assert np.abs(com).max() < 5e-3  # the held centre of mass stays within a few mm
    posture = _errors(talos, scenario, generated.motion, 4)
    assert abs(posture[-1, 0]) < 0.5 * abs(posture[0, 0])
