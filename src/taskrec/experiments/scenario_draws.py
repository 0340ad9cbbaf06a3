"""Drawing a random stack (:mod:`taskrec.experiments.scenarios`): which candidates, avoiding
the combinations no motion could tell apart (:func:`exclusion`), which of them hold, and each
task's gain and target offset (:func:`draw_entry`)."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskrecError
from taskrec.experiments.scenario_checks import CONTACTS, LIMIT_MARGIN
from taskrec.robot import Robot, position_limits

#: Gains [1/s], uniform.
GAIN_RANGE = (0.5, 10.0)

#: Size of a position offset [m] per frame alias.
TRANSLATION_RANGE = {
    "right_hand": (0.05, 0.25),
    "left_hand": (0.05, 0.25),
    "right_elbow": (0.03, 0.10),
    "left_elbow": (0.03, 0.10),
    "head": (0.02, 0.05),
    "torso": (0.02, 0.05),
}
#: Rotation angle [rad] of an orientation offset.
ROTATION_RANGE = (0.1, 0.4)
#: Ground-plane [m] and vertical [m] centre-of-mass offsets.
COM_XY_RANGE = (0.01, 0.03)
COM_Z_RANGE = (0.01, 0.03)
#: Change of the hands' relative position [m].
RELATIVE_RANGE = (0.05, 0.20)
#: Change of each posture joint [rad].
POSTURE_RANGE = (0.1, 0.3)
#: Gazed point: distance from the head [m] and angle off its initial optical axis [rad].
GAZE_DISTANCE_RANGE = (1.0, 3.0)
GAZE_ANGLE_RANGE = (0.1, 0.4)

_SINGLE_FRAME_KINDS = frozenset({"position", "orientation", "pose", "gaze"})
_POSITION_KINDS = frozenset({"position", "pose"})
#: Candidates of which any two span the rows of any other two (the neck group of
#: :mod:`taskrec.experiments.scenarios`).
_NECK_GROUP = frozenset({"orientation:torso", "orientation:head", "posture:neck"})


def exclusion(entries: Sequence[dict[str, Any]], contacts: Sequence[str] = CONTACTS) -> str | None:
    """Why a set of task entries is inherently ambiguous (the excluded combinations of
    :mod:`taskrec.experiments.scenarios`), or None when it is not."""
    names = [str(e["name"]) for e in entries]
    if len(set(names)) != len(names):
        return "the same candidate twice"
    for entry in entries:
        if set(entry.get("frames", [])) & set(contacts):
            return f"{entry['name']} acts on a contact"
    for a, b in combinations(entries, 2):
        reason = _pair_exclusion(a, b)
        if reason is not None:
            return reason
    neck = sorted(_NECK_GROUP & set(names))
    if len(neck) > 1:
        return f"{' and '.join(neck)} span the rows of the third of the neck group"
    return None


def _pair_exclusion(a: dict[str, Any], b: dict[str, Any]) -> str | None:
    kinds = {a["kind"], b["kind"]}
    if kinds == {"com"}:
        return "both centre-of-mass candidates"
    if a["kind"] in _SINGLE_FRAME_KINDS and b["kind"] in _SINGLE_FRAME_KINDS:
        if a["frames"] == b["frames"]:
            return f"{a['name']} and {b['name']} are over the same frame"
    for rel, other in ((a, b), (b, a)):
        if rel["kind"] == "relative_position" and other["kind"] in _POSITION_KINDS:
            if other["frames"][0] in rel["frames"]:
                return f"{rel['name']} with {other['name']} spans two positions"
    return None


def draw_candidates(
    pool: Sequence[dict[str, Any]], rng: np.random.Generator, count: int
) -> list[dict[str, Any]]:
    """``count`` candidates of ``pool`` with no excluded combination, in a random priority
    order: each one of a kind drawn uniformly among the kinds still admissible."""
    chosen: list[dict[str, Any]] = []
    for _ in range(count):
        admissible = [c for c in pool if exclusion([*chosen, c]) is None]
        if not admissible:
            break
        kinds = sorted({c["kind"] for c in admissible})
        kind = kinds[int(rng.integers(len(kinds)))]
        of_kind = [c for c in admissible if c["kind"] == kind]
        chosen.append(of_kind[int(rng.integers(len(of_kind)))])
    return [chosen[i] for i in rng.permutation(len(chosen))]


def draw_holds(
    candidates: Sequence[dict[str, Any]], rng: np.random.Generator, probability: float
) -> list[bool]:
    """For each candidate, whether it holds its initial value; a gaze never does, and at least
    one task moves."""
    holds = [c["kind"] != "gaze" and bool(rng.random() < probability) for c in candidates]
    if all(holds):
        holds[int(rng.integers(len(holds)))] = False
    return holds


def draw_entry(
    robot: Robot,
    candidate: dict[str, Any],
    rng: np.random.Generator,
    q0: np.ndarray,
    data0: pin.Data,
    hold: bool,
) -> dict[str, Any]:
    """The stack-file entry of ``candidate`` with a random gain and target offset (the
    draw of :mod:`taskrec.experiments.scenarios`);
    ``data0`` holds the kinematics of ``q0`` (shape ``(nq,)``)."""
    entry: dict[str, Any] = {
        k: candidate[k] for k in ("name", "kind", "frames", "joints", "dims") if k in candidate
    }
    entry["gain"] = float(rng.uniform(*GAIN_RANGE))
    kind = entry["kind"]
    if kind == "gaze":
        entry["point"] = _gaze_point(robot, entry["frames"][0], rng, data0).tolist()
    elif not hold:
        entry["offset"] = _offset(robot, entry, rng, q0)
    return entry


def _offset(robot: Robot, entry: dict[str, Any], rng: np.random.Generator, q0: np.ndarray) -> Any:
    kind = entry["kind"]
    if kind == "position":
        shift = _vector(rng, 3, TRANSLATION_RANGE[entry["frames"][0]])
        return shift[list(entry.get("dims", [0, 1, 2]))].tolist()
    if kind == "orientation":
        return _vector(rng, 3, ROTATION_RANGE).tolist()
    if kind == "pose":
        return {
            "translation": _vector(rng, 3, TRANSLATION_RANGE[entry["frames"][0]]).tolist(),
            "rotation": _vector(rng, 3, ROTATION_RANGE).tolist(),
        }
    if kind == "com":
        com_shift = [*_vector(rng, 2, COM_XY_RANGE), _signed(rng, COM_Z_RANGE)]
        return [float(com_shift[d]) for d in entry.get("dims", [0, 1, 2])]
    if kind == "relative_position":
        return _vector(rng, 3, RELATIVE_RANGE)[list(entry.get("dims", [0, 1, 2]))].tolist()
    if kind == "posture":
        return _posture_offset(robot, entry["joints"], rng, q0).tolist()
    raise TaskrecError(f"no offset for kind '{kind}'")


def _vector(rng: np.random.Generator, size: int, length: tuple[float, float]) -> np.ndarray:
    """A vector of random direction and length uniform in ``length``."""
    direction = rng.standard_normal(size)
    return direction / np.linalg.norm(direction) * rng.uniform(*length)


def _signed(rng: np.random.Generator, size: tuple[float, float]) -> float:
    return float(rng.choice([-1.0, 1.0]) * rng.uniform(*size))


def _posture_offset(
    robot: Robot, joints: Sequence[str], rng: np.random.Generator, q0: np.ndarray
) -> np.ndarray:
    """Per joint, a change [rad] of size uniform in ``POSTURE_RANGE`` with a random sign,
    flipped when the target would come within ``LIMIT_MARGIN`` of a limit."""
    lower, upper = position_limits(robot.model)
    out = []
    for name in joints:
        iq = robot.model.joints[robot.joint_id(name)].idx_q
        step = _signed(rng, POSTURE_RANGE)
        if not lower[iq] + LIMIT_MARGIN <= q0[iq] + step <= upper[iq] - LIMIT_MARGIN:
            step = -step
        out.append(step)
    return np.array(out)


def _gaze_point(robot: Robot, frame: str, rng: np.random.Generator, data0: pin.Data) -> np.ndarray:
    """A world point [m] at a distance in ``GAZE_DISTANCE_RANGE`` from ``frame``, at an angle in
    ``GAZE_ANGLE_RANGE`` off its initial optical axis (+x), in a random direction."""
    placement = data0.oMf[robot.frame_id(frame)]
    angle = rng.uniform(*GAZE_ANGLE_RANGE)
    side = rng.uniform(0.0, 2.0 * np.pi)
    local = np.array([np.cos(angle), np.sin(angle) * np.cos(side), np.sin(angle) * np.sin(side)])
    return placement.act(rng.uniform(*GAZE_DISTANCE_RANGE) * local)
