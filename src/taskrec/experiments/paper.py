"""The experiments of Hak, Mansard & Stasse (Humanoids 2010) on Talos, as figures.

:func:`run_paper` simulates the three shipped paper scenarios, observes them through noisy
encoders, recognizes their tasks and writes one PNG per figure of the paper plus ``summary.json``:

* ``fig2_left_hand_paths.png``: the left hand's 3-D path in the look-alike "no task" and "task"
  motions (section III.B);
* ``fig3_remaining_motion.png``: ``‖P q̇(t)‖`` once the motion is projected into the null space of
  the contacts and of the right-hand position task: about 0 for "no task", not for "task";
* ``fig4_right_hand_fit.png`` / ``fig5_left_hand_fit.png``: the exponential model (eq. 6) fitted
  to the noisy right / left hand trajectory of the right-hand reach (experiment 1, section IV.A):
  the controlled right hand fits, the dragged left hand does not early on;
* ``fig6_left_hand_fit_scale.png``: the same fit for the left hand of the scale test (IV.B);
* ``fig7_successive_projections.png``: ``‖P_i q̇(t)‖`` after each successive projection into the
  null space of the tasks recognized in the scale test, down to the noise.

The projections are computed as recognition computes them (:mod:`taskrec.projection`): the null
space starts as that of the contacts and of the joints sitting at a position limit (a joint
stopped at its limit by the controller moves no more, so its direction is constrained too), then
each task's Jacobian removes its row space (eq. 4).
"""

from __future__ import annotations

import json
import textwrap
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from taskrec.control.simulate import EncoderNoise, add_encoder_noise, simulate
from taskrec.control.stackfile import Scenario, load_stack_file
from taskrec.errors import TaskrecError
from taskrec.models.base import Fit
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion
from taskrec.outputs import figure_png, write_file
from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import check_candidates
from taskrec.recognition.features import FeatureSeries, collect, feature_noise
from taskrec.recognition.gaze_fit import gaze_series
from taskrec.recognition.pipeline import limit_samples, prior_constraints, recognize
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot, position_limits
from taskrec.velocity import joint_velocities

#: Stack files of the three experiments, by experiment key.
STACK_FILES = {
    "no_task": "paper_reach_no_task.yaml",
    "task": "paper_reach_task.yaml",
    "scale_test": "paper_scale_test.yaml",
}
FIGURES = (
    "fig2_left_hand_paths.png",
    "fig3_remaining_motion.png",
    "fig4_right_hand_fit.png",
    "fig5_left_hand_fit.png",
    "fig6_left_hand_fit_scale.png",
    "fig7_successive_projections.png",
)
SUMMARY = "summary.json"
#: Share of the motion's duration where the fit of a dragged hand is judged ("early on").
EARLY_SHARE = 0.25
DPI = 120
_AXIS_NAMES = "xyz"
_MOTION_LABELS = {"no_task": '"no task" motion', "task": '"task" motion'}
_MOTION_COLORS = {"no_task": "tab:blue", "task": "tab:red"}
_VELOCITY_UNIT = "rad/s"
_VELOCITY_NOTE = "joint-velocity norm; the floating base's translation counts in m/s"


@dataclass
class Experiment:
    """One simulated scenario.

    Attributes:
        key: Experiment key (``no_task``, ``task``, ``scale_test``).
        stack_file: Name of the shipped stack file.
        scenario: The loaded stack file.
        clean: The simulated motion, noise-free.
        observed: ``clean`` as the noisy encoders record it.
    """

    key: str
    stack_file: str
    scenario: Scenario
    clean: Motion
    observed: Motion

    @property
    def robot(self) -> Robot:
        """The robot of the experiment's scenario."""
        return self.scenario.robot


@dataclass
class ProjectedMotion:
    """A motion's joint velocity after successive null-space projections.

    Attributes:
        t: Sample times from 0 [s], shape ``(T,)``.
        labels: What has been projected out at each stage, ``k + 1`` entries.
        norms: ``‖P_i q̇(t)‖`` [rad/s], shape ``(k + 1, T)``.
        noise_norms: Expected ``‖P_i n(t)‖`` of the velocity noise ``n`` alone, same shape.
        shares: ``∫‖P_i q̇‖² dt / ∫‖q̇‖² dt`` per stage, shape ``(k + 1,)``.
        noise_shares: The expected share of the velocity noise alone, ``∫‖P_i n‖² dt / ∫‖q̇‖² dt``,
            shape ``(k + 1,)``.
        window: Savitzky–Golay window of the velocity smoothing [samples] (1: none).
    """

    t: np.ndarray
    labels: list[str]
    norms: np.ndarray
    noise_norms: np.ndarray
    shares: np.ndarray
    noise_shares: np.ndarray
    window: int


