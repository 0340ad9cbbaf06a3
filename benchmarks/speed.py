"""Speed of recognition against the cost of kinematics (issue targets printed).

The standard case: Talos (38 velocity DoF) with both feet fixed, a 5-task stack (right hand,
left hand, head gaze, CoM over the feet, torso upright), sampled at 200 Hz with encoder noise
σ = 1e-4 rad, recognized with the default candidate library (22 candidates). For each motion
length it prints, measured in the same run (median of ``--repeat`` runs):

* the **kinematic floor**: the time Pinocchio needs for every candidate's frame placement and
  Jacobian (and the CoM Jacobian) at every sample: ``computeJointJacobians``,
  ``updateFramePlacements``, ``getFrameJacobian`` per candidate frame, ``jacobianCenterOfMass``;
* full recognition time (``taskrec.recognize``, contacts detected);
* their ratio, and how much faster than real time recognition runs;
* the peak memory recognition allocates (``tracemalloc``: NumPy's arrays included).

``python benchmarks/speed.py [--lengths 10 60] [--repeat 3]`` (600 s motions need far more
memory than the targets allow today: per-sample Jacobians of every candidate are kept).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import tracemalloc
from collections.abc import Sequence

import pinocchio as pin

import taskrec
from taskrec.candidates import default_candidates
from taskrec.motion import Motion
from taskrec.robots import Robot
from taskrec.simulate import EncoderNoise, add_encoder_noise
from taskrec.stackfile import scenario_from_dict

DT = 0.005
SIGMA = 1e-4
STACK = {
    "robot": "talos",
    "dt": DT,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {"kind": "orientation", "frames": ["torso"], "gain": 5.0},
        {"kind": "position", "frames": ["right_hand"], "gain": 2.0, "offset": [0.2, -0.05, 0.1]},
        {"kind": "position", "frames": ["left_hand"], "gain": 1.5, "offset": [0.15, 0.05, 0.1]},
        {"kind": "gaze", "frames": ["head"], "gain": 1.0, "point": [2.0, -0.5, 1.2]},
        {"kind": "com", "dims": [0, 1], "gain": 3.0},
    ],
}


def standard_motion(robot: Robot, duration: float) -> Motion:
    """The standard case's motion of ``duration`` seconds, with encoder noise."""
    scenario = scenario_from_dict({**STACK, "duration": duration})
    clean = scenario.simulate(noisy=False)
    return add_encoder_noise(robot, clean, EncoderNoise(joints=SIGMA, free_flyer=0.0, seed=1))


def kinematic_floor(robot: Robot, motion: Motion) -> float:
    """Seconds Pinocchio takes for every candidate's placement and Jacobian at every sample."""
    model, data = robot.model, robot.model.createData()
    frames = sorted(
        {robot.frame_id(f) for entry in default_candidates(robot) for f in entry.get("frames", [])}
        | {robot.frame_id(c) for c in ("left_foot", "right_foot")}
    )
    started = time.perf_counter()
    for q in motion.q:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fid in frames:
            pin.getFrameJacobian(model, data, fid, pin.LOCAL)
        pin.jacobianCenterOfMass(model, data, q, False)
    return time.perf_counter() - started


def recognition(robot: Robot, motion: Motion) -> tuple[float, float]:
    """Seconds and peak traced memory [bytes] of one recognition."""
    tracemalloc.start()
    started = time.perf_counter()
    taskrec.recognize(robot, motion)
    seconds = time.perf_counter() - started
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return seconds, float(peak)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lengths", type=float, nargs="+", default=[10.0], help="seconds")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    robot = taskrec.load_robot("talos")
    print(
        f"Talos, both feet fixed, 5 tasks, {len(default_candidates(robot))} candidates, "
        f"{1 / DT:g} Hz, σ = {SIGMA:g} rad; median of {args.repeat} runs\n"
    )
    print(
        f"{'length [s]':>10} {'floor [s]':>10} {'recognition [s]':>16} {'ratio':>7} "
        f"{'× real time':>12} {'peak memory':>12}"
    )
    rows = {}
    for length in args.lengths:
        motion = standard_motion(robot, length)
        floors, times, peaks = [], [], []
        for _ in range(args.repeat):
            floors.append(kinematic_floor(robot, motion))
            seconds, peak = recognition(robot, motion)
            times.append(seconds)
            peaks.append(peak)
        floor, seconds = statistics.median(floors), statistics.median(times)
        rows[length] = (floor, seconds, max(peaks))
        print(
            f"{length:>10g} {floor:>10.3f} {seconds:>16.3f} {seconds / floor:>7.1f} "
            f"{length / seconds:>12.1f} {max(peaks) / 2**20:>9.0f} MiB"
        )
    standard = rows.get(10.0)
    if standard is not None:
        floor, seconds, _ = standard
        print("\nTargets (standard case, 10 s):")
        print(f"  {'PASS' if seconds <= 3 * floor else 'FAIL'}  recognition ≤ 3 × kinematic floor")
        print(f"  {'PASS' if 10.0 / seconds >= 50 else 'FAIL'}  ≥ 50 × faster than real time")
        longest = max(rows)
        if longest > 10.0:
            growth = rows[longest][1] / seconds
            ok = growth <= 1.17 * longest / 10.0  # 600 s ≤ 70 × the 10 s case
            print(
                f"  {'PASS' if ok else 'FAIL'}  cost grows linearly ({longest:g} s costs "
                f"{growth:.1f} × the 10 s case, length ratio {longest / 10:g})"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
