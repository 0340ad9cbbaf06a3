"""Candidate tasks: the library recognition chooses from.

A candidate is a task without gain or target: ``{kind, frames | joints, dims}``, exactly the keys a
stack-file entry uses for what the task acts on (:mod:`taskrec.tasks.spec`); recognition finds the
gain and the target. A candidate file (YAML or JSON) is a list of such entries.

The default library of a humanoid (:func:`default_candidates`): both hands (position,
orientation, pose), the head (position, orientation, gaze), both feet (position, pose), both elbows
(position), the torso (position, orientation), the centre of mass (xy and xyz), the hands'
and the feet's relative positions, and two posture candidates, the neck joints and the torso joints.
Candidates on contact frames are dropped by recognition (a contact does not move).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

from taskrec.errors import TaskrecError, TaskSpecError
from taskrec.robot import Robot
from taskrec.tasks.spec import TASK_KINDS, task_name

_CANDIDATE_KEYS = {"name", "kind", "frames", "joints", "dims"}


def candidate_name(entry: dict[str, Any]) -> str:
    """A readable unique name: ``kind:frames`` plus the axes when ``dims`` is a subset."""
    if entry.get("name"):
        return str(entry["name"])
    name = task_name(entry)
    if entry.get("kind") == "posture":
        return "posture:" + ",".join(map(str, entry.get("joints", [])))
    dims = entry.get("dims")
    if dims is not None and list(dims) != [0, 1, 2]:
        name += "[" + "".join("xyz"[d] for d in dims if d in (0, 1, 2)) + "]"
    return name


def check_candidates(robot: Robot, entries: Any) -> list[dict[str, Any]]:
    """Validate a candidate list against ``robot``; return normalized copies with a ``name``.

    Raises :class:`TaskSpecError` naming the first bad entry (unknown kind, key, frame or joint,
    a gain or target given, duplicated names)."""
    if not isinstance(entries, list) or not entries:
        raise TaskSpecError("candidates must be a non-empty list of {kind, frames|joints, dims}")
    out: list[dict[str, Any]] = []
    seen: set[str] = set()
    for entry in entries:
        if not isinstance(entry, dict):
            raise TaskSpecError(f"a candidate must be a mapping, got {entry!r}")
        kind = entry.get("kind")
        if kind not in TASK_KINDS:
            known = ", ".join(TASK_KINDS)
            raise TaskSpecError(f"candidate {entry!r}: unknown kind {kind!r} (known: {known})")
        extra = set(entry) - _CANDIDATE_KEYS
        if extra:
            keys = ", ".join(sorted(map(str, extra)))
            raise TaskSpecError(
                f"candidate '{task_name(entry)}': unexpected key(s) {keys} (a candidate has "
                "kind, frames or joints, and dims; recognition finds gain and target)"
            )
        clean = dict(entry)
        if isinstance(clean.get("frames"), str):
            clean["frames"] = [clean["frames"]]
        for frame in clean.get("frames", []):
            robot.frame_name(frame)  # unknown frames fail here, with the robot's aliases
        for joint in clean.get("joints", []):
            robot.joint_id(joint)
        clean["name"] = candidate_name(entry)
        if clean["name"] in seen:
            raise TaskSpecError(f"candidate '{clean['name']}' is listed twice")
        seen.add(clean["name"])
        out.append(clean)
    return out


def load_candidates(path: str | Path, robot: Robot) -> list[dict[str, Any]]:
    """Read and validate a candidate file (YAML or JSON list)."""
    path = Path(path)
    text = path.read_text(encoding="utf-8-sig")
    if not text.strip():
        raise TaskrecError(f"{path}: the candidate file is empty")
    try:
        content = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        first = str(exc).strip().splitlines()[0]
        raise TaskrecError(f"{path}: not a valid candidate file ({first})") from None
    try:
        return check_candidates(robot, content)
    except TaskrecError as exc:
        raise TaskSpecError(f"{path}: {exc}") from None


def default_candidates(robot: Robot) -> list[dict[str, Any]]:
    """The default candidate library of a humanoid (see the module doc), for the frames and
    joints ``robot`` has."""
    entries: list[dict[str, Any]] = []
    has = set(robot.aliases)
    for hand in ("right_hand", "left_hand"):
        if hand in has:
            entries += [
                {"kind": "position", "frames": [hand]},
                {"kind": "orientation", "frames": [hand]},
                {"kind": "pose", "frames": [hand]},
            ]
    if "head" in has:
        entries += [
            {"kind": "position", "frames": ["head"]},
            {"kind": "orientation", "frames": ["head"]},
            {"kind": "gaze", "frames": ["head"]},
        ]
    for name in ("right_foot", "left_foot"):
        if name in has:
            entries += [
                {"kind": "position", "frames": [name]},
                {"kind": "pose", "frames": [name]},
            ]
    for name in ("right_elbow", "left_elbow"):
        if name in has:
            entries.append({"kind": "position", "frames": [name]})
    if "torso" in has:
        entries += [
            {"kind": "position", "frames": ["torso"]},
            {"kind": "orientation", "frames": ["torso"]},
        ]
    entries += [{"kind": "com", "dims": [0, 1]}, {"kind": "com", "dims": [0, 1, 2]}]
    for pair in (("left_hand", "right_hand"), ("left_foot", "right_foot")):
        if set(pair) <= has:
            entries.append({"kind": "relative_position", "frames": list(pair)})
    for part, joints in (("neck", neck_joints(robot)), ("torso", torso_joints(robot))):
        if joints:
            entries.append({"name": f"posture:{part}", "kind": "posture", "joints": joints})
    return check_candidates(robot, entries)


def _one_dof_chain(robot: Robot, frame_from: str | None, frame_to: str) -> list[str]:
    """One-dof joints on the path from ``frame_from``'s joint (excluded; the root when None) to
    ``frame_to``'s joint (included), root first."""
    model = robot.model
    stop = model.frames[robot.frame_id(frame_from)].parentJoint if frame_from else 0
    jid = model.frames[robot.frame_id(frame_to)].parentJoint
    chain: list[str] = []
    while jid > 0 and jid != stop:
        if model.joints[jid].nv == 1:
            chain.append(model.names[jid])
        jid = model.parents[jid]
    return list(reversed(chain)) if jid == stop else []


def neck_joints(robot: Robot) -> list[str]:
    """The one-dof joints between the torso and the head (empty when the model has none)."""
    if not {"torso", "head"} <= set(robot.aliases):
        return []
    return _one_dof_chain(robot, "torso", "head")


def torso_joints(robot: Robot) -> list[str]:
    """The one-dof joints between the pelvis and the torso."""
    if not {"torso", "pelvis"} <= set(robot.aliases):
        return []
    return _one_dof_chain(robot, "pelvis", "torso")
