"""True ties: constructed look-alike pairs reported as alternatives (issue target printed).

Each motion is made so that two candidates of the library explain it exactly alike, whatever
the noise: no evidence in the motion can tell them apart, so the result must name one and
list the other as its alternative (``alternatives`` of the one entry), never decide by the
library's order. Two families of pairs, drawn at random (Talos, both feet fixed, 200 Hz, 2 s,
encoder noise σ ∈ {0, 1e-4, 1e-3} rad):

* **posture**: one arm joint driven to an offset of 0.2–0.5 rad at a gain of 1–4 /s; the pair
  is the posture of that joint and the posture of that joint with another joint that nothing
  moves (a neck joint or a joint of the other arm), whose fitted target is where it stays;
* **frame**: a hand driven to an offset of 5–15 cm at a gain of 1–4 /s while a task above
  holds its orientation; the pair is the hand's world position and its translation in its own
  axes (``frame`` with dims 0–2, the error of pink's, mink's and TSID's frame tasks), which
  differ by the hand's fixed rotation only.

The library holds the pair and the positions of both hands (and, for the frame family, the
hand's orientation, whose hold is found too). A case counts when the entry that explains the
driven task names either of the pair and lists the other as its alternative.

``--split dev`` (seed 0) was looked at; ``--split test`` (seed 1 000 000) is only reported.
``python benchmarks/ties.py [--split dev|test] [--count N]``
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

import numpy as np
from calibration import wilson

import taskrec
from taskrec.control.stackfile import scenario_from_dict
from taskrec.robot import Robot

SEEDS = {"dev": 0, "test": 1_000_000}
SIGMAS = (0.0, 1e-4, 1e-3)
DRIVEN = [f"arm_{side}_{k}_joint" for side in ("right", "left") for k in (1, 2, 3, 4)]
NECK = ["head_1_joint", "head_2_joint"]


@dataclass(frozen=True)
class Pair:
    """One constructed motion: its stack file and the two candidates that explain it alike."""

    family: str
    stack: dict[str, Any]
    candidates: list[dict[str, Any]]
    names: tuple[str, str]


def _base(seed: int, sigma: float, tasks: list[dict[str, Any]]) -> dict[str, Any]:
    """A stack file of Talos, both feet fixed, 2 s at 200 Hz, with encoder noise ``sigma``."""
    stack: dict[str, Any] = {
        "robot": "talos",
        "dt": 0.005,
        "duration": 2.0,
        "contacts": ["left_foot", "right_foot"],
        "tasks": tasks,
    }
    if sigma > 0:
        stack["noise"] = {"joints": sigma, "seed": seed}
    return stack


def _hands() -> list[dict[str, Any]]:
    return [{"kind": "position", "frames": [hand]} for hand in ("right_hand", "left_hand")]


def _offset_within(robot: Robot, joint: str, rng: np.random.Generator) -> float:
    """An offset of 0.2–0.5 rad from the reference posture that keeps ``joint`` 0.05 rad
    inside its limits (the other sign when this one does not fit)."""
    index = robot.model.joints[robot.model.getJointId(joint)].idx_q
    q0 = robot.posture()[index]
    low = robot.model.lowerPositionLimit[index] + 0.05
    high = robot.model.upperPositionLimit[index] - 0.05
    offset = rng.uniform(0.2, 0.5) * rng.choice([-1.0, 1.0])
    if not low <= q0 + offset <= high:
        offset = -offset
    return float(np.clip(q0 + offset, low, high) - q0)


def posture_pair(robot: Robot, rng: np.random.Generator, seed: int, sigma: float) -> Pair:
    """An arm joint driven alone; the pair: its posture, and with a joint nothing moves."""
    joint = str(rng.choice(DRIVEN))
    side = "left" if "right" in joint else "right"
    still = str(rng.choice(NECK + [f"arm_{side}_{k}_joint" for k in (1, 2, 3, 4)]))
    task = {
        "kind": "posture",
        "joints": [joint],
        "gain": float(rng.uniform(1.0, 4.0)),
        "offset": [_offset_within(robot, joint, rng)],
    }
    alone, both = "posture:driven", "posture:driven_and_still"
    candidates = [
        {"name": alone, "kind": "posture", "joints": [joint]},
        {"name": both, "kind": "posture", "joints": [joint, still]},
        *_hands(),
    ]
    return Pair("posture", _base(seed, sigma, [task]), candidates, (alone, both))


def frame_pair(rng: np.random.Generator, seed: int, sigma: float) -> Pair:
    """A hand driven with its orientation held; the pair: its world position and its
    translation in its own axes."""
    hand = str(rng.choice(["right_hand", "left_hand"]))
    direction = rng.normal(size=3)
    offset = direction / np.linalg.norm(direction) * rng.uniform(0.05, 0.15)
    tasks = [
        {"kind": "orientation", "frames": [hand], "gain": 1.0},
        {
            "kind": "position",
            "frames": [hand],
            "gain": float(rng.uniform(1.0, 4.0)),
            "offset": [float(x) for x in offset],
        },
    ]
    world, local = f"position:{hand}", f"frame:{hand}[012]"
    candidates = [
        {"name": world, "kind": "position", "frames": [hand]},
        {"name": local, "kind": "frame", "frames": [hand], "dims": [0, 1, 2]},
        {"kind": "orientation", "frames": [hand]},
        *[c for c in _hands() if c["frames"] != [hand]],
    ]
    return Pair("frame", _base(seed, sigma, tasks), candidates, (world, local))


def pairs(robot: Robot, split: str, count: int) -> list[Pair]:
    """``count`` draws of each family at each noise level (the draws are the same across
    noise levels; only the noise differs)."""
    rng = np.random.default_rng(SEEDS[split])
    draws = []
    for k in range(count):
        state = rng.bit_generator.state
        for sigma in SIGMAS:
            rng.bit_generator.state = state
            seed = SEEDS[split] + k
            draws += [posture_pair(robot, rng, seed, sigma), frame_pair(rng, seed, sigma)]
    return draws


def outcome(robot: Robot, pair: Pair) -> str:
    """``alternatives`` when one entry names one of the pair with the other beside it;
    otherwise ``one`` (either alone), or ``missed`` (neither found)."""
    motion = scenario_from_dict(pair.stack).simulate()
    result = taskrec.recognize(robot, motion, candidates=pair.candidates)
    for task in result.tasks:
        if task.name in pair.names:
            other = pair.names[1 - pair.names.index(task.name)]
            return "alternatives" if other in task.alternatives else "one"
    return "missed"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=sorted(SEEDS), default="dev")
    parser.add_argument("--count", type=int, default=None, help="draws per family (20 / 50)")
    args = parser.parse_args()
    count = args.count or (20 if args.split == "dev" else 50)
    robot = taskrec.load_robot("talos")
    tally: dict[tuple[str, float], list[str]] = {}
    for pair in pairs(robot, args.split, count):
        sigma = pair.stack.get("noise", {}).get("joints", 0.0)
        tally.setdefault((pair.family, sigma), []).append(outcome(robot, pair))
    print(f"true ties, {args.split} split, {count} draws per family and noise level")
    header = f"{'family':8} {'σ [rad]':>8} {'alternatives':>13} {'one':>4} {'missed':>6}"
    print(f"{header}  share [95 % CI]")
    for sigma in SIGMAS:
        for family in ("posture", "frame"):
            found = tally[(family, sigma)]
            _row(family, sigma, found)
        _row("both", sigma, tally[("posture", sigma)] + tally[("frame", sigma)])
    worst = min(_share(tally[(f, s)]) for f in ("posture", "frame") for s in SIGMAS)
    print(
        f"  {'PASS' if worst >= 0.95 else 'FAIL'}  ties reported as alternatives ≥ 95 % "
        f"(worst family and noise level: {worst:.3f})"
    )


def _share(found: list[str]) -> float:
    return found.count("alternatives") / len(found)


def _row(family: str, sigma: float, found: list[str]) -> None:
    hits = found.count("alternatives")
    low, high = wilson(hits, len(found))
    print(
        f"{family:8} {sigma:8.0e} {hits:13d} {found.count('one'):4d} {found.count('missed'):6d}"
        f"  {hits / len(found):.3f} [{low:.3f}, {high:.3f}]"
    )


if __name__ == "__main__":
    main()
