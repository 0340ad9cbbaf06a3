"""Segmentation of stepping motions made by taskrec's own stack of tasks (issue targets printed).

Draws ``--count`` stepping motions of Talos (:mod:`taskrec.experiments.stepping_scenarios`:
1–3 steps, each a CoM shift over the support foot, a contact lifted with the swing foot raised,
lowered, and landed), segments each with the contacts left to detection (contact phases,
:mod:`taskrec.sequence.contact_phases`) at σ ∈ {0, 1e-4} rad of joint encoder noise, and prints:

* switches found within ±50 ms, spurious ones, median and largest timing error;
* per phase: precision and recall of the moving tasks (against the segment that overlaps the
  phase most; a recognized ``pose`` of a frame is its ``position`` and ``orientation``, the
  swing foot's two tasks, whose orientation is a hold), and the share of phases whose contacts
  are the true ones;
* seconds per motion.

``--split dev`` (seed series 0) is for looking and tuning; ``--split test`` (series 1 000 000)
is only reported.

``python benchmarks/stepping.py [--split dev|test] [--count N] [--jobs 2] [--failures]
[--markdown FILE]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from calibration import wilson
from segmentation import match_switches, recognized_key

import taskrec
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.experiments.scheduled_scenarios import ScheduledScenario
from taskrec.experiments.stepping_scenarios import random_stepping
from taskrec.sequence.segmentation import segment
from taskrec.sequence.segments import SegmentationResult

SIGMAS = (0.0, 1e-4)
TOLERANCE = 0.05
SEEDS = {"dev": 0, "test": 1_000_000}


@dataclass
class Trial:
    """One motion at one noise level."""

    index: int
    sigma: float
    switches: int
    timing: list[float]
    missed: int
    spurious: int
    tp: int = 0
    fp: int = 0
    fn: int = 0
    phases: int = 0
    contacts_right: int = 0
    seconds: float = 0.0
    mismatches: list[str] = field(default_factory=list)


def found_keys(task: taskrec.RecognizedTask) -> set[str]:
    """Keys of a recognized moving task; a pose is its position and orientation."""
    key = recognized_key(task)
    if task.kind == "pose":
        frame = ",".join(task.frames)
        return {f"position:{frame}", f"orientation:{frame}"}
    return {key}


def evaluate(drawn: ScheduledScenario, result: SegmentationResult, trial: Trial) -> Trial:
    """Score the phases' stacks and contacts of one segmentation."""
    for truth in drawn.segments:
        overlap = [
            max(0.0, min(truth.end, s.end) - max(truth.start, s.start)) for s in result.segments
        ]
        seg = result.segments[int(np.argmax(overlap))]
        found = (
            set().union(*(found_keys(t) for t in seg.result.moving)) if seg.result.moving else set()
        )
        true = set(truth.moving)
        extra = found - true - set(truth.ambiguous) - set(truth.still)
        trial.tp += len(true & found)
        trial.fn += len(true - found)
        trial.fp += len(extra)
        trial.phases += 1
        right = sorted(seg.result.contacts) == sorted(truth.contacts)
        trial.contacts_right += right
        if true - found or extra or not right:
            trial.mismatches.append(
                f"[{truth.start:.2f},{truth.end:.2f}] true {sorted(true)} {truth.contacts} "
                f"found {sorted(found)} {seg.result.contacts}"
            )
    return trial


def run_one(task: tuple[int, int]) -> list[Trial]:
    """Draw motion ``index`` of series ``seed`` and segment it at every noise level."""
    index, seed = task
    robot = taskrec.load_robot("talos")
    drawn = random_stepping(robot, np.random.default_rng([seed, index]))
    trials = []
    for level, sigma in enumerate(SIGMAS):
        motion = drawn.motion
        if sigma > 0:
            noise = EncoderNoise(joints=sigma, free_flyer=0.0, seed=1000 * index + level)
            motion = add_encoder_noise(robot, motion, noise)
        started = time.perf_counter()
        result = segment(robot, motion)
        seconds = time.perf_counter() - started
        timing, missed, spurious = match_switches(drawn.switches, result.switch_times, TOLERANCE)
        trial = Trial(index, sigma, len(drawn.switches), timing, missed, spurious, seconds=seconds)
        trials.append(evaluate(drawn, result, trial))
    return trials


