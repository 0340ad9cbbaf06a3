"""Foreign motion files: exact round trips, and the wrong quaternion order caught (issue targets).

Motions with a known quaternion order: the 15 DeepMimic clips (the humanoid's root turning as
the person moves) and G1 standing and swaying, each turned about the vertical by a random
heading (``--split dev``: seed 0, ``test``: seed 1 000 000), written in every foreign format
(:mod:`taskrec.importers`) and read back twice: with the format's own order (round trip: must
be exact), and stating the other order (must be fixed with a note, or refused). Prints per
format the exact round trips, and the wrong orders fixed, refused and missed, with the
headings of the missed ones (a root that does not turn, within about a degree of facing along
x, is the same standing robot facing either way, :mod:`taskrec.importers.checks`).

``python benchmarks/importers.py [--split dev|test] [--count N]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
from calibration import wilson

from taskrec.errors import MotionError
from taskrec.importers.load import export_motion, import_motion
from taskrec.importers.qpos import other_order
from taskrec.mocap.deepmimic import available_clips, load_clip
from taskrec.mocap.humanoid import load_humanoid
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.robots import load_robot

FORMATS = (("mujoco", ".npz"), ("mujoco", ".csv"), ("retargeted-csv", ".csv"))
SEEDS = {"dev": 0, "test": 1_000_000}


def turned(robot: Robot, motion: Motion, heading: float) -> Motion:
    """``motion`` turned about the world's vertical through the origin by ``heading`` [rad]."""
    turn = pin.rpy.rpyToMatrix(0.0, 0.0, heading)
    q = motion.q.copy()
    q[:, :3] = motion.q[:, :3] @ turn.T
    for k, row in enumerate(motion.q):
        rotation = turn @ pin.Quaternion(row[6], row[3], row[4], row[5]).matrix()
        q[k, 3:7] = pin.Quaternion(rotation).coeffs()
    t = np.arange(len(q)) / round(1.0 / motion.dt, 6)
    return Motion(t, q, robot.name, robot.joint_names)


def g1_sway(robot: Robot, rng: np.random.Generator) -> Motion:
    """G1 in its reference posture, every joint swaying by up to 0.1 rad within its limits."""
    t = np.arange(90) / 30.0
    q = np.tile(robot.posture(), (len(t), 1))
    amplitude = rng.uniform(-0.1, 0.1, robot.nq - 7)
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    q[:, 7:] = np.clip(q[:, 7:] + np.outer(np.sin(2.0 * t), amplitude), lo, hi)
    return Motion(t, q, robot.name, robot.joint_names)


def motions(split: str, count: int) -> list[tuple[Robot, Motion, float]]:
    """The benchmark's motions with their headings [rad]."""
    rng = np.random.default_rng(SEEDS[split])
    humanoid, g1 = load_humanoid(), load_robot("g1")
    out = []
    for name in available_clips():
        heading = float(rng.uniform(-np.pi, np.pi))
        out.append((humanoid, turned(humanoid, load_clip(name), heading), heading))
    for _ in range(count):
        heading = float(rng.uniform(-np.pi, np.pi))
        out.append((g1, turned(g1, g1_sway(g1, rng), heading), heading))
    return out


def score(robot: Robot, motion: Motion, kind: str, suffix: str, folder: Path) -> tuple[bool, str]:
    """Whether the round trip is exact, and what reading in the wrong order did."""
    path = export_motion(motion, folder / f"m{suffix}", robot, format=kind, overwrite=True)
    read = import_motion(path, robot, format=kind)
    exact = np.array_equal(read.motion.q, motion.q) and np.array_equal(read.motion.t, motion.t)
    wrong = other_order(read.quaternion or "wxyz")
    try:
        again = import_motion(path, robot, format=kind, quaternion=wrong)
    except MotionError:
        return exact, "refused"
    return exact, "fixed" if again.quaternion != wrong else "missed"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=tuple(SEEDS), default="dev")
    parser.add_argument("--count", type=int, default=25, help="G1 motions (default 25)")
    args = parser.parse_args()
    drawn = motions(args.split, args.count)
    print(f"{len(drawn)} motions ({args.split}), each in {len(FORMATS)} formats\n")
    print(f"{'format':<22} {'exact':>7} {'fixed':>6} {'refused':>8} {'missed':>7}  missed headings")
    caught_all, total = 0, 0
    with tempfile.TemporaryDirectory() as tmp:
        for kind, suffix in FORMATS:
            tally = {"fixed": 0, "refused": 0, "missed": 0}
            exact, missed = 0, []
            for robot, motion, heading in drawn:
                same, outcome = score(robot, motion, kind, suffix, Path(tmp))
                exact += same
                tally[outcome] += 1
                if outcome == "missed":
                    missed.append(f"{heading:+.2f}")
            caught_all += tally["fixed"] + tally["refused"]
            total += len(drawn)
            print(
                f"{kind + ' ' + suffix:<22} {exact:>3}/{len(drawn):<3} {tally['fixed']:>6} "
                f"{tally['refused']:>8} {tally['missed']:>7}  {' '.join(missed)}"
            )
    low, high = wilson(caught_all, total)
    print(
        f"\nwrong order fixed or refused: {caught_all}/{total} = {caught_all / total:.3f} "
        f"[95% CI {low:.3f}, {high:.3f}] (target 1.0: {'PASS' if caught_all == total else 'FAIL'})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
