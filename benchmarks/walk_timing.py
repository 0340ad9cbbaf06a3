"""``taskrec segment`` on a 10 s walk, timed as a user runs it (issue target: ≤ 10 s on one
core).

``python benchmarks/walk_timing.py [--steps 5] [--seed 0] [--repeats 2]``

The walk is our own stack of tasks stepping (:mod:`taskrec.experiments.stepping_scenarios`,
``steps`` steps, alternating feet, 200 Hz; five steps last 10–11 s). It is written to a
temporary ``.npz`` and segmented by the command line, start-up included, in a child process
pinned to one core with one BLAS thread, noise-free and with σ = 1e-4 rad of encoder noise.
Printed: the motion's length, each run's seconds and their ratio to the motion's length, the
switches found against the schedule's (within ±50 ms), and the target.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from segmentation import match_switches

import taskrec
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.experiments.stepping_scenarios import random_stepping
from taskrec.motion import save_motion
from taskrec.sequence.segments_file import load_segmentation

SIGMAS = (0.0, 1e-4)
TOLERANCE = 0.05
#: The target: seconds of segmentation for a 10 s walk.
TARGET_SECONDS = 10.0
ONE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def timed_segment(motion_file: Path, json_file: Path) -> float:
    """Wall-clock seconds of ``taskrec segment`` on ``motion_file`` (its JSON written to
    ``json_file``), in a child process on one core."""
    command = [
        sys.executable,
        "-m",
        "taskrec.apps.cli",
        "segment",
        str(motion_file),
        "--json",
        str(json_file),
        "--overwrite",
        "--quiet",
    ]
    core = min(os.sched_getaffinity(0))
    started = time.perf_counter()
    subprocess.run(
        command,
        check=True,
        env=os.environ | ONE_THREAD,
        stdout=subprocess.DEVNULL,
        preexec_fn=lambda: os.sched_setaffinity(0, {core}),
    )
    return time.perf_counter() - started


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    robot = taskrec.load_robot("talos")
    drawn = random_stepping(robot, np.random.default_rng([args.seed, 0]), steps=args.steps)
    duration = float(drawn.motion.t[-1] - drawn.motion.t[0])
    print(
        f"walk: {args.steps} steps, {duration:.2f} s, {len(drawn.motion)} samples, "
        f"{len(drawn.switches)} switches; one core, one BLAS thread, start-up included"
    )
    worst = 0.0
    with tempfile.TemporaryDirectory() as folder:
        for level, sigma in enumerate(SIGMAS):
            motion = drawn.motion
            if sigma > 0:
                noise = EncoderNoise(joints=sigma, free_flyer=0.0, seed=level)
                motion = add_encoder_noise(robot, motion, noise)
            motion_file, json_file = Path(folder, f"walk{level}.npz"), Path(folder, "seg.json")
            save_motion(motion, motion_file, overwrite=True)
            runs = [timed_segment(motion_file, json_file) for _ in range(args.repeats)]
            found = load_segmentation(json_file).switch_times
            timing, missed, spurious = match_switches(drawn.switches, found, TOLERANCE)
            worst = max(worst, max(runs) * TARGET_SECONDS / duration)
            print(
                f"σ = {sigma:g}: {', '.join(f'{s:.2f}' for s in runs)} s "
                f"({min(runs) / duration:.2f}–{max(runs) / duration:.2f} s per s of motion); "
                f"switches found {len(drawn.switches) - missed}/{len(drawn.switches)} "
                f"(worst {1000 * max(map(abs, timing), default=0.0):.0f} ms off), "
                f"spurious {spurious}"
            )
    verdict = "PASS" if worst <= TARGET_SECONDS else "FAIL"
    print(
        f"  {verdict}  taskrec segment on a 10 s walk ≤ 10 s (worst, scaled to 10 s: {worst:.1f} s)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
