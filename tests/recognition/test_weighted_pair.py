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
