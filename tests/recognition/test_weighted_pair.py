"""Two tasks sharing a weighted QP's level (:mod:`taskrec.recognition.weighted_pair`), read on
a motion of pink's (dev draw 5 of the benchmark's series 0: the right hand's pose and the
right elbow's position at one weight, which the arm cannot both meet) and, where its
environment is made, of placo's (the same draw)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.recognition import pipeline
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem
from taskrec.recognition.weighted_pair import fit_alone, fit_weighted_pair, supports_pair

DRAW = 5
HAND_GAIN, ELBOW_GAIN = 8.81, 6.29  # the draw's true gains [1/s], weight ratio 1
OTHERS = ("orientation:left_hand", "orientation:torso")


def _first_selection(
    robot: taskrec.Robot, motion: taskrec.Motion, monkeypatch: pytest.MonkeyPatch
) -> tuple[Problem, dict[str, CandidateState]]:
    """The problem and the candidates the recognizer's first selection works on."""
    seen: dict[str, Any] = {}
    select = pipeline.select

    def capture(problem: Problem, pool: list[CandidateState]) -> Any:
        seen.setdefault("first", (problem, list(pool)))
        return select(problem, pool)

    monkeypatch.setattr(pipeline, "select", capture)
    taskrec.recognize(robot, motion)
    problem, pool = seen["first"]
    return problem, {cand.name: cand for cand in pool}


def _generated(generator: str, robot: taskrec.Robot, sigma: float) -> taskrec.Motion:
    from taskrec.experiments.third_party.generators import generate

    motion = generate(generator, robot, random_scenario(robot, scenario_rng(0, DRAW))).motion
    if sigma:
        noise = taskrec.EncoderNoise(
            joints=sigma, seed=int(np.random.SeedSequence([0, DRAW, 1]).generate_state(1)[0])
        )
        motion = taskrec.add_encoder_noise(robot, motion, noise)
    return motion


@pytest.fixture(scope="module")
def talos() -> taskrec.Robot:
    return taskrec.load_robot("talos")


