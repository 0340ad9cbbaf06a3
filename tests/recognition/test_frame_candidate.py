"""The frame candidate (translation rows of a frame's local SE(3) error): its target fit, its
series, its name in the default library, its look-alike rule against the world position, and
recognition of motions made by the controller with a frame task or a world position task."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from _recognition_cases import FEET, moving_names
from _synthetic import constant, problem, state

import taskrec
from taskrec.control.stackfile import Scenario, scenario_from_dict
from taskrec.kinematics import FramePath, along_motion
from taskrec.motion import Motion
from taskrec.recognition.candidates import Candidate, as_candidate, default_candidates
from taskrec.recognition.evidence import SCORE_FLOOR
from taskrec.recognition.features import target_from_final
from taskrec.recognition.frame_fit import _Problem, fit_frame_target, frame_series
from taskrec.recognition.selection import conventions_only
from taskrec.recognition.simplify import frame_look_alikes
from taskrec.tasks import FrameTask, PositionTask

#: The hand's translation offset [m] and the lower orientation task's rotation [rad].
SHIFT = [0.15, -0.1, 0.2]
TURN = [0.3, -0.4, 0.5]
FRAME = Candidate("frame", "frame:right_hand[012]", frames=("right_hand",), dims=(0, 1, 2))
POSITION = Candidate("position", "position:right_hand", frames=("right_hand",))


def _entries(kind: str) -> list[dict[str, Any]]:
    """A reaching right hand (world position, or the translation rows of its SE(3) error with
    the target rotation its initial one, as pink's frame tasks without orientation cost), and
    below it an orientation task that turns the hand."""
    reach: dict[str, Any] = {"kind": kind, "frames": ["right_hand"], "gain": 2.0}
    if kind == "frame":
        reach |= {"dims": [0, 1, 2], "offset": {"translation": SHIFT, "rotation": [0, 0, 0]}}
    else:
        reach["offset"] = SHIFT
    turn = {"kind": "orientation", "frames": ["right_hand"], "gain": 1.0, "offset": TURN}
    return [reach, turn]


def _simulate(robot: taskrec.Robot, kind: str) -> tuple[Scenario, Motion]:
    """The stack of :func:`_entries` below both feet, 3 s at 5 ms, and its motion."""
    scenario = scenario_from_dict(
        {"robot": "talos", "dt": 0.005, "duration": 3.0, "contacts": FEET, "tasks": _entries(kind)}
    )
    motion = taskrec.simulate(robot, scenario.q0, scenario.stack, scenario.dt, scenario.duration)
    return scenario, motion


@pytest.fixture(scope="module")
def motions(talos: taskrec.Robot) -> dict[str, tuple[Scenario, Motion]]:
    return {kind: _simulate(talos, kind) for kind in ("frame", "position")}


def _true_reach(scenario: Scenario) -> FrameTask | PositionTask:
    """The reaching task of a simulated stack (after the two contacts)."""
    task = scenario.stack.tasks[len(FEET)]
    assert isinstance(task, FrameTask | PositionTask)
    return task


def test_the_target_fit_recovers_the_frame_task(
    talos: taskrec.Robot, motions: dict[str, tuple[Scenario, Motion]]
) -> None:
    """On the hand's path the fitted target is the true one, and the series at it is
    ``e - e(0)`` of the true task, an exponential."""
    scenario, motion = motions["frame"]
    truth = _true_reach(scenario)
    assert isinstance(truth, FrameTask)
    q = motion.q[::10]
    t = motion.t[::10]
    path = along_motion(talos, q, [truth.frame_id], with_com=False).frame(truth.frame_id)
    fitted = fit_frame_target(t, path)
    np.testing.assert_allclose(fitted.target.translation, truth.target.translation, atol=1e-4)
    np.testing.assert_allclose(fitted.target.rotation, truth.target.rotation, atol=1e-12)
    assert fitted.cost < 1e-6
    series = frame_series(FRAME, path, fitted.target)
    errors = np.array([truth.error(talos, talos.compute_kinematics(x)) for x in q])
    np.testing.assert_allclose(series.values, errors - errors[0], atol=1e-4)
    assert series.values.shape == (len(q), 3) and np.all(series.values[0] == 0)
    assert series.jacobians.shape == (len(q), 3, talos.nv)
    # The feature drives to -e(0): the target it names is the fitted one.
    assert series.target_error is not None
    target = target_from_final(series, -series.target_error)
    np.testing.assert_allclose(target.homogeneous, fitted.target.homogeneous, atol=1e-12)


def test_frame_candidates_are_in_the_default_library(talos: taskrec.Robot) -> None:
    names = [c.name for c in default_candidates(talos)]
    assert {"frame:right_hand[012]", "frame:left_hand[012]"} <= set(names)
    assert as_candidate({"kind": "frame", "frames": ["right_hand"]}).name == "frame:right_hand[012]"
    assert as_candidate({"kind": "frame", "frames": "head", "dims": [0, 2, 5]}).name == (
        "frame:head[025]"
    )


def _noisy(robot: taskrec.Robot, motion: Motion, sigma: float) -> Motion:
    """``motion`` with encoder noise σ ``sigma`` [rad] (none when 0)."""
    if not sigma:
        return motion
    return taskrec.add_encoder_noise(robot, motion, taskrec.EncoderNoise(sigma, seed=1))


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_recognition_finds_the_frame_task(
    talos: taskrec.Robot, motions: dict[str, tuple[Scenario, Motion]], sigma: float
) -> None:
    """Also under noise, where the world position's bend by the rotation is at the noise level
    and the look-alike rule (the better fit score) decides."""
    scenario, motion = motions["frame"]
    result = taskrec.recognize(talos, _noisy(talos, motion, sigma))
    assert result.complete and result.contacts == FEET
    assert moving_names(result) == {"frame:right_hand[012]", "orientation:right_hand"}
    found, truth = result.task("frame:right_hand[012]"), _true_reach(scenario)
    assert isinstance(truth, FrameTask)
    assert found.gain == pytest.approx(truth.gain, rel=0.02)
    error = np.subtract(found.target["translation"], truth.target.translation)
    assert np.linalg.norm(error) < 5e-3
    assert found.dims == [0, 1, 2]
    # Re-executed as a frame task on the same rows, it reproduces the motion.
    assert taskrec.replay(talos, result, motion).joint_rms < 10 * sigma + 1e-3


@pytest.mark.parametrize("sigma", [0.0, 1e-3])
def test_recognition_keeps_a_world_position_task(
    talos: taskrec.Robot, motions: dict[str, tuple[Scenario, Motion]], sigma: float
) -> None:
    scenario, motion = motions["position"]
    result = taskrec.recognize(talos, _noisy(talos, motion, sigma))
    assert result.complete
    assert moving_names(result) == {"position:right_hand", "orientation:right_hand"}
    found, truth = result.task("position:right_hand"), _true_reach(scenario)
    assert isinstance(truth, PositionTask)
    assert found.gain == pytest.approx(truth.gain, rel=0.02)
    assert np.linalg.norm(np.subtract(found.target, truth.target)) < 5e-3


def test_the_better_explained_look_alike_takes_the_place() -> None:
    """The one with the smaller fit score is kept; a tie (within the score floor) keeps the
    world position; a look-alike that does not explain the same motion is not brought in."""
    run = problem(constant([1.0, 0.0, 0.0, 0.0]))
    rows = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    local = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]]  # other rows
    position = state(POSITION, rows, score=1e-3, selected=1, explained=0.9)
    frame = state(FRAME, local, score=1e-6)
    assert frame_look_alikes(run, [position, frame], [position]) == [frame]
    assert frame.selected == 1 and frame.explained == 0.9
    position, frame = state(POSITION, rows, score=1e-3), state(FRAME, local, score=1e-3)
    assert frame_look_alikes(run, [position, frame], [frame]) == [position]
    assert frame_look_alikes(run, [position, frame], [position]) == [position]
    close = state(FRAME, local, score=1e-3 - 0.5 * SCORE_FLOOR)  # better, within the floor
    assert frame_look_alikes(run, [position, close], [position]) == [position]
    other = state(FRAME, [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], score=1e-6)
    assert frame_look_alikes(run, [position, other], [position]) == [position]


def test_a_score_gap_within_the_noise_fluctuation_is_a_tie() -> None:
    """A frame candidate fitted better than the world position by less than the noise's
    fluctuation of a perfect model's score (3 standard deviations of ``noise_score · χ²_n/n``)
    does not take its place; without noise, a frame candidate its model explains does, and
    the same 20 % gap between two fits that explain neither feature does not."""
    run = problem(constant([1.0, 0.0, 0.0, 0.0]))
    rows = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    local = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]]
    gap = 0.2  # the frame's score is 20 % below the position's
    worse = 1e-2 + SCORE_FLOOR
    cases = ((1e-2, (1 - gap) * worse, False), (0.0, 1e-9, True), (0.0, (1 - gap) * worse, False))
    for noise_score, frame_score, swapped in cases:
        position = state(POSITION, rows, score=worse)
        frame = state(FRAME, local, score=frame_score)
        position.noise_score = frame.noise_score = noise_score
        # 50 samples of 3 rows: 3 σ of the noise's score is 3·√(2/150) = 35 % of noise_score.
        kept = frame_look_alikes(run, [position, frame], [position])
        assert kept == ([frame] if swapped else [position])


def test_selection_leaves_a_frame_candidate_to_its_world_positions_look_alike_pass() -> None:
    """A frame candidate on the translation rows whose frame has a world position candidate is
    not selected on its own; one without is."""
    rows = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    elbow = Candidate("frame", "frame:left_elbow[012]", frames=("left_elbow",), dims=(0, 1, 2))
    pool = [state(POSITION, rows), state(FRAME, rows), state(elbow, rows)]
    assert conventions_only(pool) == {"frame:right_hand[012]"}


def test_a_frame_candidate_is_left_out_even_when_it_alone_is_explained() -> None:
    """Its target is fitted on its own, so it fits a dragged frame as well: the world position
    stays the one selected, and the look-alike pass decides."""
    rows = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    pool = [state(POSITION, rows, score=1e-2, law=False), state(FRAME, rows, score=1e-7)]
    assert conventions_only(pool) == {FRAME.name}


def test_a_frame_target_moves_with_its_final_value() -> None:
    """A final value other than ``-e(0)`` moves the fitted target along the rows it leaves."""
    target = pin.SE3(pin.exp3(np.array([0.1, 0.2, -0.3])), np.array([0.3, -0.2, 0.9]))
    rotations = np.array([target.rotation] * 2)
    translations = np.array([target.translation + np.array([0.1, 0.0, 0.0]), target.translation])
    path = FramePath(rotations, translations, np.zeros((2, 6, 1)))  # no Jacobian needed
    series = frame_series(FRAME, path, target)
    assert series.target_error is not None
    moved = target_from_final(series, -series.target_error + np.array([0.0, 0.02, 0.0]))
    np.testing.assert_allclose(target.actInv(moved).translation, [0.0, 0.02, 0.0], atol=1e-12)


def _turning_fit(rng: np.random.Generator, scale: float) -> tuple[_Problem, pin.SE3]:
    """A frame target's least squares (rows x and z, residual unit ``scale``) on a random path
    of 40 samples whose frame turns, and a random start target."""
    samples = 40
    rotations = np.array([pin.exp3(rng.normal(scale=0.6, size=3)) for _ in range(samples)])
    path = FramePath(rotations, rng.normal(size=(samples, 3)), np.zeros((samples, 6, 4)))
    start = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
    return _Problem(np.linspace(0.0, 1.0, samples), path, (0, 2), scale), start


def test_translated_targets_give_the_log6_errors() -> None:
    """With the target rotation fixed, the translation rows at a translated target (linear in
    the shift, from ``V⁻¹(θ)`` read once) equal ``log6(M*⁻¹ M)`` computed at every sample."""
    rng = np.random.default_rng(8)
    fit, start = _turning_fit(rng, 1.0)
    assert fit.translated_errors(np.zeros(3)) is None
    fit.fix_rotation(start)
    shift = rng.normal(scale=0.1, size=3)
    moved = pin.SE3(start.rotation, start.translation + shift)
    np.testing.assert_allclose(fit.translated_errors(shift), fit.errors(moved), atol=1e-12)


def test_translation_jacobian_is_the_residuals_derivative() -> None:
    """The analytic Jacobian of the translation-only least squares equals central differences
    of its residual, in the shift and in the log-rate."""
    rng = np.random.default_rng(9)
    fit, start = _turning_fit(rng, 0.7)
    fit.fix_rotation(start)
    x = np.array([0.05, -0.02, 0.03, np.log(2.5)])
    step = 1e-6
    numeric = np.column_stack(
        [
            (fit.residual(start, True, False, x + h) - fit.residual(start, True, False, x - h))
            / (2 * step)
            for h in np.eye(4) * step
        ]
    )
    np.testing.assert_allclose(fit.translation_jacobian(x), numeric, rtol=1e-6, atol=1e-8)
