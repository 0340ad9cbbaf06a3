"""``taskrec batch`` in Python: recognize every motion file of a folder, in parallel, resumable.

Simulates six short reaches of the right hand (different targets and gains), recognizes them with
two worker processes, then runs again (everything is reused) and prints the summary table.
Pass ``--dask tcp://HOST:8786`` to run on a Dask cluster instead.

Run: ``python examples/batch.py [OUT_DIR] [--dask ADDRESS]`` (default ``examples_out``).
"""

import argparse
import csv
import os
from pathlib import Path

import numpy as np

import taskrec
from taskrec.experiments.scenarios import build_stack

#: At most this many seconds of motion are simulated (the tests set it to run quickly).
SECONDS = float(os.environ.get("TASKREC_EXAMPLE_SECONDS", "inf"))

if __name__ == "__main__":  # worker processes import this file: build nothing at import
    parser = argparse.ArgumentParser()
    parser.add_argument("out", nargs="?", default="examples_out")
    parser.add_argument("--dask")
    args = parser.parse_args()
    motions = Path(args.out) / "batch_motions"
    motions.mkdir(parents=True, exist_ok=True)
    robot = taskrec.load_robot("talos")
    q0 = robot.posture("half_sitting")
    rng = np.random.default_rng(0)
    for i in range(6):
        entries = [
            {
                "name": "position:right_hand",
                "kind": "position",
                "frames": ["right_hand"],
                "gain": float(rng.uniform(2, 6)),
                "offset": rng.uniform(-0.1, 0.1, 3).tolist(),
            }
        ]
        stack = build_stack(robot, entries, q0, dt=0.01)
        motion = taskrec.simulate(robot, q0, stack, dt=0.01, duration=min(1.5, SECONDS))
        taskrec.save_motion(motion, motions / f"reach_{i}.npz", robot=robot, overwrite=True)

    results = Path(args.out) / "batch_results"
    summary = taskrec.run_batch(motions, results, jobs=2, dask_address=args.dask)
    print(summary.line())
    again = taskrec.run_batch(motions, results, jobs=2, dask_address=args.dask)
    print(again.line())  # resumed: every file already done
    with open(summary.csv_path, newline="") as fh:
        for row in csv.DictReader(fh):
            print(f"  {Path(row['file']).name}: {row['status']}, tasks {row['task_names']}")