@dataclass
class TrajectoryFit:
    """The exponential model fitted to a hand's observed trajectory.

    Attributes:
        frame: The hand's frame alias.
        t: Sample times from 0 [s], shape ``(T,)``.
        observed: World position of the hand [m], shape ``(T, 3)``.
        fit: The fit of ``x1 exp(-x2 t) + x3`` (its ``fitted`` in the same frame as ``observed``).
        noise: Predicted σ of each axis of ``observed`` due to the encoder noise [m], ``(3,)``.
    """

    frame: str
    t: np.ndarray
    observed: np.ndarray
    fit: Fit
    noise: np.ndarray

    @property
    def residual(self) -> np.ndarray:
        """``observed - fitted`` [m], shape ``(T, 3)``."""
        return self.observed - self.fit.fitted

    @property
    def r2_per_axis(self) -> np.ndarray:
        """Coefficient of determination of each axis, shape ``(3,)``."""
        spread = np.sum((self.observed - self.observed.mean(axis=0)) ** 2, axis=0)
        return 1.0 - np.sum(self.residual**2, axis=0) / np.maximum(spread, 1e-300)

    def residual_rms(self, early: bool) -> float:
        """RMS of ``‖residual‖`` [m] over the first :data:`EARLY_SHARE` of the motion (``early``)
        or over the rest."""
        cut = self.t <= EARLY_SHARE * self.t[-1]
        part = self.residual[cut if early else ~cut]
        return float(np.sqrt(np.mean(np.sum(part**2, axis=1))))


@dataclass
class PaperRun:
    """Everything the figures and the summary are drawn from.

    Attributes:
        noise: Encoder σ on the actuated joints [rad].
        experiments: The simulated experiments, by key.
        results: Recognition of each experiment's observed motion, by key.
        left_hand_paths: The left hand's noise-free world path in the look-alike pair [m],
            ``(T, 3)`` by key (``no_task``, ``task``).
        after_right_hand: The pair projected into the null space of the contacts and the right
            hand, ``{"noise_free" | "noisy": {key: ProjectedMotion}}``.
        fits: Exponential fits of the hands' observed trajectories, by figure role.
        successive: The scale test projected successively into the recognized tasks' null spaces.
        limit_arrivals: When joints reach a position limit in the pair's noise-free motions,
            ``{key: {joint: t [s]}}``.
    """

    noise: float
    experiments: dict[str, Experiment]
    results: dict[str, RecognitionResult]
    left_hand_paths: dict[str, np.ndarray]
    after_right_hand: dict[str, dict[str, ProjectedMotion]]
    fits: dict[str, TrajectoryFit]
    successive: ProjectedMotion
    limit_arrivals: dict[str, dict[str, float]]


# --------------------------------------------------------------------------------------------
# Entry point


def run_paper(
    out_dir: Path, noise: float = 1e-3, seed: int = 0, duration_scale: float = 1.0
) -> dict[str, Any]:
    """Reproduce the paper's experiments: write the figures and ``summary.json`` into ``out_dir``.

    Args:
        out_dir: Output folder, created if needed; refused if a file to write already exists.
        noise: Encoder noise σ on every actuated joint [rad].
        seed: Seed of the noise.
        duration_scale: Factor on the stack files' durations (below 1 for quick runs).

    Returns:
        The summary written to ``summary.json`` (see :func:`build_summary`).
    """
    started = time.perf_counter()
    encoder = EncoderNoise(joints=noise, seed=seed)
    _check_scale(duration_scale)
    out_dir = Path(out_dir)
    prepare_output(out_dir)
    run = compute(encoder, duration_scale)
    write_figures(out_dir, run)
    summary = build_summary(run)
    summary.update(
        noise_joints_rad=noise,
        seed=seed,
        duration_scale=duration_scale,
        figures=list(FIGURES),
        runtime_s=round(time.perf_counter() - started, 3),
    )
    write_file(out_dir / SUMMARY, (json.dumps(summary, indent=2) + "\n").encode())
    return summary


