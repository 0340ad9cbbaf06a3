"""Segmentation of real captured motion: stack sizes, targets out of reach, replay (issue targets).

The DeepMimic clips that the ``pybullet`` package ships are human motion capture retargeted
to DeepMimic's humanoid (:mod:`taskrec.mocap.deepmimic`): real motion no controller of
taskrec made, with stepping, skating and jumping feet. Each clip is segmented as a user would
(``taskrec.segment``: contacts detected among the feet, default candidates and settings), and
the segmentation is replayed (``taskrec.sequence.segment_replay``). Prints per clip:

* the segments and their verdicts (explained / partial / unexplained);
* the tasks per segment (the stack the result reports, holds included, contacts not);
* the targets of frames' 3-D positions and poses farther from their chain's root than the
  chain is long (the distance from the root joint at the segment's last sample,
  :func:`taskrec.recognition.plausibility.chain_length`), and how many of them the result
  does not warn about;
* the replay's joint RMS against the "never moving" baseline (holding the first
  configuration), and the time segmentation took (one core).

Targets (issues 16 and 17): median tasks per segment ≤ 6, no target out of reach (issue 17),
none without a warning (issue 16), and the replay beating the never-moving baseline.

``--split dev`` (walk, dance_a, jump, kick, and punch, which the tests use) was looked at;
``--split test`` (the other ten clips) is only reported.
``python benchmarks/captures.py [--split dev|test]``
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.experiments.foot_contacts import DEV_CLIPS
from taskrec.mocap.deepmimic import available_clips, load_clip
from taskrec.mocap.humanoid import load_humanoid
from taskrec.motion import Motion
from taskrec.recognition.plausibility import chain_length
from taskrec.recognition.result import POSE_KINDS, RecognitionResult
from taskrec.robot import Robot
from taskrec.sequence.segment_replay import replay_segmentation, segment_bounds
from taskrec.sequence.segmentation import segment

DEV = (*DEV_CLIPS, "humanoid3d_punch")


@dataclass
class ClipScore:
    """What one clip's segmentation gave (module doc)."""

    name: str
    samples: int
    seconds: float
    verdicts: list[str]
    tasks: list[int]
    out_of_reach: int
    unwarned: int
    replay_rms: float
    still_rms: float


def out_of_reach(robot: Robot, result: RecognitionResult, q_end: np.ndarray) -> tuple[int, int]:
    """Position targets of ``result`` beyond their frame's reach from the root joint at
    ``q_end``, and those of them no ``out_of_reach`` warning names."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q_end)
    root = np.asarray(data.oMi[1].translation)
    warned = {w.task for w in result.warnings if w.kind == "out_of_reach"}
    far = []
    for task in result.tasks:
        if not task.moving or task.target is None or not task.frames:
            continue
        if task.kind == "position" and len(task.dims) == 3:
            point = np.asarray(task.target, dtype=float)
        elif task.kind in POSE_KINDS:
            point = np.asarray(task.target["translation"], dtype=float)
        else:
            continue
        if np.linalg.norm(point - root) > chain_length(robot, task.frames[0]):
            far.append(task.name)
    return len(far), sum(name not in warned for name in far)


def score_clip(robot: Robot, name: str) -> ClipScore:
    """Segment and replay one clip (module doc)."""
    motion: Motion = load_clip(name)
    start = time.perf_counter()
    result = segment(robot, motion)
    seconds = time.perf_counter() - start
    replay = replay_segmentation(robot, result, motion)
    bounds = segment_bounds(result, motion)
    far = unwarned = 0
    for (_, last), seg in zip(bounds, result.segments, strict=True):
        n_far, n_unwarned = out_of_reach(robot, seg.result, motion.q[last])
        far, unwarned = far + n_far, unwarned + n_unwarned
    return ClipScore(
        name.removeprefix("humanoid3d_"),
        len(motion),
        seconds,
        [seg.result.verdict.state for seg in result.segments],
        [len(seg.result.tasks) for seg in result.segments],
        far,
        unwarned,
        replay.joint_rms,
        replay.still_rms,
    )


def report(scores: list[ClipScore]) -> None:
    """The per-clip table, the pooled figures and the targets."""
    print(
        f"{'clip':16} {'samples':>7} {'time [s]':>8} {'segments':>8}  verdicts (e/p/u)  "
        f"tasks per segment  far (unwarned)  replay / still RMS [rad]"
    )
    for s in scores:
        counts = "/".join(str(s.verdicts.count(v)) for v in ("explained", "partial", "unexplained"))
        print(
            f"{s.name:16} {s.samples:7d} {s.seconds:8.1f} {len(s.verdicts):8d}  {counts:16}  "
            f"{s.tasks!s:17}  {s.out_of_reach:3d} ({s.unwarned})        "
            f"{s.replay_rms:.3f} / {s.still_rms:.3f}"
        )
    tasks = np.array([n for s in scores for n in s.tasks])
    beaten = sum(s.replay_rms < s.still_rms for s in scores)
    unwarned = sum(s.unwarned for s in scores)
    print(
        f"tasks per segment over {tasks.size} segments: median {np.median(tasks):g}, "
        f"90th percentile {np.percentile(tasks, 90):g}, worst {tasks.max()}"
    )
    print(f"  {'PASS' if np.median(tasks) <= 6 else 'FAIL'}  median tasks per segment ≤ 6")
    far = sum(s.out_of_reach for s in scores)
    print(f"  {'PASS' if far == 0 else 'FAIL'}  no target out of reach ({far} reported)")
    print(
        f"  {'PASS' if unwarned == 0 else 'FAIL'}  no target out of reach without a warning "
        f"({far} out of reach, {unwarned} unwarned)"
    )
    print(
        f"  {'PASS' if beaten == len(scores) else 'FAIL'}  replay beats the never-moving "
        f"baseline ({beaten} of {len(scores)} clips)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=("dev", "test"), default="dev")
    args = parser.parse_args()
    names = DEV if args.split == "dev" else [n for n in available_clips() if n not in DEV]
    robot = load_humanoid()
    print(f"DeepMimic clips segmented, {args.split} split")
    report([score_clip(robot, name) for name in names])


if __name__ == "__main__":
    main()