def test_pinks_conflicting_hand_and_elbow_read_as_one_weighted_level(
    talos: taskrec.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """At σ = 1e-4 the hand alone leaves far more than noise does; with the elbow's local
    position at its weight the pair is supported, at a weight ratio near 1 and the true gains
    within 5 %; a candidate the conflict does not involve (the CoM) is not."""
    pytest.importorskip("pink")
    problem, pool = _first_selection(talos, _generated("pink", talos, 1e-4), monkeypatch)
    others = [pool[name] for name in OTHERS]
    hand = pool["pose:right_hand"]
    alone = fit_alone(problem, hand, others)
    assert alone.residual > 10 * problem.settings.significance * alone.noise
    elbow = pool["frame:right_elbow[012]"]
    pair = fit_weighted_pair(problem, hand, elbow, others)
    assert supports_pair(problem, alone, pair, elbow, others, hand)
    assert 0.75 < pair.weight_ratio < 1.33
    np.testing.assert_allclose(pair.gains, [HAND_GAIN, ELBOW_GAIN], rtol=0.05)
    assert pair.residual < alone.residual / 10
    com = pool["com"]
    assert not supports_pair(
        problem, alone, fit_weighted_pair(problem, hand, com, others), com, others, hand
    )


def _placo_ready() -> bool:
    from taskrec.experiments.third_party.placo_controller import placo_ready

    return bool(placo_ready())


@pytest.mark.skipif(not _placo_ready(), reason="the placo environment is not made")
def test_placos_noise_free_conflict_is_recovered_exactly(
    talos: taskrec.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """placo runs the hand (decoupled pose) and the elbow's world position in one weighted
    level with a damping of the velocity: noise-free, the pair law holds to rounding, with
    the weight ratio 1 and the true gains, where the hand alone leaves a fifth of the motion."""
    problem, pool = _first_selection(talos, _generated("placo", talos, 0.0), monkeypatch)
    others = [pool[name] for name in OTHERS]
    hand, elbow = pool["pose_decoupled:right_hand"], pool["position:right_elbow"]
    alone = fit_alone(problem, hand, others)
    pair = fit_weighted_pair(problem, hand, elbow, others)
    assert alone.residual > 0.1 * alone.total
    assert pair.residual < 1e-8 * pair.total
    assert pair.weight_ratio == pytest.approx(1.0, rel=1e-3)
    np.testing.assert_allclose(pair.gains, [HAND_GAIN, ELBOW_GAIN], rtol=1e-3)
    assert supports_pair(problem, alone, pair, elbow, others, hand)


def _weighted_arm_motion(robot: taskrec.Robot, ratio: float) -> taskrec.Motion:
    """3 s at 200 Hz of a weighted least squares on the right arm's 7 joints (the rest still):
    the hand's pose (gain 6) and the elbow's world position (gain 4, weight ``ratio``) driven
    to targets the arm cannot reach together."""
    import pinocchio as pin

    from taskrec.tasks import PoseTask, PositionTask

    model, dt = robot.model, 0.005
    q = robot.posture().copy()
    data = robot.compute_kinematics(q, model.createData())
    hand = data.oMf[robot.frame_id("right_hand")]
    elbow = data.oMf[robot.frame_id("right_elbow")].translation
    turned = hand.rotation @ pin.exp3(np.array([0.0, 0.25, 0.1]))
    tasks = [
        PoseTask(
            robot,
            "right_hand",
            pin.SE3(turned, hand.translation + np.array([0.08, -0.05, 0.1])),
            6.0,
        ),
        PositionTask(robot, "right_elbow", elbow + np.array([-0.06, -0.06, 0.04]), 4.0),
    ]
    weights = np.sqrt([1.0, ratio])
    arm = [model.joints[model.getJointId(f"arm_right_{i}_joint")].idx_v for i in range(1, 8)]
    samples = [q.copy()]
    for _ in range(600):
        data = robot.compute_kinematics(q, data)
        rows = [
            w * task.jacobian(robot, data)[:, arm] for w, task in zip(weights, tasks, strict=True)
        ]
        wanted = [
            -w * task.gain * task.error(robot, data) for w, task in zip(weights, tasks, strict=True)
        ]
        v = np.zeros(robot.nv)
        v[arm] = np.linalg.lstsq(np.vstack(rows), np.concatenate(wanted), rcond=None)[0]
        q = pin.integrate(model, q, v * dt)
        samples.append(q.copy())
    return taskrec.Motion(
        np.arange(len(samples)) * dt, np.array(samples), robot.name, robot.joint_names
    )


def test_a_stack_missing_its_weighted_partner_gets_it_back(
    talos: taskrec.Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Of the weighted arm motion (σ = 1e-4), a stack with the hand's pose but not the elbow
    leaves motion: the weighted level found adds the elbow at the hand's priority, with a
    weight ratio and gains near the true ones. (The pose candidate's error is ``log6`` from
    the first sample, not from the target, which biases the elbow's gain by about 10 % on
    this motion's 0.27 rad turn.) The CoM, which no conflict involves, is not paired."""
    from taskrec.recognition.priority import Estimate
    from taskrec.recognition.weighted_levels import find_weighted_level, with_weighted_level

    motion = taskrec.add_encoder_noise(
        talos, _weighted_arm_motion(talos, 0.5), taskrec.EncoderNoise(joints=1e-4, seed=3)
    )
    problem, pool = _first_selection(talos, motion, monkeypatch)
    holds = [pool["orientation:torso"], pool["position:torso"]]
    hand = pool["pose:right_hand"]
    stack = [*holds, hand]
    evidence = {"orientation:torso": "hold", "position:torso": "hold", hand.name: "law"}
    level = find_weighted_level(problem, list(pool.values()), stack, evidence)
    assert level is not None and level.first is hand
    assert level.second.name in ("position:right_elbow", "frame:right_elbow[012]")
    assert level.fit.weight_ratio == pytest.approx(0.5, rel=0.15)
    np.testing.assert_allclose(level.fit.gains, [6.0, 4.0], rtol=0.15)
    estimates = {c.name: Estimate(1, None, None, "hold") for c in holds}
    estimates[hand.name] = Estimate(1, 6.0, np.zeros(6), "hierarchy")
    ordered, estimates, evidence, weights = with_weighted_level(level, stack, estimates, evidence)
    assert [c.name for c in ordered] == [*(c.name for c in stack), level.second.name]
    assert estimates[level.second.name].priority == 1
    assert evidence[level.second.name] == "weighted" == estimates[hand.name].source
    assert weights == {hand.name: 1.0, level.second.name: level.fit.weight_ratio}
    assert find_weighted_level(problem, list(pool.values()), ordered, evidence) is None


def test_a_weighted_tasks_weight_is_in_its_table_text_and_reads_back() -> None:
    """The terminal table and the report show a weighted level's weight; the JSON keeps it."""
    from taskrec.recognition.result import RecognizedTask, result_from_dict

    task = RecognizedTask(
        "position:right_elbow", "position", ["right_elbow"], [], [0, 1, 2], 4.0,
        [0.1, -0.3, 0.9], None, 0.01, True, 1, estimate="weighted", weight=0.5,
    )  # fmt: skip
    assert task.law_text() == "weight 0.5 in a weighted level"
    plain = RecognizedTask("com", "com", [], [], [0, 1, 2], 2.0, [0, 0, 1], None, 0.0, True, 2)
    assert plain.law_text() == ""
    result = taskrec.RecognitionResult("talos", [], [task], [1.0, 0.0], {}, True, {})
    assert result_from_dict(result.to_dict()).tasks[0].weight == 0.5