def compute(encoder: EncoderNoise, duration_scale: float) -> PaperRun:
    """Simulate, observe, recognize, project and fit every experiment."""
    experiments = {
        key: run_experiment(key, name, encoder, duration_scale) for key, name in STACK_FILES.items()
    }
    pair = [experiments["no_task"], experiments["task"]]
    reach, scale = experiments["no_task"], experiments["scale_test"]
    results = {key: recognize(exp.robot, exp.observed) for key, exp in experiments.items()}
    return PaperRun(
        noise=encoder.joints,
        experiments=experiments,
        results=results,
        left_hand_paths={e.key: hand_positions(e.robot, e.clean, "left_hand") for e in pair},
        after_right_hand={
            "noise_free": {e.key: right_hand_projection(e, e.clean) for e in pair},
            "noisy": {e.key: right_hand_projection(e, e.observed) for e in pair},
        },
        fits={
            "right_hand": fit_hand(reach, "right_hand", encoder.joints),
            "left_hand": fit_hand(reach, "left_hand", encoder.joints),
            "left_hand_scale_test": fit_hand(scale, "left_hand", encoder.joints),
        },
        successive=recognized_projection(scale, results["scale_test"]),
        limit_arrivals={e.key: limit_arrivals(e.robot, e.clean) for e in pair},
    )


def _check_scale(duration_scale: float) -> None:
    if not (np.isfinite(duration_scale) and duration_scale > 0):
        raise TaskrecError(f"duration_scale must be a positive number, got {duration_scale!r}")


def prepare_output(out_dir: Path) -> None:
    """Create ``out_dir``; refuse when it is a file or holds a file this run would write."""
    if out_dir.exists() and not out_dir.is_dir():
        raise TaskrecError(f"{out_dir} exists and is not a folder")
    for name in (*FIGURES, SUMMARY):
        if (out_dir / name).exists():
            raise TaskrecError(
                f"{out_dir / name} exists; not overwriting it (choose another output folder)"
            )
    out_dir.mkdir(parents=True, exist_ok=True)


def run_experiment(
    key: str, stack_file: str, encoder: EncoderNoise, duration_scale: float
) -> Experiment:
    """Simulate a shipped stack file for ``duration_scale`` times its duration and observe it
    through ``encoder``."""
    from taskrec.control.examples import example_stack  # here: the command line imports this module

    scenario = load_stack_file(example_stack(stack_file))
    duration = scenario.duration * duration_scale
    clean = simulate(scenario.robot, scenario.q0, scenario.stack, scenario.dt, duration)
    observed = add_encoder_noise(scenario.robot, clean, encoder)
    return Experiment(key, stack_file, scenario, clean, observed)


# --------------------------------------------------------------------------------------------
# Projections (fig. 3 and 7)


def limit_arrivals(robot: Robot, motion: Motion) -> dict[str, float]:
    """Joint name -> first time [s] it sits at a position limit, for the one-dof joints that
    start away from their limits and reach one during ``motion`` (noise-free)."""
    lower, upper = position_limits(robot.model)
    arrivals = {}
    for joint in robot.model.joints[1:]:
        if joint.nq != 1:
            continue
        q = motion.q[:, joint.idx_q]
        at_limit = (q <= lower[joint.idx_q] + 1e-9) | (q >= upper[joint.idx_q] - 1e-9)
        if at_limit.any() and not at_limit[0]:
            name = robot.model.names[joint.id]
            arrivals[name] = float(motion.t[np.argmax(at_limit)] - motion.t[0])
    return arrivals


def project_successively(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str],
    series: Sequence[FeatureSeries],
) -> ProjectedMotion:
    """``‖P_i q̇(t)‖`` with ``P_0`` the null space of ``contacts`` and of the joints at a limit,
    and ``P_i`` that of ``P_{i-1}`` and ``series[i-1]``'s Jacobian (eq. 4)."""
    velocity = joint_velocities(robot, motion)
    _, paths = collect(robot, motion, [], list(contacts))
    limits = limit_samples(robot, motion, velocity)
    constraints, _ = prior_constraints(robot, len(motion), limits, list(contacts), paths)
    basis = proj.initial_basis(constraints, robot.nv, len(motion))
    bases = [basis]
    for item in series:
        basis = proj.reduce(basis, proj.row_space(item.jacobians, basis))
        bases.append(basis)
    total = proj.energy(velocity.weights, velocity.v)
    coords = [proj.coordinates(b, velocity.v) for b in bases]
    return ProjectedMotion(
        t=motion.t - motion.t[0],
        labels=["contacts and joint limits", *(f"+ {s.name}" for s in series)],
        norms=np.array([np.linalg.norm(u, axis=1) for u in coords]),
        noise_norms=np.array([np.sqrt(proj.noise_power(b, velocity.sigma_v)) for b in bases]),
        shares=np.array([proj.energy(velocity.weights, u) / total for u in coords]),
        noise_shares=np.array(
            [proj.noise_energy(velocity.weights, b, velocity.sigma_v) / total for b in bases]
        ),
        window=velocity.window,
    )


