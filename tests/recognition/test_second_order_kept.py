"""Which reading of a motion the pipeline keeps when neither the first- nor the second-order
stack holds: the one that, as reported (tasks without evidence or support left out), leaves
less of the motion unexplained. Two dev draws of ``benchmarks/recognition.py`` (series 0):

* a TSID motion whose second-order reading, its CoM given evidence by the regularizer's law,
  explains it all, where the first-order reading explains one twentieth;
* a pink motion (first order) whose second-order reading explains more before the leave-out
  and less after it, since the task it reads as PD without evidence follows the first-order
  law in the first reading;
* a motion of our own SoT with a damped task, at σ = 1e-3, whose second-order reading mixes
  exponentials and PD fits once a task without evidence is left out: a first-order stack
  with PD fits standing in for the damping, refused although it leaves less unexplained.

TSID's case needs its environment (``tests/experiments/test_third_party_tsid.py``), pink's
case the ``pink`` package; each is skipped without.
"""

from __future__ import annotations

import numpy as np
import pytest
from _recognition_cases import DEV_DRAW_6_MOVING

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.experiments.third_party.tsid_controller import generate_tsid, tsid_environment_ready
from taskrec.motion import Motion
from taskrec.recognition.result import EXPLAINED
from taskrec.robot import Robot

#: Dev series of the benchmark, and its noise levels (numbered as it seeds their noise).
SERIES, SIGMAS = 0, (0.0, 1e-4, 1e-3)
#: Draw 6 and its true moving tasks, the same for both generators.
DRAW = 6
TRUE_MOVING = DEV_DRAW_6_MOVING


#: The draw of our own SoT whose torso position task is damped (smallest singular value of its
#: projected Jacobian 0.01).
DAMPED_DRAW = 21


def _noisy(robot: Robot, motion: Motion, level: int, draw: int = DRAW) -> Motion:
    """``motion`` with the benchmark's encoder noise of noise level number ``level``."""
    if SIGMAS[level] == 0.0:
        return motion
    seed = int(np.random.SeedSequence([SERIES, draw, level]).generate_state(1)[0])
    noise = taskrec.EncoderNoise(joints=SIGMAS[level], seed=seed)
    return taskrec.add_encoder_noise(robot, motion, noise)


@pytest.fixture(scope="module")
def tsid_result(talos: Robot) -> taskrec.RecognitionResult:
    if not tsid_environment_ready():
        pytest.skip("TSID's environment is not made")
    motion = generate_tsid(talos, random_scenario(talos, scenario_rng(SERIES, DRAW))).motion
    return taskrec.recognize(talos, _noisy(talos, motion, level=1))


@pytest.fixture(scope="module")
def pink_result(talos: Robot) -> taskrec.RecognitionResult:
    pytest.importorskip("pink")
    from taskrec.experiments.third_party.pink_controller import generate_pink

    motion = generate_pink(talos, random_scenario(talos, scenario_rng(SERIES, DRAW))).motion
    return taskrec.recognize(talos, _noisy(talos, motion, level=0))


def test_tsid_keeps_its_supported_pd_tasks(tsid_result: taskrec.RecognitionResult) -> None:
    # The first-order reading kept one task, with 95 % left unexplained; the CoM, pulled by
    # TSID's regularizer, has the regularizer's law as its evidence (test_regularizer_evidence).
    assert {task.name for task in tsid_result.moving} == TRUE_MOVING
    assert all(task.estimate == "pd" for task in tsid_result.moving)
    verdict = tsid_result.verdict
    assert verdict is not None and verdict.state == EXPLAINED


def test_pink_keeps_its_first_order_stack(pink_result: taskrec.RecognitionResult) -> None:
    assert {task.name for task in pink_result.moving} == TRUE_MOVING
    assert all(task.estimate != "pd" for task in pink_result.moving)
    assert pink_result.verdict is not None and pink_result.verdict.state == EXPLAINED


def test_a_mixed_reading_of_a_damped_first_order_motion_is_refused(talos: Robot) -> None:
    motion = random_scenario(talos, scenario_rng(SERIES, DAMPED_DRAW)).motion
    result = taskrec.recognize(talos, _noisy(talos, motion, level=2, draw=DAMPED_DRAW))
    assert result.moving and all(task.estimate != "pd" for task in result.moving)
