"""Minimum-jerk models: fit time, parameter errors and which model explains which motion best.

Run: ``python benchmarks/minimum_jerk.py`` (``--trials N``, default 100; ``--seed S``). Motions
are 3-D, sampled at 100 Hz for 2 s (the paper's motion capture rate), with white noise
σ ∈ {0, 1 mm, 5 mm} on every coordinate:

* **reaches**: a straight line of length 0.15–0.5 m in a random direction from a random start,
  onset 0.1–0.5 s, duration 0.6–1.2 s (ending before 1.8 s). The paper's four-stage profile
  (eq. 10) takes stage shares ``t1/D`` in [0.12, 0.35], ``t3/D`` in [0.12, 0.45]; the
  Flash–Hogan profile is the quintic;
* **decays**: ``x1 exp(-x2 t) + x3`` from ``t = 0`` (a robot task), rate 1–5 1/s, ``|x1|``
  0.15–0.5 m.

Printed:

1. for each model on its own motions: median and 95th-percentile fit time, and errors of the
   onset, the durations, the jerks (relative) and the end position, median and 95th percentile
   (the four-stage model in both modes; in ``"axis"`` mode the coordinate that moves most);
2. the confusion: for each kind of motion, how often each model's score ``1 - R²`` is the
   lowest, and the median score of each model.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from taskrec.models.base import Fit, ReachParams, TemporalModel
from taskrec.models.exponential import ExponentialModel
from taskrec.models.flash_hogan import FlashHoganModel
from taskrec.models.jerk_stages import JerkStages, JerkStagesModel, JerkStagesParams
from taskrec.models.minimum_jerk import minimum_jerk_profile

RATE, SPAN = 100.0, 2.0
NOISES = (0.0, 1e-3, 5e-3)
T = np.arange(round(SPAN * RATE) + 1) / RATE


def random_line(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Start (random in a 1 m cube) and displacement (0.15–0.5 m, random direction) [m]."""
    direction = rng.standard_normal(3)
    direction /= np.linalg.norm(direction)
    return rng.uniform(-0.5, 0.5, 3), rng.uniform(0.15, 0.5) * direction


def random_timing(rng: np.random.Generator) -> tuple[float, float]:
    """Onset and duration [s] of a reach that ends before 1.8 s."""
    duration = rng.uniform(0.6, 1.2)
    return rng.uniform(0.1, min(0.5, 1.8 - duration)), duration