def report(trials: Sequence[Trial], sigma: float, rows: list[str]) -> tuple[float, float, float]:
    """Print one noise level's line and append its Markdown row to ``rows``; returns the found
    share, precision and recall."""
    switches = sum(t.switches for t in trials)
    found = switches - sum(t.missed for t in trials)
    errors = [abs(e) for t in trials for e in t.timing]
    tp, fp, fn = (sum(getattr(t, k) for t in trials) for k in ("tp", "fp", "fn"))
    phases = sum(t.phases for t in trials)
    right = sum(t.contacts_right for t in trials)
    precision, recall = tp / max(tp + fp, 1), tp / max(tp + fn, 1)
    low, high = wilson(found, switches)
    print(
        f"{sigma:>8g} {switches:>8d} {found / max(switches, 1):>6.3f} [{low:.3f}, {high:.3f}] "
        f"{sum(t.spurious for t in trials):>8d} "
        f"{1e3 * np.median(errors) if errors else float('nan'):>7.1f} / "
        f"{1e3 * max(errors) if errors else float('nan'):<6.1f} {precision:>9.3f} {recall:>7.3f} "
        f"{right / max(phases, 1):>9.3f} {np.mean([t.seconds for t in trials]):>9.2f}"
    )
    timing = f"{1e3 * np.median(errors):.0f} / {1e3 * max(errors):.0f} ms" if errors else "-"
    rows.append(
        f"| {sigma:g} | {found}/{switches} [{low:.2f}, {high:.2f}] | "
        f"{sum(t.spurious for t in trials)} | {timing} | {precision:.3f} / {recall:.3f} | "
        f"{right}/{phases} | {np.mean([t.seconds for t in trials]):.1f} |"
    )
    return found / max(switches, 1), precision, recall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=tuple(SEEDS), default="dev")
    parser.add_argument("--count", type=int, help="motions (default: dev 10, test 30)")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--failures", action="store_true", help="print each mismatch")
    parser.add_argument("--markdown", help="also write the table as Markdown to this file")
    args = parser.parse_args()
    count = args.count or (10 if args.split == "dev" else 30)
    started = time.perf_counter()
    tasks = [(i, SEEDS[args.split]) for i in range(count)]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        runs = list(pool.map(run_one, tasks))
    print(f"Segmentation of {count} stepping motions (Talos, contacts detected), {args.split}\n")
    print(
        f"{'σ [rad]':>8} {'switches':>8} {'found ±50 ms [95% CI]':>22} {'spurious':>8} "
        f"{'timing med/max [ms]':>16} {'precision':>9} {'recall':>7} {'contacts':>9} "
        f"{'s/motion':>9}"
    )
    targets, rows = (
        [],
        [
            "| σ [rad] | switches within ±50 ms [95% CI] | spurious | timing median / max "
            "| phase stacks precision / recall | phases with the true contacts | s per motion |",
            "|---|---|---|---|---|---|---|",
        ],
    )
    for level, sigma in enumerate(SIGMAS):
        found, precision, recall = report([r[level] for r in runs], sigma, rows)
        targets += [
            (f"σ={sigma:g}: switches within ±50 ms ≥ 0.95", found >= 0.95),
            (f"σ={sigma:g}: phase stacks precision ≥ 0.95", precision >= 0.95),
            (f"σ={sigma:g}: phase stacks recall ≥ 0.95", recall >= 0.95),
        ]
    if args.markdown:
        Path(args.markdown).write_text("\n".join(rows) + "\n", encoding="utf-8")
    print("\nTargets:")
    for name, met in targets:
        print(f"  {'PASS' if met else 'FAIL'}  {name}")
    if args.failures:
        print("\nMismatches:")
        for run in runs:
            for trial in run:
                for line in trial.mismatches:
                    print(f"  #{trial.index} σ={trial.sigma:g} {line}")
    print(f"\nTotal: {time.perf_counter() - started:.1f} s wall clock with {args.jobs} worker(s).")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
