"""``summary.json`` of the paper's experiments: the numbers behind the figures, JSON-ready."""

from __future__ import annotations

from typing import Any

import numpy as np

from taskrec.experiments.paper.data import (
    AXIS_NAMES,
    Experiment,
    PaperRun,
    ProjectedMotion,
    TrajectoryFit,
)
from taskrec.recognition.result import RecognitionResult


def build_summary(run: PaperRun) -> dict[str, Any]:
    """The numbers behind the figures, JSON-ready (see the doc of each part's function)."""
    return {
        "paper": "Hak, Mansard, Stasse: Humanoid Robot Task Recognition from Movement Analysis "
        "(Humanoids 2010)",
        "robot": run.experiments["no_task"].robot.name,
        "experiments": {
            key: _experiment_summary(exp, run.results[key]) for key, exp in run.experiments.items()
        },
        "look_alike_pair": _pair_summary(run),
        "fits": {role: _fit_summary(fit) for role, fit in run.fits.items()},
        "scale_test_successive_projections": _projection_summary(run.successive),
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


def _experiment_summary(experiment: Experiment, result: RecognitionResult) -> dict[str, Any]:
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


def _left_hand_tasks(result: RecognitionResult) -> list[str]:
    """Names of the recognized tasks that act on the left hand."""
    return [task.name for task in result.tasks if "left_hand" in task.frames]


def _pair_summary(run: PaperRun) -> dict[str, Any]:
    """Whether the look-alike pair is told apart, and the motion left after the right hand."""
    with_task = _left_hand_tasks(run.results["task"])
    without = _left_hand_tasks(run.results["no_task"])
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


def _fit_summary(fit: TrajectoryFit) -> dict[str, Any]:
    """R² (overall and per axis), rate and gain [1/s] and residuals [m] of a hand fit."""
    return _json(
        {
            "frame": fit.frame,
            "r2": fit.fit.r2,
            "r2_per_axis": dict(zip(AXIS_NAMES, fit.r2_per_axis, strict=True)),
            "rate_per_s": fit.params.rate,
            "gain_per_s": fit.params.gain,
            "residual_rms_early_m": fit.residual_rms(True),
            "residual_rms_after_m": fit.residual_rms(False),
            "encoder_noise_rms_m": float(np.linalg.norm(fit.noise)),
        }
    )


def _projection_summary(projected: ProjectedMotion) -> dict[str, Any]:
    """Remaining-motion shares after each successive projection."""
    return _json(
        {
            "stages": projected.labels,
            "shares": projected.shares,
            "noise_only_shares": projected.noise_shares,
        }
    )