def jerk_stages_reach(rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    """A four-stage reach and its true parameters (per coordinate jerks ``K * u``)."""
    start, delta = random_line(rng)
    onset, duration = random_timing(rng)
    share1, share3 = rng.uniform(0.12, 0.35), rng.uniform(0.12, 0.45)
    shares = np.array([share1, 1.0 - share1 - share3, share3]) * duration
    unit = JerkStages.from_durations(*shares, 1.0)
    amplitude = float(np.linalg.norm(delta))
    stages = JerkStages.from_durations(*shares, amplitude / unit.displacement)
    y = start + np.outer(stages.position(T - onset), delta / amplitude)
    return y, {"t0": onset, "stages": stages, "end": start + delta, "direction": delta / amplitude}


def flash_hogan_reach(rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    """A Flash–Hogan reach and its true parameters."""
    start, delta = random_line(rng)
    onset, duration = random_timing(rng)
    y = start + np.outer(minimum_jerk_profile((T - onset) / duration)[0], delta)
    return y, {"t0": onset, "duration": duration, "end": start + delta}


def decay(rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    """An exponential decay from ``t = 0`` and its rate."""
    target, amplitude = random_line(rng)
    rate = rng.uniform(1.0, 5.0)
    return target + np.outer(np.exp(-rate * T), amplitude), {"rate": rate}


GENERATORS: dict[str, Callable[[np.random.Generator], tuple[np.ndarray, dict]]] = {
    "exponential": decay,
    "jerk_stages": jerk_stages_reach,
    "flash_hogan": flash_hogan_reach,
}


def timed_fit(model: TemporalModel, y: np.ndarray) -> tuple[Fit, float]:
    started = time.perf_counter()
    fit = model.fit(T, y)
    return fit, time.perf_counter() - started


def jerk_stages_errors(fit: Fit, truth: dict) -> dict[str, float]:
    """Onset and duration errors [ms], relative jerk errors, end error [mm]."""
    stages, u = truth["stages"], truth["direction"]
    p = fit.params
    assert isinstance(p, JerkStagesParams)
    axis = int(np.argmax(np.abs(u))) if p.mode == "axis" else None
    scale = u[axis] if axis is not None else 1.0

    def value(key: str) -> float:
        """The fitted stage parameter ``key``, on the axis that moves most in ``"axis"`` mode."""
        v = getattr(p, key)
        return float(v[axis]) if axis is not None else float(v)

    errors = {"t0 [ms]": abs(value("t0") - truth["t0"]) * 1e3}
    for i in (1, 2, 3):
        errors[f"t{i} [ms]"] = abs(value(f"t{i}") - getattr(stages, f"t{i}")) * 1e3
    for i in (1, 2, 3):
        true_jerk = getattr(stages, f"k{i}") * scale
        errors[f"K{i} rel"] = abs(value(f"K{i}") / true_jerk - 1.0)
    errors["end [mm]"] = float(np.linalg.norm(p.end - truth["end"])) * 1e3
    return errors


def flash_hogan_errors(fit: Fit, truth: dict) -> dict[str, float]:
    """Onset and duration errors [ms], end error [mm]."""
    p = fit.params
    assert isinstance(p, ReachParams)
    return {
        "t0 [ms]": abs(p.t0 - truth["t0"]) * 1e3,
        "D [ms]": abs(p.duration - truth["duration"]) * 1e3,
        "end [mm]": float(np.linalg.norm(p.end - truth["end"])) * 1e3,
    }


def print_accuracy(trials: int, rng: np.random.Generator) -> None:
    cases = [
        ("jerk_stages axis", JerkStagesModel("axis"), jerk_stages_reach, jerk_stages_errors),
        ("jerk_stages dir", JerkStagesModel("direction"), jerk_stages_reach, jerk_stages_errors),
        ("flash_hogan", FlashHoganModel(), flash_hogan_reach, flash_hogan_errors),
    ]
    print("Own motions: median / 95th percentile")
    for label, model, generate, measure in cases:
        for sigma in NOISES:
            times, errors, r2 = [], [], []
            for _ in range(trials):
                y, truth = generate(rng)
                fit, elapsed = timed_fit(model, y + sigma * rng.standard_normal(y.shape))
                times.append(elapsed * 1e3)
                errors.append(measure(fit, truth))
                r2.append(fit.r2)
            columns = [f"time {_pair(times, '.1f')} ms", f"min R² {min(r2):.5f}"]
            columns += [f"{key} {_pair([e[key] for e in errors])}" for key in errors[0]]
            print(f"  {label:<17} σ={sigma * 1e3:g} mm: " + " | ".join(columns))


def _pair(values: list[float], spec: str = ".3g") -> str:
    return f"{np.median(values):{spec}}/{np.percentile(values, 95):{spec}}"


def print_confusion(trials: int, rng: np.random.Generator) -> None:
    models: dict[str, TemporalModel] = {
        "exponential": ExponentialModel(),
        "js axis": JerkStagesModel("axis"),
        "js dir": JerkStagesModel("direction"),
        "flash_hogan": FlashHoganModel(),
    }
    contests = {
        "exp / js axis / FH": ("exponential", "js axis", "flash_hogan"),
        "exp / js dir / FH": ("exponential", "js dir", "flash_hogan"),
    }
    for sigma in NOISES:
        scores = {kind: {name: [] for name in models} for kind in GENERATORS}
        for kind, generate in GENERATORS.items():
            for _ in range(trials):
                y, _ = generate(rng)
                y = y + sigma * rng.standard_normal(y.shape)
                for name, model in models.items():
                    scores[kind][name].append(model.fit(T, y).score)
        print(f"\nConfusion at σ={sigma * 1e3:g} mm (share of motions where a model scores best)")
        for title, contenders in contests.items():
            print(f"  {title:<20}" + "".join(f"{name:>13}" for name in contenders))
            for kind in GENERATORS:
                table = np.array([scores[kind][name] for name in contenders])
                wins = np.bincount(np.argmin(table, axis=0), minlength=len(contenders))
                row = "".join(f"{w / trials:>13.0%}" for w in wins)
                print(f"  {kind + ' motion':<20}{row}")
        print("  median score 1 - R²" + "".join(f"{name:>13}" for name in models))
        for kind in GENERATORS:
            row = "".join(f"{np.median(scores[kind][name]):>13.2e}" for name in models)
            print(f"  {kind + ' motion':<20}{row}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    print_accuracy(args.trials, rng)
    print_confusion(args.trials, rng)


if __name__ == "__main__":
    main()