def position_series(robot: Robot, motion: Motion, frame: str) -> FeatureSeries:
    """The position feature of ``frame`` along ``motion``: ``values`` is the displacement from
    the start [m] ``(T, 3)``, ``initial`` the start (world axes)."""
    entries = check_candidates(robot, [{"kind": "position", "frames": [frame]}])
    (series,), _ = collect(robot, motion, entries, [])
    return series


def hand_positions(robot: Robot, motion: Motion, frame: str) -> np.ndarray:
    """World position of ``frame`` along ``motion`` [m], shape ``(T, 3)``."""
    series = position_series(robot, motion, frame)
    return series.values + np.asarray(series.initial)


def right_hand_projection(experiment: Experiment, motion: Motion) -> ProjectedMotion:
    """``motion`` projected into the null space of the stack file's contacts and of the right
    hand's position task (fig. 3)."""
    robot = experiment.robot
    series = position_series(robot, motion, "right_hand")
    return project_successively(robot, motion, experiment.scenario.contacts, [series])


def recognized_series(
    robot: Robot, motion: Motion, tasks: Sequence[RecognizedTask]
) -> list[FeatureSeries]:
    """Feature series of recognized tasks along ``motion`` (a gaze at its recognized point)."""
    entries = [task.candidate_entry() for task in tasks]
    plain = [entry for entry in entries if entry["kind"] != "gaze"]
    gaze_frames = [entry["frames"][0] for entry in entries if entry["kind"] == "gaze"]
    series, paths = collect(
        robot, motion, check_candidates(robot, plain) if plain else [], gaze_frames
    )
    by_name = {item.name: item for item in series}
    out = []
    for task, entry in zip(tasks, entries, strict=True):
        if entry["kind"] == "gaze":
            path = paths[entry["frames"][0]]
            out.append(gaze_series(entry, path, np.asarray(task.point, dtype=float)))
        else:
            out.append(by_name[task.name])
    return out


def recognized_projection(experiment: Experiment, result: RecognitionResult) -> ProjectedMotion:
    """The observed motion projected successively into the null spaces of the recognized tasks,
    in the order the selection loop pushed them (fig. 7)."""
    robot, motion = experiment.robot, experiment.observed
    series = recognized_series(robot, motion, selection_order(result))
    return project_successively(robot, motion, result.contacts, series)


def selection_order(result: RecognitionResult) -> list[RecognizedTask]:
    """The recognized tasks in the order the selection loop pushed them."""
    return sorted(result.tasks, key=lambda task: task.selected)


# --------------------------------------------------------------------------------------------
# Trajectory fits (fig. 4-6)


def fit_hand(experiment: Experiment, frame: str, noise: float) -> TrajectoryFit:
    """Fit the exponential model (eq. 6) to the observed world position of ``frame``; ``noise``
    is the encoder σ on the actuated joints [rad]."""
    robot, motion = experiment.robot, experiment.observed
    series = position_series(robot, motion, frame)
    observed = series.values + np.asarray(series.initial)
    t = motion.t - motion.t[0]
    return TrajectoryFit(
        frame=frame,
        t=t,
        observed=observed,
        fit=ExponentialModel().fit(t, observed),
        noise=feature_noise(series.jacobians, encoder_sigma(robot, noise)),
    )


def encoder_sigma(robot: Robot, noise: float) -> np.ndarray:
    """Encoder σ per velocity coordinate, shape ``(nv,)``: ``noise`` [rad] on the actuated joints,
    0 on the floating base (which :class:`EncoderNoise` leaves noise-free here)."""
    sigma = np.full(robot.nv, float(noise))
    if robot.has_free_flyer:
        sigma[:6] = 0.0
    return sigma


# --------------------------------------------------------------------------------------------
# Figures


