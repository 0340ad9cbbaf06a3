"""Recognition on motions no candidate library explains (issue target printed).

Each motion moves every joint of the robot along its own random smooth spline
(:mod:`taskrec.experiments.random_splines`: knots every 0.8 s within 0.3 rad of the reference
posture, 4 s at 200 Hz, base fixed), with encoder noise σ = 1e-4 rad. No controller made them,
so every task recognized on them is false. Recognized with the default settings and
candidates, contacts detected, on Talos and G1. Prints, per robot and over both:

* how many motions got each verdict, with the 95 % Wilson interval of the share ``explained``
  (target: at most 5 % on the test split);
* the recognized tasks per motion (median, 90th percentile, largest), and how many of them
  have evidence;
* the confidence of those (all false) tasks: how many were reported at 0.5 or more.

``--split dev`` (default: seed series 0, 20 motions per robot) is for looking and tuning;
``--split test`` (the disjoint series 1 000 000, 50 per robot) is only reported.
``--records FILE`` appends the recognized tasks (all false) for ``benchmarks/calibration.py``.

``python benchmarks/unexplained.py [--split dev|test] [--count N] [--jobs 2] [--records FILE]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from calibration import wilson

import taskrec
from taskrec.experiments.random_splines import spline_motion, spline_rng

ROBOTS = ("talos", "g1")
SIGMA = 1e-4
DEV_SEED, TEST_SEED = 0, 1_000_000
DEV_COUNT, TEST_COUNT = 20, 50
#: Largest share of these motions that may be called ``explained`` (the issue's target).
TARGET = 0.05


@dataclass
class Outcome:
    """One motion's recognition: verdict, task counts, and its tasks' records."""

    robot: str
    index: int
    verdict: str
    tasks: int
    with_evidence: int
    records: list[dict[str, Any]] = field(default_factory=list)


def run_one(robot_name: str, seed: int, index: int) -> Outcome:
    """Draw motion ``index`` of the series ``seed`` on ``robot_name``, add noise, recognize."""
    robot = taskrec.load_robot(robot_name)
    rng = spline_rng(seed, index)
    clean = spline_motion(robot, rng)
    noise = taskrec.EncoderNoise(joints=SIGMA, free_flyer=0.0, seed=int(rng.integers(2**31)))
    result = taskrec.recognize(robot, taskrec.add_encoder_noise(robot, clean, noise))
    records = [
        {
            "key": task.name,
            "evidence": task.evidence,
            "score": task.score if task.moving else None,
            "noise_score": task.noise_score,
            "support": task.support,
            "confidence": task.confidence,
            "true": False,
        }
        for task in result.found
    ]
    supported = sum(task.evidence not in (None, "none") for task in result.tasks)
    state = result.verdict.state if result.verdict is not None else ""
    return Outcome(robot_name, index, state, len(result.tasks), supported, records)


def summary_lines(outcomes: Sequence[Outcome], label: str) -> list[str]:
    """The printed block of ``outcomes`` (module doc)."""
    count = len(outcomes)
    states = {s: sum(o.verdict == s for o in outcomes) for s in ("explained", "partial")}
    states["unexplained"] = count - sum(states.values())
    low, high = wilson(states["explained"], count)
    share = states["explained"] / count
    verdict = "PASS" if share <= TARGET else "FAIL"
    tasks = [o.tasks for o in outcomes]
    records = [r for o in outcomes for r in o.records]
    confident = sum((r["confidence"] or 0.0) >= 0.5 for r in records)
    return [
        f"{label}: {count} motions: explained {states['explained']}, partial "
        f"{states['partial']}, unexplained {states['unexplained']}",
        f"  share explained {share:.3f} [{low:.3f}, {high:.3f}] (target ≤ {TARGET}) {verdict}",
        f"  tasks per motion: median {statistics.median(tasks):g}, p90 "
        f"{np.percentile(tasks, 90):g}, max {max(tasks)}; with evidence "
        f"{sum(o.with_evidence for o in outcomes)} of {sum(tasks)}",
        f"  tasks reported with confidence ≥ 0.5 (all false): {confident} of {len(records)}",
    ]


def markdown_row(outcomes: Sequence[Outcome], label: str) -> str:
    """The README table's row of ``outcomes``: verdict counts with the interval of the share
    explained, and the stack sizes (median / 90th percentile / worst)."""
    count = len(outcomes)
    explained = sum(o.verdict == "explained" for o in outcomes)
    partial = sum(o.verdict == "partial" for o in outcomes)
    low, high = wilson(explained, count)
    stacks = [o.with_evidence for o in outcomes]
    return (
        f"| {label} | {count} | {explained / count:.3f} [{low:.3f}, {high:.3f}] | {partial} | "
        f"{count - explained - partial} | {statistics.median(stacks):g} / "
        f"{np.percentile(stacks, 90):g} / {max(stacks)} |"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=("dev", "test"), default="dev")
    parser.add_argument("--count", type=int, default=None, help="motions per robot")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--records", help="append the recognized tasks as JSON lines here")
    parser.add_argument("--markdown", help="write the README table here")
    args = parser.parse_args(argv)
    seed = TEST_SEED if args.split == "test" else DEV_SEED
    count = args.count or (TEST_COUNT if args.split == "test" else DEV_COUNT)
    jobs = [(robot, seed, index) for robot in ROBOTS for index in range(count)]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        outcomes = list(pool.map(run_one, *zip(*jobs, strict=True)))
    print(f"Split {args.split} (seed series {seed}); σ = {SIGMA} rad; default settings\n")
    for robot in ROBOTS:
        print("\n".join(summary_lines([o for o in outcomes if o.robot == robot], robot)))
    print("\n".join(summary_lines(outcomes, "both")))
    if args.markdown:
        rows = [markdown_row([o for o in outcomes if o.robot == r], r) for r in ROBOTS]
        header = (
            "| robot | motions | share explained [95 % CI] | partial | unexplained "
            "| tasks with evidence per motion |\n|---|---|---|---|---|---|\n"
        )
        with open(args.markdown, "w", encoding="utf-8") as out:
            out.write(header + "\n".join([*rows, markdown_row(outcomes, "both")]) + "\n")
    if args.records:
        with open(args.records, "a", encoding="utf-8") as out:
            for o in outcomes:
                for r in o.records:
                    where = {"split": args.split, "generator": f"splines-{o.robot}"}
                    out.write(json.dumps(where | {"sigma": SIGMA, "index": o.index} | r) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
