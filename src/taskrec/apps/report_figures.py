"""The figures of the HTML report (:mod:`taskrec.apps.report`), as PNG bytes: task
trajectories against their recognized models, the remaining motion over the selections, and the
replay overlay. Each is drawn on its own Agg canvas (:func:`taskrec.apps.plots.agg_figure`).
"""

from __future__ import annotations

import numpy as np

from taskrec.apps.plots import ERROR_UNITS, agg_figure
from taskrec.motion import Motion
from taskrec.outputs import figure_png
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot

#: Resolution of the embedded figures [dots per inch].
DPI = 90
#: Joints drawn in the replay overlay (those whose observed range is largest).
REPLAY_JOINTS = 6


def model_error(initial: np.ndarray, gain: float | None, dt: float, count: int) -> np.ndarray:
    """The recognized model of a task's error: ``e_k = e_0 (1 - λ Δt)^k``, shape ``(count, m)``,
    from the initial error ``e_0`` (shape ``(m,)``), the discrete gain ``λ`` [1/s] (None for a
    hold: constant) and the period ``Δt`` [s]."""
    decay = np.ones(count) if gain is None else (1.0 - gain * dt) ** np.arange(count)
    return decay[:, None] * np.asarray(initial, dtype=float)[None, :]


def task_figure(
    tasks: list[RecognizedTask],
    t: np.ndarray,
    observed: dict[str, np.ndarray],
    executed: dict[str, np.ndarray],
    dt: float,
) -> bytes:
    """PNG of each task's error components against time ``t`` [s] (shape ``(T,)``): observed
    (``observed[name]``, shape ``(T, m)``, solid), the recognized model (:func:`model_error`
    with period ``dt`` [s], dashed) and replayed (``executed[name]``, dotted)."""
    fig = agg_figure((9, 2.1 * len(tasks) + 0.6))
    axes = np.atleast_1d(fig.subplots(len(tasks), 1, sharex=True))
    for ax, task in zip(axes, tasks, strict=True):
        obs, exe = observed[task.name], executed[task.name]
        model = model_error(obs[0], task.gain, dt, len(obs))
        for k in range(obs.shape[1]):
            color = f"C{k % 10}"
            ax.plot(t, obs[:, k], color=color, lw=1.6, label=f"e{k} observed")
            ax.plot(t, model[:, k], color=color, ls="--", lw=1.0)
            ax.plot(t, exe[:, k], color=color, ls=":", lw=1.2)
        gain = "hold" if task.gain is None else f"λ = {task.gain:.3f} 1/s"
        ax.set_title(f"{task.name}  ({task.kind}, priority {task.priority}, {gain})", loc="left")
        ax.set_ylabel(f"[{ERROR_UNITS.get(task.kind, '-')}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return figure_png(fig, DPI)


def remaining_figure(result: RecognitionResult) -> bytes:
    """PNG of the share of the motion's energy left after the contacts and each task (log
    scale), with the significance threshold at which selection stopped."""
    shares = np.maximum(np.asarray(result.remaining_motion, dtype=float), 1e-16)
    labels = ["contacts"] + [f"+ {task.name}" for task in result.tasks]
    labels = labels[: len(shares)]
    fig = agg_figure((9, 3.4))
    ax = fig.subplots()
    x = np.arange(len(shares))
    ax.semilogy(x, shares, "o-", color="C0", label="remaining motion")
    threshold = result.stop.get("threshold")
    if threshold:
        ax.axhline(float(threshold), color="C3", ls="--", label="significance threshold")
    ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("share of the motion's energy")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return figure_png(fig, DPI)


def replay_figure(robot: Robot, observed: Motion, replayed: Motion) -> bytes:
    """PNG of the :data:`REPLAY_JOINTS` joints whose observed range is largest: observed
    (colour) and replayed (dotted) angles [rad] against time [s]."""
    names = robot.configuration_names()
    start = 7 if robot.has_free_flyer else 0
    spans = np.ptp(observed.q[:, start:], axis=0)
    chosen = start + np.argsort(spans)[::-1][:REPLAY_JOINTS]
    t = observed.t - observed.t[0]
    fig = agg_figure((9, 3.8))
    ax = fig.subplots()
    for k, col in enumerate(chosen):
        color = f"C{k % 10}"
        ax.plot(t, observed.q[:, col], color=color, lw=1.8, label=names[col])
        ax.plot(t, replayed.q[:, col], color="k", ls=":", lw=1.0)
    ax.plot([], [], color="k", ls=":", label="replayed")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [rad]")
    ax.set_title("joints moving most: observed (colour) and replayed (dotted)", loc="left")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=4, loc="best")
    fig.tight_layout()
    return figure_png(fig, DPI)