def write_figures(out_dir: Path, run: PaperRun) -> None:
    """Draw and write every figure of :data:`FIGURES` into ``out_dir``, one at a time."""
    reach = run.experiments["no_task"].observed
    duration = float(reach.t[-1] - reach.t[0])
    noise = _noise_text(run)
    builders: dict[str, Callable[[], Figure]] = {
        "fig2_left_hand_paths.png": lambda: plot_left_hand_paths(run),
        "fig3_remaining_motion.png": lambda: plot_remaining_motion(run),
        "fig4_right_hand_fit.png": lambda: plot_fit(
            run.fits["right_hand"],
            "Fig. 4 — Right hand: the exponential task model fits",
            f"right-hand reach (only the right hand is driven), {duration:g} s, {noise}",
            run.noise,
        ),
        "fig5_left_hand_fit.png": lambda: plot_fit(
            run.fits["left_hand"],
            "Fig. 5 — Left hand: poor fit early on (the hand is dragged, not controlled)",
            f"same right-hand reach, left hand (no task drives it), {noise}",
            run.noise,
        ),
        "fig6_left_hand_fit_scale.png": lambda: plot_fit(
            run.fits["left_hand_scale_test"],
            "Fig. 6 — Scale test: left-hand trajectory fitted with an exponential decay",
            f"stack of 5 tasks (feet, balance, both hands, gaze), {noise}",
            run.noise,
        ),
        "fig7_successive_projections.png": lambda: plot_successive(run),
    }
    for name in FIGURES:
        _save_figure(builders[name](), out_dir / name)


def _noise_text(run: PaperRun) -> str:
    if run.noise == 0:
        return "noise-free encoders"
    return f"encoder noise σ = {run.noise:g} rad"


def _save_figure(fig: Figure, path: Path) -> None:
    write_file(path, figure_png(fig, DPI))


def _equal_3d_limits(ax: Any, points: np.ndarray) -> None:
    """Same scale on the three axes of a 3-D plot, so that paths keep their shape."""
    low, high = points.min(axis=0), points.max(axis=0)
    center, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 1e-3) * 1.1
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1, 1, 1))


def plot_left_hand_paths(run: PaperRun) -> Figure:
    """Fig. 2: the left hand's 3-D path in the "no task" and "task" motions."""
    paths = run.left_hand_paths
    target = np.asarray(run.experiments["task"].scenario.stack["left_hand"].target)
    gap = float(np.max(np.linalg.norm(paths["task"] - paths["no_task"], axis=1)))
    fig = plt.figure(figsize=(8.5, 7.5))
    ax = fig.add_subplot(projection="3d")
    for key, path in paths.items():
        color = _MOTION_COLORS[key]
        ax.plot(*path.T, color=color, lw=2, label=f"{_MOTION_LABELS[key]}: left-hand path")
        ax.scatter(*path[-1], color=color, s=40, marker="o", depthshade=False)
    ax.scatter(*paths["no_task"][0], color="black", s=50, marker="s", label="start (both motions)")
    ax.scatter(
        *target,
        facecolor="none",
        edgecolor="black",
        linewidth=1.2,
        s=260,
        marker="*",
        depthshade=False,
        label='target of the left-hand task ("task" motion only)',
    )
    end_gap = float(np.linalg.norm(paths["task"][-1] - paths["no_task"][-1]))
    ax.scatter(
        [],
        [],
        color="gray",
        s=40,
        marker="o",
        label=f"ends of the paths ({end_gap * 1e3:.1f} mm apart)",
    )
    _equal_3d_limits(ax, np.vstack([*paths.values(), target[None, :]]))
    ax.set_xlabel("x (forward) [m]")
    ax.set_ylabel("y (left) [m]")
    ax.set_zlabel("z (up) [m]")
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left", fontsize=9)
    fig.suptitle("Fig. 2 — 3-D paths of the left hand in two look-alike motions", fontsize=13)
    fig.text(
        0.5,
        0.02,
        '"no task": only the right hand is driven, the chest drags the left hand along.\n'
        '"task": a left-hand position task drives it to where the "no task" motion ends.\n'
        f"Largest distance between the two paths at equal times: {gap * 1e3:.1f} mm "
        "(noise-free simulation, Talos, world axes).",
        ha="center",
        fontsize=9,
    )
    fig.subplots_adjust(left=0.02, right=0.95, top=0.93, bottom=0.12)
    return fig


