"""The weak-form test of an inverse-dynamics QP's posture regularizer
(:mod:`taskrec.recognition.pd_regularizer`): on a synthetic motion whose free direction follows
a PD law towards the first sample, on pure noise (the noise expectation), and in the pipeline on
a TSID dev draw of ``benchmarks/recognition.py`` (series 0), whose verdict it decides, and on a
pink draw whose stack has a PD fit, where the first-order invariant still decides."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import taskrec
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.experiments.third_party.tsid_controller import generate_tsid, tsid_environment_ready
from taskrec.recognition.candidates import Candidate, default_candidates
from taskrec.recognition.pd_regularizer import bumps, clear_starts, pd_law_test
from taskrec.recognition.result import EXPLAINED, PARTIAL
from taskrec.robot import Robot

DT, DURATION = 0.05, 6.0
#: The regularizer of TSID's generator: Kp [1/s²] and, critically damped, Kd [1/s].
KP, KD = 1.0, 2.0
THRESHOLDS = (3.0, 2e-3)


def _turning_projectors(t: np.ndarray) -> np.ndarray:
    """A projector onto one direction of three joints that turns at 0.3 rad/s, ``(T, 3, 3)``."""
    axes = np.stack([np.cos(0.3 * t), np.sin(0.3 * t), np.zeros_like(t)], axis=1)
    return axes[:, :, None] * axes[:, None, :]


def _pd_motion(t: np.ndarray, stop: float | None = None) -> np.ndarray:
    """Displacements ``d = f a + g n`` of three joints, ``a`` the free direction of
    :func:`_turning_projectors` and ``n`` the task's direction beside it, turning at ``ω``:
    the task moves as it likes (``g``), and along ``a`` the regularizer's law holds,
    ``aᵀ(d̈ + Kd ḋ + Kp d) = f'' - 2ω g' - ω² f + Kd (f' - ω g) + Kp f = 0``, started by a unit
    velocity (integrated finely); the third joint stays. At ``stop`` [s], when given, a bound
    stops the free direction (``f' = 0``, an impulse), and the law holds again after it."""
    omega = 0.3

    def g(s: float) -> tuple[float, float]:
        return 0.2 * np.sin(2.0 * s), 0.4 * np.cos(2.0 * s)

    def law(s: float, y: np.ndarray) -> list[float]:
        value, rate = g(s)
        accel = 2 * omega * rate + omega**2 * y[0] - KD * (y[1] - omega * value) - KP * y[0]
        return [y[1], accel]

    tight = {"rtol": 1e-11, "atol": 1e-13}
    if stop is None:
        f = solve_ivp(law, (t[0], t[-1]), [0.0, 1.0], t_eval=t, **tight).y[0]  # type: ignore[arg-type]
    else:
        before, after = t[t < stop], t[t >= stop]
        first = solve_ivp(law, (t[0], stop), [0.0, 1.0], t_eval=before, dense_output=True, **tight)  # type: ignore[arg-type]
        stopped = [float(first.sol(stop)[0]), 0.0]
        then = solve_ivp(law, (stop, t[-1]), stopped, t_eval=after, **tight)  # type: ignore[arg-type]
        f = np.concatenate([first.y[0], then.y[0]])
    axes = np.stack([np.cos(omega * t), np.sin(omega * t)], axis=1)
    normal = np.stack([-np.sin(omega * t), np.cos(omega * t)], axis=1)
    plane = f[:, None] * axes + g(t)[0][:, None] * normal  # type: ignore[arg-type]
    return np.concatenate([plane, np.zeros((len(t), 1))], axis=1)


def test_bumps_and_their_derivatives_vanish_at_the_ends() -> None:
    t = np.linspace(0.0, 3.0, 301)
    phi, dphi, ddphi = bumps(t, 1.0)
    assert phi.shape[1] == 9  # every quarter of a second while a whole bump fits
    assert np.allclose(phi[0], 0.0) and np.allclose(dphi[0], 0.0)
    assert np.allclose(np.gradient(phi, t, axis=0), dphi, atol=2e-3 * np.max(np.abs(dphi)))
    assert np.allclose(np.gradient(dphi, t, axis=0), ddphi, atol=2e-2 * np.max(np.abs(ddphi)))


def test_a_pd_pull_towards_the_first_sample_is_found_with_its_gains() -> None:
    t = np.arange(0.0, DURATION, DT)
    sigma = np.full(3, 1e-6)
    tested = pd_law_test(
        t, np.full(len(t), DT), _pd_motion(t), sigma, _turning_projectors(t), THRESHOLDS
    )
    assert tested is not None
    assert tested.residual <= tested.allowance
    assert tested.stiffness == pytest.approx(KP, rel=0.03)
    assert tested.damping == pytest.approx(KD, rel=0.03)


def test_the_bumps_over_a_joint_stopped_by_its_limit_are_left_out() -> None:
    """A bound that stops the free direction at 2.02 s (an impulse no regularizer's law has)
    breaks the law on the bumps over it; told of the stop, the test leaves those bumps out and
    finds the law, with its gains, on the others."""
    t = np.arange(0.0, DURATION, DT)
    motion, projectors = _pd_motion(t, stop=2.02), _turning_projectors(t)
    weights, sigma = np.full(len(t), DT), np.full(3, 1e-6)
    blind = pd_law_test(t, weights, motion, sigma, projectors, THRESHOLDS)
    assert blind is not None and blind.residual > 10.0 * blind.allowance
    told = pd_law_test(t, weights, motion, sigma, projectors, THRESHOLDS, np.array([2.02]))
    assert told is not None and told.residual <= told.allowance
    assert told.stiffness == pytest.approx(KP, rel=0.03)
    assert told.damping == pytest.approx(KD, rel=0.03)


def test_only_bumps_clear_of_the_stops_are_kept() -> None:
    t = np.linspace(0.0, 3.0, 301)
    starts = clear_starts(t, 1.0, np.array([1.1]))
    assert np.allclose(starts, [0.0, 1.25, 1.5, 1.75, 2.0])  # 0.25 ... 1.0 hold 1.1
    assert len(clear_starts(t, 1.0, np.zeros(0))) == 9
    crowded = np.arange(0.1, 3.0, 0.3)
    assert (
        pd_law_test(
            t,
            np.ones(len(t)),
            np.zeros((301, 3)),
            np.ones(3),
            np.zeros((301, 3, 3)),
            (1, 0),
            crowded,
        )
        is None
    )


def test_a_free_direction_driven_elsewhere_breaks_the_law() -> None:
    """An exponential towards another posture (a task left out, as large as the task's own
    motion) is no pull towards ``q_0``: the law fails by several times its allowance, which is
    the floor's share of the whole motion."""
    t = np.arange(0.0, DURATION, DT)
    motion = _pd_motion(t)
    axes = np.stack([np.cos(0.3 * t), np.sin(0.3 * t)], axis=1)
    motion[:, :2] += 0.2 * (1.0 - np.exp(-3.0 * t))[:, None] * axes
    tested = pd_law_test(
        t, np.full(len(t), DT), motion, np.full(3, 1e-6), _turning_projectors(t), THRESHOLDS
    )
    assert tested is not None and tested.residual > 3.0 * tested.allowance


def test_an_undamped_oscillation_is_no_damped_pull() -> None:
    """A free direction that oscillates about ``q_0`` with a damping far too light to show in
    the motion (``Kd`` = 0.01 s⁻¹: 0.6 % of its amplitude lost in 6 s, as a slow sine that a task
    left out gives a joint) fits the PD law exactly, with a positive ``Kd``, but the law
    without damping fits it as well: it is not taken for the regularizer's damped pull."""
    t = np.arange(0.0, DURATION, DT)
    free = np.stack([np.cos(0.3 * t), np.sin(0.3 * t), np.zeros_like(t)], axis=1)
    kd = 0.01
    # Along the turning direction: f'' + Kd f' + (Kp - ω²) f = 0.
    f = np.exp(-0.5 * kd * t) * np.sin(np.sqrt(1.0 - 0.3**2 - 0.25 * kd**2) * t)
    motion = 0.3 * f[:, None] * free
    tested = pd_law_test(
        t, np.full(len(t), DT), motion, np.full(3, 1e-6), _turning_projectors(t), THRESHOLDS
    )
    assert tested is not None and tested.residual <= tested.allowance
    assert tested.damping == pytest.approx(kd, abs=2e-3) and tested.stiffness > 0.0
    assert tested.undamped - tested.residual <= tested.damping_allowance
    assert not tested.damped


def test_a_damped_pull_needs_its_damping() -> None:
    """Without its damping the law leaves the PD motion's residual many times what noise and
    kinematics may leave of the free directions' own motion."""
    t = np.arange(0.0, DURATION, DT)
    tested = pd_law_test(
        t, np.full(len(t), DT), _pd_motion(t), np.full(3, 1e-6), _turning_projectors(t), THRESHOLDS
    )
    assert tested is not None
    assert tested.undamped - tested.residual > 10.0 * tested.damping_allowance
    assert tested.damped


def test_the_noise_expectation_is_what_white_noise_gives() -> None:
    """On encoder noise alone (``d = n_t - n_0``), the mean residual over many draws is the
    expectation the allowance is built on (two fitted gains aside)."""
    t = np.arange(0.0, DURATION, DT)
    projectors = _turning_projectors(t)
    sigma = np.array([1e-4, 2e-4, 1e-4])
    rng = np.random.default_rng(3)
    ratios = []
    for _ in range(60):
        noise = sigma * rng.standard_normal((len(t), 3))
        tested = pd_law_test(t, np.full(len(t), DT), noise - noise[0], sigma, projectors, (1, 0))
        assert tested is not None
        ratios.append(tested.residual / tested.allowance)
    assert 0.8 < float(np.mean(ratios)) < 1.1


def test_a_motion_too_short_for_two_bumps_is_not_tested() -> None:
    t = np.arange(0.0, 0.1, DT)
    displacement = np.zeros((len(t), 3))
    projectors = _turning_projectors(t)
    assert pd_law_test(t, np.ones(len(t)), displacement, np.ones(3), projectors, (1, 0)) is None


#: Dev draws 4 and 5 of the benchmark at σ = 0 (draw 4: a neck posture, the right elbow's
#: position and the right hand's orientation, all PD, under TSID's regularizer; draw 5: the left
#: hand's orientation, the right elbow and the right hand's decoupled pose, the last two found
#: together by the regularizer's law) are recognized right, and their motion left is the
#: regularizer's. Draw 5 without the right arm's candidates misses tasks, and its motion left
#: is not.
EXPLAINED_DRAWS, PARTIAL_DRAW = (4, 5), 5


def _without_right_arm(talos: Robot) -> list[Candidate]:
    return [
        cand
        for cand in default_candidates(talos)
        if "right_elbow" not in cand.name and "right_hand" not in cand.name
    ]


@pytest.mark.parametrize(
    "draw, state", [*((d, EXPLAINED) for d in EXPLAINED_DRAWS), (PARTIAL_DRAW, PARTIAL)]
)
def test_tsid_verdict_rests_on_its_regularizer(talos: Robot, draw: int, state: str) -> None:
    if not tsid_environment_ready():
        pytest.skip("TSID's environment is not made")
    motion = generate_tsid(talos, random_scenario(talos, scenario_rng(0, draw))).motion
    candidates = None if state == EXPLAINED else _without_right_arm(talos)
    result = taskrec.recognize(talos, motion, candidates=candidates)
    assert result.verdict is not None and result.verdict.state == state
    regularizer = result.stop.get("regularizer")
    if state == EXPLAINED:
        assert regularizer is not None
        assert regularizer["kp"] == pytest.approx(KP, rel=0.02)
        assert regularizer["kd"] == pytest.approx(KD, rel=0.02)
    else:
        assert regularizer is None


#: Dev draws at σ = 0 whose stack TSID's regularizer completes: draw 19, the left hand's
#: decoupled pose at Kp 100 s⁻² (its log6 is no PD, the decoupled error is) and the neck's
#: posture, with the left arm stopping on its limit at 0.29 s.
REGULARIZED_DRAWS = {19: {"pose_decoupled:left_hand", "posture:neck"}}


@pytest.mark.parametrize("draw", sorted(REGULARIZED_DRAWS))
def test_a_tsid_stack_stops_where_the_regularizer_takes_over(talos: Robot, draw: int) -> None:
    """The selection takes the convention its model explains (the decoupled pose), and stops
    once what the stack leaves follows TSID's regularizer, on the bumps clear of a joint's
    stop on its limit."""
    if not tsid_environment_ready():
        pytest.skip("TSID's environment is not made")
    motion = generate_tsid(talos, random_scenario(talos, scenario_rng(0, draw))).motion
    result = taskrec.recognize(talos, motion)
    assert {t.name for t in result.moving} == REGULARIZED_DRAWS[draw]
    assert result.verdict is not None and result.verdict.state == EXPLAINED
    regularizer = result.stop.get("regularizer")
    assert regularizer is not None and regularizer["kd"] == pytest.approx(KD, rel=0.02)


#: Dev draw 3 of the benchmark made by pink at σ = 0: its second-order reading has a PD fit
#: (the torso's orientation, swayed by the right elbow's task), and what its stack leaves keeps
#: the first-order invariant of pink's own regularizer, whose law is no PD.
PINK_DRAW = 3


def test_a_pd_fit_below_a_kinematic_regularizer_keeps_the_first_order_invariant(
    talos: Robot,
) -> None:
    pytest.importorskip("pink")
    from taskrec.experiments.third_party.pink_controller import generate_pink

    motion = generate_pink(talos, random_scenario(talos, scenario_rng(0, PINK_DRAW))).motion
    result = taskrec.recognize(talos, motion)
    assert any(task.estimate == "pd" for task in result.moving)
    assert result.verdict is not None and result.verdict.state == EXPLAINED
    regularizer = result.stop.get("regularizer")
    assert regularizer is not None and "kp" not in regularizer


class _Basis:
    """A null-space basis given by its matrices ``(T, n, r)``."""

    def __init__(self, matrices: np.ndarray) -> None:
        self.matrices = matrices

    def matrix(self) -> np.ndarray:
        return self.matrices


def test_a_sample_whose_batched_svd_fails_gets_its_projector_all_the_same(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """NumPy's batched SVD can return NaN singular vectors, without an error, at a sample where
    it does not converge; that sample's projector is computed again, not left NaN."""
    from taskrec.recognition import pd_regularizer

    rng = np.random.default_rng(3)
    basis = _Basis(np.linalg.qr(rng.standard_normal((4, 6, 3)))[0])
    unseen = np.array([0])
    expected = pd_regularizer.free_projector(basis, unseen)
    svd = np.linalg.svd

    def failing(a: np.ndarray, full_matrices: bool = True) -> tuple[np.ndarray, ...]:
        left, values, right = svd(a, full_matrices=full_matrices)
        left[2] = np.nan
        return left, values, right

    monkeypatch.setattr(np.linalg, "svd", failing)
    projector = pd_regularizer.free_projector(basis, unseen)
    assert np.all(np.isfinite(projector))
    np.testing.assert_allclose(projector, expected, atol=1e-12)
