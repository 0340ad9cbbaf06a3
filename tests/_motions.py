"""Short generated motions for the batch, report and viewer tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from taskrec.control.simulate import simulate
from taskrec.experiments.scenarios import build_stack
from taskrec.motion import save_motion
from taskrec.robot import Robot


def generate_motions(robot: Robot, folder: Path, count: int, duration: float = 1.5) -> list[Path]:
    """``count`` short Talos reaches (right hand + gaze, 10 ms steps), each with its own target."""
    folder.mkdir(parents=True, exist_ok=True)
    q0 = robot.posture("half_sitting")
    paths = []
    for i in range(count):
        rng = np.random.default_rng(i)
        entries = [
            {
                "name": "position:right_hand",
                "kind": "position",
                "frames": ["right_hand"],
                "gain": float(rng.uniform(2, 6)),
                "offset": rng.uniform(-0.1, 0.1, 3).tolist(),
            },
            {
                "name": "gaze:head",
                "kind": "gaze",
                "frames": ["head"],
                "gain": 2.0,
                "point": [2.0, float(rng.uniform(-0.5, 0.5)), 1.0],
            },
        ]
        motion = simulate(robot, q0, build_stack(robot, entries, q0, 0.01), 0.01, duration)
        paths.append(save_motion(motion, folder / f"m{i:02d}.npz", robot=robot))
    return paths