def plot_remaining_motion(run: PaperRun) -> Figure:
    """Fig. 3: ``‖P q̇(t)‖`` after the contacts and the right hand, noise-free and noisy."""
    cases = ["noise_free"] if run.noise == 0 else ["noise_free", "noisy"]
    width = 12.4 if len(cases) == 2 else 9.0
    fig, axes = plt.subplots(1, len(cases), figsize=(width, 4.8), sharey=True, squeeze=False)
    for ax, case in zip(axes[0], cases, strict=True):
        for key, projected in run.after_right_hand[case].items():
            share = projected.shares[-1]
            ax.plot(
                projected.t,
                projected.norms[-1],
                color=_MOTION_COLORS[key],
                lw=1.6,
                label=f"{_MOTION_LABELS[key]}: {share:.2%} of ∫‖q̇‖²dt left",
            )
        if case == "noisy":
            noise_level = run.after_right_hand[case]["no_task"]
            ax.plot(
                noise_level.t,
                noise_level.noise_norms[-1],
                color="gray",
                ls=":",
                lw=1.5,
                label="expected from the encoder noise alone",
            )
        title = "noise-free encoders" if case == "noise_free" else _noise_text(run)
        ax.set_title(title, fontsize=11)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=9, loc="upper right")
        ax.set_ylim(bottom=0)
    axes[0][0].set_ylabel(f"‖P q̇(t)‖ [{_VELOCITY_UNIT}]")
    fig.suptitle(
        "Fig. 3 — Joint velocity left after projection into the null space of the contacts\n"
        "and of the right-hand position task (≈ 0 when the right hand explains the whole motion)",
        fontsize=12,
    )
    notes = [f"P: projector onto that null space (joints at a limit included); {_VELOCITY_NOTE}."]
    notes += _limit_notes(run)
    if run.noise > 0:
        window = run.after_right_hand["noisy"]["no_task"].window
        notes.append(
            "With noise, the velocity is smoothed (Savitzky–Golay, "
            f"{window} samples): the rise in the last {window // 2} samples is an edge effect "
            "of that smoothing, not motion."
        )
    _caption(fig, notes)
    return fig


def _caption(fig: Figure, notes: list[str], fontsize: float = 8) -> None:
    """Put ``notes`` under the axes, wrapped to the figure's width, and lay the figure out."""
    width = int(fig.get_figwidth() * 72 / (0.62 * fontsize))  # characters of ~0.62 em
    lines = [line for note in notes for line in textwrap.wrap(note, width)]
    fig.text(0.5, 0.01, "\n".join(lines), ha="center", va="bottom", fontsize=fontsize)
    line_height = fontsize * 1.25 / 72 / fig.get_figheight()  # share of the figure's height
    fig.tight_layout(rect=(0, 0.01 + line_height * (len(lines) + 0.5), 1, 1))


def _limit_notes(run: PaperRun) -> list[str]:
    """One caption line per joint that reaches a limit, with when it does in each motion."""
    joints = sorted({j for arrivals in run.limit_arrivals.values() for j in arrivals})
    notes = []
    for joint in joints:
        times = ", ".join(
            f"{run.limit_arrivals[key][joint]:.3f} s ({_MOTION_LABELS[key]})"
            for key in run.limit_arrivals
            if joint in run.limit_arrivals[key]
        )
        notes.append(
            f"Short spike: {joint} reaches its limit at {times}; in that step the controller "
            "stops it, so q̇ briefly leaves the tasks' row space."
        )
    return notes


def _r2_text(r2: float) -> str:
    return f"R² = {r2:.6f}" if r2 > 0.99 else f"R² = {r2:.3f}"


