"""The paper's run: simulate the shipped stack files, observe them through noisy encoders,
recognize, project and fit, then write the figures and ``summary.json``."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.control.examples import example_stack
from taskrec.control.simulate import EncoderNoise, add_encoder_noise, simulate
from taskrec.control.stackfile import load_stack_file
from taskrec.errors import TaskrecError
from taskrec.experiments.paper.data import Experiment, PaperRun
from taskrec.experiments.paper.figures import FIGURES, write_figures
from taskrec.experiments.paper.fits import fit_hand
from taskrec.experiments.paper.projections import (
    hand_positions,
    limit_arrivals,
    recognized_projection,
    right_hand_projection,
)
from taskrec.experiments.paper.summary import build_summary
from taskrec.outputs import write_file
from taskrec.recognition.pipeline import recognize

#: Stack files of the three experiments, by experiment key.
STACK_FILES = {
    "no_task": "paper_reach_no_task.yaml",
    "task": "paper_reach_task.yaml",
    "scale_test": "paper_scale_test.yaml",
}
#: File name of the summary written beside the figures.
SUMMARY = "summary.json"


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
        The summary written to ``summary.json`` (see
        :func:`taskrec.experiments.paper.summary.build_summary`).
    """
    started = time.perf_counter()
    encoder = EncoderNoise(joints=noise, seed=seed)
    _check_scale(duration_scale)
    out_dir = Path(out_dir)
    _prepare_output(out_dir)
    run = _compute(encoder, duration_scale)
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


def _compute(encoder: EncoderNoise, duration_scale: float) -> PaperRun:
    """Simulate, observe, recognize, project and fit every experiment."""
    experiments = {
        key: _run_experiment(key, name, encoder, duration_scale)
        for key, name in STACK_FILES.items()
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
    """Refuse a duration factor that is not a positive finite number."""
    if not (np.isfinite(duration_scale) and duration_scale > 0):
        raise TaskrecError(f"duration_scale must be a positive number, got {duration_scale!r}")


def _prepare_output(out_dir: Path) -> None:
    """Create ``out_dir``; refuse when it is a file or holds a file this run would write."""
    if out_dir.exists() and not out_dir.is_dir():
        raise TaskrecError(f"{out_dir} exists and is not a folder")
    for name in (*FIGURES, SUMMARY):
        if (out_dir / name).exists():
            raise TaskrecError(
                f"{out_dir / name} exists; not overwriting it (choose another output folder)"
            )
    out_dir.mkdir(parents=True, exist_ok=True)


def _run_experiment(
    key: str, stack_file: str, encoder: EncoderNoise, duration_scale: float
) -> Experiment:
    """Simulate a shipped stack file for ``duration_scale`` times its duration and observe it
    through ``encoder``."""
    scenario = load_stack_file(example_stack(stack_file))
    duration = scenario.duration * duration_scale
    clean = simulate(scenario.robot, scenario.q0, scenario.stack, scenario.dt, duration)
    observed = add_encoder_noise(scenario.robot, clean, encoder)
    return Experiment(key, stack_file, scenario, clean, observed)
