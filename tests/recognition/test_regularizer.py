"""The posture regularizer of a weighted-QP IK as the motion left below the tasks
(:mod:`taskrec.recognition.regularizer`), and the fastest gain a law may have."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic import problem

from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.law import consistency
from taskrec.recognition.regularizer import PostureRegularizer, _seen, regularizer_test
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot

SAMPLES, NV = 50, 4


def _posture(values: np.ndarray) -> FeatureSeries:
    """A posture over all four joints of a robot with no free flyer, ``values`` ``(T, 4)``."""
    jacobians = np.broadcast_to(np.eye(NV), (SAMPLES, NV, NV)).copy()
    candidate = Candidate("posture", "posture:all", joints=("a", "b", "c", "d"))
    return FeatureSeries(candidate, values, jacobians, np.zeros(NV), sigma=np.full(NV, 1e-6))


def _regularizer(displacement: np.ndarray, unseen: tuple[int, ...] = ()) -> PostureRegularizer:
    """The regularizer of ``displacement`` ``(T, nv)``, blind to the coordinates ``unseen``."""
    sigma = np.full(displacement.shape[1], 1e-6)
    sigma[list(unseen)] = 0.0
    seen = displacement.copy()
    seen[:, list(unseen)] = 0.0
    return PostureRegularizer(seen, sigma, np.array(unseen, dtype=int), np.arange(len(seen)) * 0.05)


def _first_joint_task(samples: int = SAMPLES) -> np.ndarray:
    """A task on joint 0 alone, ``(T, 1, 4)``."""
    rows = np.zeros((samples, 1, NV))
    rows[:, 0, 0] = 1.0
    return rows


def test_the_invariant_holds_when_the_posture_error_is_where_the_task_is():
    """The regularizer has removed every part of ``q - q0`` the free directions (joints 1-3
    below a task on joint 0) reach: the invariant holds. A displacement of joint 2, which the
    free directions reach, breaks it."""
    t = np.linspace(0.0, 1.0, SAMPLES)
    moved = np.zeros((SAMPLES, NV))
    moved[:, 0] = 0.3 * (1 - np.exp(-3 * t))  # the task's joint: invisible below the task
    v = np.gradient(moved, t, axis=0) + 1e-3  # some motion left, not at the noise level
    prob = problem(v)
    below_task = proj.reduce(prob.basis0, proj.row_space(_first_joint_task(), prob.basis0))
    held = regularizer_test(prob, _regularizer(moved), below_task)
    assert held is not None and held.follows and held.residual < 1e-20
    drifted = moved.copy()
    drifted[:, 2] = 0.01 * t
    broken = regularizer_test(prob, _regularizer(drifted), below_task)
    assert broken is not None and not broken.follows
    assert broken.residual > 10 * broken.allowance
    assert regularizer_test(prob, None, below_task) is None


def test_a_test_is_kept_per_null_space_and_regularizer():
    """Asked again below the same null space, the test is the one computed; below another null
    space (all directions free: joint 0's displacement is then seen) it is computed anew."""
    t = np.linspace(0.0, 1.0, SAMPLES)
    moved = np.zeros((SAMPLES, NV))
    moved[:, 0] = 0.3 * (1 - np.exp(-3 * t))
    prob = problem(np.gradient(moved, t, axis=0) + 1e-3)
    regularizer = _regularizer(moved)
    below_task = proj.reduce(prob.basis0, proj.row_space(_first_joint_task(), prob.basis0))
    held = regularizer_test(prob, regularizer, below_task)
    assert held is not None and held.follows
    assert regularizer_test(prob, regularizer, below_task) is held
    free = regularizer_test(prob, regularizer, prob.basis0)
    assert free is not None and not free.follows


def test_the_seen_part_and_its_noise_equal_the_projector_onto_the_posture_directions():
    """``‖R S d‖²`` and ``trace(R diag(σ²))`` without a decomposition of ``S Z`` equal the ones
    from the SVD of ``S Z``, on a random null space that mixes a coordinate the posture does
    not see (a free flyer's) into its directions, with rows removed from it."""
    rng = np.random.default_rng(4)
    samples, nv = 30, 6
    base = np.linalg.qr(rng.normal(size=(samples, nv, 4)))[0]  # Z0, (T, 6, 4)
    basis = proj.NullSpace(base, np.zeros((samples, 0, 4)))
    basis = proj.reduce(basis, proj.row_space(rng.normal(size=(samples, 1, nv)), basis))
    regularizer = _regularizer(rng.normal(size=(samples, nv)), unseen=(0, 1))
    regularizer.sigma[2:] = rng.uniform(0.5, 2.0, nv - 2)
    seen, noise = _seen(basis, regularizer)
    z = basis.project(np.broadcast_to(np.eye(nv), (samples, nv, nv)))  # Z, (T, 6, r)
    posture = z[:, 2:, :]  # S Z
    u, s, _ = np.linalg.svd(posture, full_matrices=False)
    u = u[:, :, : int(np.sum(s[0] > 1e-9))]
    projector = u @ u.transpose(0, 2, 1)
    x = regularizer.displacement[:, 2:]
    np.testing.assert_allclose(seen, np.sum((projector @ x[:, :, None])[:, :, 0] ** 2, axis=1))
    variance = regularizer.sigma[2:] ** 2
    np.testing.assert_allclose(noise, np.einsum("tii,i->t", projector, variance))


def test_a_law_faster_than_the_samples_is_not_consistent():
    """A feature that follows ``ḟ = -λ f`` exactly passes the law test at ``λ`` below the
    problem's fastest gain, and fails it once that bound is below ``λ``."""
    t = np.arange(SAMPLES) * 0.01
    f = np.exp(-5.0 * t)[:, None] * np.array([[0.2, -0.1, 0.05, 0.3]])
    v = -5.0 * f
    prob = problem(v)
    series = _posture(f - f[0])
    test = consistency(prob, series, prob.basis0)
    assert test.consistent and test.gain == pytest.approx(5.0, rel=1e-3)
    prob.max_gain = 4.0
    assert not consistency(prob, series, prob.basis0).consistent


def test_pink_motion_stops_at_its_regularizer(talos: Robot):
    """Dev scenario 9 of seed 0 run by pink (a moving right-hand pose, a head hold, and pink's
    posture regularizer over every joint): recognition stops on the regularizer with the one
    true moving task, instead of adding elbows for the null-space motion the regularizer
    makes."""
    pytest.importorskip("pink")
    import taskrec
    from taskrec.experiments.scenarios import random_scenario, scenario_rng
    from taskrec.experiments.third_party.pink_controller import generate_pink

    generated = generate_pink(talos, random_scenario(talos, scenario_rng(0, 9)))
    result = taskrec.recognize(talos, generated.motion)
    assert [t.name for t in result.tasks if t.moving] == ["pose:right_hand"]
    assert result.stop["criterion"] == "remaining motion follows a posture regularizer"
    assert result.stop["value"] > result.stop["threshold"] and result.complete
    assert result.stop["regularizer"]["explained"] == pytest.approx(result.stop["value"])


def _pink_result(talos: Robot, index: int, sigma: float = 0.0) -> RecognitionResult:
    """Dev scenario ``index`` of seed 0 run by pink, with encoder noise ``sigma``, recognized
    with the defaults."""
    pytest.importorskip("pink")
    import taskrec
    from taskrec.experiments.scenarios import random_scenario, scenario_rng
    from taskrec.experiments.third_party.pink_controller import generate_pink

    generated = generate_pink(talos, random_scenario(talos, scenario_rng(0, index)))
    motion = generated.motion
    if sigma:
        motion = taskrec.add_encoder_noise(talos, motion, taskrec.EncoderNoise(sigma, seed=3))
    return taskrec.recognize(talos, motion)


def test_a_task_whose_motion_the_regularizer_accounts_for_is_dropped(talos: Robot):
    """Dev scenario 4 run by pink (the neck's posture, the right elbow's frame task and the
    right hand's orientation): the greedy selection takes the torso first, which the hands'
    tasks sway and pink's regularizer brings back, then the CoM, the left elbow and the left
    hand for what is left; each of them is dropped, since below the others alone the motion
    keeps the regularizer's invariant, and the stack is the true one."""
    result = _pink_result(talos, 4)
    moving = sorted(t.name for t in result.tasks if t.moving)
    assert moving == ["frame:right_elbow[012]", "orientation:right_hand", "posture:neck"]
    assert result.stop["criterion"] == "remaining motion follows a posture regularizer"
    assert result.verdict is not None and result.verdict.state == "explained"


def test_a_frame_task_that_ties_with_the_world_position_is_listed_as_its_alternative(
    talos: Robot,
):
    """Dev scenario 3 run by pink with encoder noise 1e-4 rad: the right elbow's frame task
    (pink's local translation error) and its world position fit equally well within the noise
    and explain the same motion with the regularizer; the world position is kept and the frame
    task is its alternative, the two sharing the confidence."""
    result = _pink_result(talos, 3, 1e-4)
    elbow = next(t for t in result.tasks if t.moving)
    assert elbow.name == "position:right_elbow"
    assert elbow.alternatives == ["frame:right_elbow[012]"]
    assert elbow.confidence is not None and elbow.confidence <= 0.5