def plot_fit(fit: TrajectoryFit, title: str, subtitle: str, noise: float) -> Figure:
    """Fig. 4-6: a hand's observed trajectory per axis with its exponential fit, and the norm of
    the residual against the level the encoder noise (σ ``noise`` [rad]) alone would leave."""
    fig, axes = plt.subplots(
        4, 1, figsize=(8.5, 9.5), sharex=True, gridspec_kw={"height_ratios": [1, 1, 1, 1.1]}
    )
    r2_axes = fit.r2_per_axis
    for k, ax in enumerate(axes[:3]):
        ax.plot(
            fit.t,
            fit.observed[:, k],
            ".",
            ms=2.5,
            color="0.45",
            label="observed (from the noisy encoders)" if noise > 0 else "observed",
        )
        ax.plot(
            fit.t,
            fit.fit.fitted[:, k],
            color="tab:orange",
            lw=1.8,
            label=f"exponential fit x₁e^(−x₂t)+x₃, {_r2_text(r2_axes[k])}",
        )
        ax.set_ylabel(f"{_AXIS_NAMES[k]} [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    _plot_residual(axes[3], fit)
    axes[3].set_xlabel("time [s]")
    params = fit.fit.params
    fig.suptitle(
        f"{title}\n{subtitle}\n{fit.frame.replace('_', ' ')} position (world axes); "
        f"overall {_r2_text(fit.fit.r2)}, fitted rate x₂ = {params['rate']:.3f} 1/s",
        fontsize=11,
    )
    fig.tight_layout()
    return fig


def _plot_residual(ax: Any, fit: TrajectoryFit) -> None:
    residual = np.linalg.norm(fit.residual, axis=1) * 1e3
    early_end = EARLY_SHARE * fit.t[-1]
    ax.axvspan(
        0, early_end, color="tab:orange", alpha=0.08, label=f"first {EARLY_SHARE:.0%} of the motion"
    )
    ax.plot(
        fit.t,
        residual,
        color="tab:purple",
        lw=1.0,
        label=f"‖observed − fit‖ (RMS {fit.residual_rms(True) * 1e3:.2f} mm early, "
        f"{fit.residual_rms(False) * 1e3:.2f} mm after)",
    )
    noise = float(np.linalg.norm(fit.noise)) * 1e3
    if noise > 0:
        ax.axhline(
            noise,
            color="gray",
            ls=":",
            lw=1.5,
            label=f"encoder noise on the hand position (RMS {noise:.2f} mm)",
        )
    ax.set_ylabel("fit residual [mm]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")


def plot_successive(run: PaperRun) -> Figure:
    """Fig. 7: ``‖P_i q̇(t)‖`` after each successive projection, linear and logarithmic."""
    projected = run.successive
    fig, (linear, log) = plt.subplots(2, 1, figsize=(9, 9), sharex=True)
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(projected.labels)))
    for i, label in enumerate(_stage_labels(run)):
        for ax in (linear, log):
            ax.plot(projected.t, projected.norms[i], color=colors[i], lw=1.5, label=label)
    for ax in (linear, log):
        if run.noise > 0:
            ax.plot(
                projected.t,
                projected.noise_norms[-1],
                color="gray",
                ls=":",
                lw=1.5,
                label="expected from the encoder noise alone (last stage)",
            )
        ax.set_ylabel(f"‖P_i q̇(t)‖ [{_VELOCITY_UNIT}]")
        ax.grid(True, alpha=0.3, which="both")
    log.set_yscale("log")
    linear.set_ylim(bottom=0)
    linear.set_title("linear scale", fontsize=10)
    log.set_title("logarithmic scale", fontsize=10)
    linear.legend(
        fontsize=8,
        loc="upper right",
        title="i. projected out (in the order of selection): share left",
        title_fontsize=8,
    )
    log.set_xlabel("time [s]")
    fig.suptitle(
        "Fig. 7 — Scale test: joint velocity left after each successive projection\n"
        f"into the null space of the recognized tasks ({_noise_text(run)})",
        fontsize=12,
    )
    notes = _successive_notes(run)
    _caption(fig, notes)
    return fig


def _stage_labels(run: PaperRun) -> list[str]:
    """Legend entries of fig. 7: stage, what it projects out (holds marked), share left."""
    tasks = selection_order(run.results["scale_test"])
    projected = run.successive
    labels = []
    for i, label in enumerate(projected.labels):
        hold = i > 0 and not tasks[i - 1].moving
        text = f"{label} (hold)" if hold else label
        labels.append(f"{i}. {text}: {projected.shares[i]:.2%}")
    return labels


def _successive_notes(run: PaperRun) -> list[str]:
    """Caption lines of fig. 7."""
    notes = [f"Share left: ∫‖P_i q̇‖²dt / ∫‖q̇‖²dt; {_VELOCITY_NOTE}."]
    holds = [task.name for task in run.results["scale_test"].tasks if not task.moving]
    if holds:
        notes.append(
            f"Holds ({', '.join(holds)}: features kept still) are selected last: q̇ has a "
            "component along them only once the moving tasks are projected out."
        )
    if run.noise > 0:
        window = run.successive.window
        notes.append(
            f"The rise in the last {window // 2} samples is an edge effect of the velocity "
            f"smoothing (Savitzky–Golay, {window} samples), not motion."
        )
    return notes


# --------------------------------------------------------------------------------------------
# Summary


def build_summary(run: PaperRun) -> dict[str, Any]:
    """The numbers behind the figures, JSON-ready (see the module doc of each part)."""
    return {
        "paper": "Hak, Mansard, Stasse: Humanoid Robot Task Recognition from Movement Analysis "
        "(Humanoids 2010)",
        "robot": run.experiments["no_task"].robot.name,
        "experiments": {
            key: experiment_summary(exp, run.results[key]) for key, exp in run.experiments.items()
        },
        "look_alike_pair": pair_summary(run),
        "fits": {role: fit_summary(fit) for role, fit in run.fits.items()},
        "scale_test_successive_projections": projection_summary(run.successive),
    }


def _json(value: Any) -> Any:
    """``value`` with numpy arrays and scalars turned into plain Python."""
    if isinstance(value, dict):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return _json(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def experiment_summary(experiment: Experiment, result: RecognitionResult) -> dict[str, Any]:
    """Stack file, simulated tasks and what recognition found in the observed motion."""
    scenario = experiment.scenario
    contact_names = {f"contact:{c}" for c in scenario.contacts}
    truth = [
        {k: v for k, v in task.spec().items() if k in ("name", "kind", "frames", "gain")}
        for task in scenario.stack.tasks
        if task.name not in contact_names
    ]
    recognized = [
        {
            "name": task.name,
            "kind": task.kind,
            "gain": task.gain,
            "target": task.target,
            "point": task.point,
            "score": task.score,
            "priority": task.priority,
            "moving": task.moving,
            "explained": task.explained,
        }
        for task in result.tasks
    ]
    motion = experiment.observed
    return _json(
        {
            "stack_file": experiment.stack_file,
            "duration_s": float(motion.t[-1] - motion.t[0]),
            "samples": len(motion),
            "simulated_tasks": truth,
            "contacts": result.contacts,
            "recognized_tasks": recognized,
            "remaining_motion": result.remaining_motion,
            "complete": result.complete,
            "stop": result.stop,
        }
    )


def left_hand_tasks(result: RecognitionResult) -> list[str]:
    """Names of the recognized tasks that act on the left hand."""
    return [task.name for task in result.tasks if "left_hand" in task.frames]


def pair_summary(run: PaperRun) -> dict[str, Any]:
    """Whether the look-alike pair is told apart, and the motion left after the right hand."""
    with_task = left_hand_tasks(run.results["task"])
    without = left_hand_tasks(run.results["no_task"])
    paths = run.left_hand_paths
    start = paths["no_task"][0]
    return _json(
        {
            "told_apart": bool(with_task) and not without,
            "left_hand_tasks_in_task_motion": with_task,
            "left_hand_tasks_in_no_task_motion": without,
            "left_hand_travel_m": float(np.linalg.norm(paths["no_task"][-1] - start)),
            "joint_limit_arrivals_s": run.limit_arrivals,
            "left_hand_paths_largest_gap_m": float(
                np.max(np.linalg.norm(paths["task"] - paths["no_task"], axis=1))
            ),
            "remaining_after_right_hand": {
                case: {key: float(p.shares[-1]) for key, p in projections.items()}
                for case, projections in run.after_right_hand.items()
            },
            "noise_only_share_after_right_hand": {
                case: {key: float(p.noise_shares[-1]) for key, p in projections.items()}
                for case, projections in run.after_right_hand.items()
            },
        }
    )


def fit_summary(fit: TrajectoryFit) -> dict[str, Any]:
    """R² (overall and per axis), rate and residuals of a hand fit."""
    return _json(
        {
            "frame": fit.frame,
            "r2": fit.fit.r2,
            "r2_per_axis": dict(zip(_AXIS_NAMES, fit.r2_per_axis, strict=True)),
            "rate_per_s": fit.fit.params["rate"],
            "gain_per_s": fit.fit.params["gain"],
            "residual_rms_early_m": fit.residual_rms(True),
            "residual_rms_after_m": fit.residual_rms(False),
            "encoder_noise_rms_m": float(np.linalg.norm(fit.noise)),
        }
    )


def projection_summary(projected: ProjectedMotion) -> dict[str, Any]:
    """Remaining-motion shares after each successive projection."""
    return _json(
        {
            "stages": projected.labels,
            "shares": projected.shares,
            "noise_only_shares": projected.noise_shares,
        }
    )
