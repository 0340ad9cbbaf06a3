"""Candidate tasks: the library recognition chooses from.

A candidate is a task without gain or target (:class:`Candidate`: ``kind``, ``frames`` or
``joints``, ``dims``), exactly what a stack-file entry says about what the task acts on
(:mod:`taskrec.tasks.spec`); recognition finds the gain and the target. A candidate file (YAML or
JSON) is a list of such entries; mappings are parsed into :class:`Candidate` once, here
(:func:`check_candidates`), and recognition works on the dataclass. A file is read as
:mod:`taskrec.text_files` says, and every field of every entry is checked for its type (a
``kind`` that is a known name, ``frames`` and ``joints`` lists of names, ``dims`` integers):
a bad one is a one-line :class:`~taskrec.errors.CandidateError` naming the file and the field.

The default library of a humanoid (:func:`default_candidates`): both hands (position,
orientation, pose, TSID's decoupled pose, and the translation rows of their local SE(3) error,
``frame:<hand>[012]``, the error of pink's, mink's and TSID's frame tasks without orientation
cost), the head
(position, its frame rows, orientation, gaze), both feet (position, orientation, pose: a swing
foot is moved and its sole held level), both elbows
(position, frame rows), the torso (position, frame rows, orientation), the centre of mass
(xy and xyz), the hands' and the feet's relative positions, the right hand's position in the
left hand's axes (placo's relative position task), and two posture candidates, the neck joints
and the torso joints.
Candidates on contact frames are dropped by recognition (a contact does not move).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.arguments import require_path
from taskrec.errors import CandidateError, TaskrecError
from taskrec.robot import Robot
from taskrec.tasks.frame import DEFAULT_ROWS as FRAME_ROWS
from taskrec.tasks.spec import MAX_NAME, TASK_KINDS, task_name
from taskrec.text_files import load_data, quoted

_CANDIDATE_KEYS = {"name", "kind", "frames", "joints", "dims"}


@dataclass(frozen=True)
class Candidate:
    """A candidate task: what it acts on, without gain or target.

    Attributes:
        kind: Task kind (a key of :data:`taskrec.tasks.spec.TASK_KINDS`).
        name: Unique readable name (:func:`_candidate_name`: ``kind:frames`` by default).
        frames: Frame aliases or names it acts on (one; two for a relative position; none for
            the CoM and postures).
        joints: Joint names of a posture candidate.
        dims: Axes (0, 1, 2 = x, y, z) of a position-like candidate, None for all three; rows
            of ``log6`` (0–2 linear, 3–5 angular) of a frame candidate, None for 0, 1, 2.
    """

    kind: str
    name: str
    frames: tuple[str, ...] = ()
    joints: tuple[str, ...] = ()
    dims: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or self.kind not in TASK_KINDS:
            known = ", ".join(TASK_KINDS)
            raise CandidateError(
                f"candidate {quoted(self.name)}: unknown kind {quoted(self.kind)} (known: {known})"
            )

    def to_dict(self) -> dict[str, Any]:
        """The candidate as a stack-file style entry: ``name``, ``kind``, and ``frames``,
        ``joints`` and ``dims`` (lists) when it has them."""
        entry: dict[str, Any] = {"name": self.name, "kind": self.kind}
        if self.frames:
            entry["frames"] = list(self.frames)
        if self.joints:
            entry["joints"] = list(self.joints)
        if self.dims is not None:
            entry["dims"] = list(self.dims)
        return entry


#: What the edge accepts as a candidate: the dataclass or its mapping form.
CandidateLike = Candidate | Mapping[str, Any]


def _candidate_name(entry: Mapping[str, Any]) -> str:
    """A readable unique name: ``kind:frames`` plus the axes when ``dims`` is a subset
    (``position:right_hand[xz]``); a frame candidate's name always ends with its rows of
    ``log6`` (``frame:right_hand[012]``)."""
    if entry.get("name"):
        return str(entry["name"])
    name = task_name(entry)
    if entry.get("kind") == "posture":
        return "posture:" + ",".join(map(str, entry.get("joints", [])))
    if entry.get("kind") == "frame":
        rows = entry.get("dims")
        return name + "[" + "".join(map(str, FRAME_ROWS if rows is None else rows)) + "]"
    dims = entry.get("dims")
    if dims is not None and list(dims) != [0, 1, 2]:
        name += "[" + "".join("xyz"[d] for d in dims if d in (0, 1, 2)) + "]"
    return name


def _names(entry: Mapping[str, Any], key: str) -> tuple[str, ...]:
    """The ``frames`` or ``joints`` of an entry (a single frame may be given as a string), each
    a name of at most :data:`~taskrec.tasks.spec.MAX_NAME` printable characters (a line break
    in a name would break the one-line error that names it)."""
    value = entry.get(key)
    if value is None:
        return ()
    if isinstance(value, str) and key == "frames":
        value = [value]
    if isinstance(value, np.ndarray):
        value = value.tolist()
    kind = entry.get("kind")
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise CandidateError(
            f"candidate of kind '{kind}': {key} must be a list of names, not {quoted(value)}"
        )
    for name in value:
        if not isinstance(name, str) or not name or len(name) > MAX_NAME or not name.isprintable():
            raise CandidateError(
                f"candidate of kind '{kind}': {key} must be a list of names, not {quoted(value)}"
            )
    return tuple(value)


def _dims(entry: Mapping[str, Any]) -> tuple[int, ...] | None:
    """The ``dims`` of an entry, or None when absent: indices 0 to 5 (which of them the kind
    allows is checked when the candidate's task is built, :func:`taskrec.tasks.base.check_dims`)."""
    dims = entry.get("dims")
    if dims is None:
        return None
    if isinstance(dims, np.ndarray):
        dims = dims.tolist()
    if (
        isinstance(dims, str | bytes)
        or not isinstance(dims, Sequence)
        or not all(isinstance(d, int | np.integer) and not isinstance(d, bool) for d in dims)
        or not all(0 <= d <= 5 for d in dims)
    ):
        kind = entry.get("kind")
        raise CandidateError(
            f"candidate of kind '{kind}': dims must be a list of axis indices 0, 1, 2 "
            f"(rows 0..5 of log6 for a frame), not {quoted(dims)}"
        )
    return tuple(int(d) for d in dims)


def as_candidate(entry: CandidateLike) -> Candidate:
    """``entry`` as a :class:`Candidate` (a mapping is parsed: known kind and keys, names that
    are strings, integer ``dims``; frames given as one string become a list); the robot is not
    consulted (:func:`check_candidates` does).

    Raises:
        CandidateError: A field of the wrong type or value, naming it.
    """
    if isinstance(entry, Candidate):
        return entry
    if not isinstance(entry, Mapping):
        raise CandidateError(f"a candidate must be a mapping, got {quoted(entry)}")
    kind = entry.get("kind")
    if not isinstance(kind, str) or kind not in TASK_KINDS:
        known = ", ".join(TASK_KINDS)
        raise CandidateError(
            f"candidate {quoted(entry)}: unknown kind {quoted(kind)} (known: {known})"
        )
    extra = set(entry) - _CANDIDATE_KEYS
    if extra:
        keys = ", ".join(sorted(quoted(str(k), 40).strip("'") for k in extra))
        raise CandidateError(
            f"candidate {quoted(task_name(entry))}: unexpected key(s) {keys} (a candidate has "
            "kind, frames or joints, and dims; recognition finds gain and target)"
        )
    name = entry.get("name")
    if name is not None and (not isinstance(name, str) or len(name) > MAX_NAME):
        raise CandidateError(
            f"candidate of kind '{kind}': name must be a string, not {quoted(name)}"
        )
    frames, joints, dims = _names(entry, "frames"), _names(entry, "joints"), _dims(entry)
    parsed: dict[str, Any] = {"kind": kind, "name": name}
    if "frames" in entry:
        parsed["frames"] = list(frames)  # a single frame given as a string is named as a list
    if "joints" in entry:
        parsed["joints"] = list(joints)
    if dims is not None:
        parsed["dims"] = list(dims)
    return Candidate(
        kind=kind, name=_candidate_name(parsed), frames=frames, joints=joints, dims=dims
    )


def check_candidates(robot: Robot, entries: Any) -> list[Candidate]:
    """Validate a candidate list (:class:`Candidate` objects or their mappings) against
    ``robot``.

    Raises :class:`~taskrec.errors.CandidateError` naming the first bad entry (unknown kind or
    key, a field of the wrong type, a gain or target given, duplicated names), or
    :class:`~taskrec.errors.RobotError` for a frame or joint the robot does not have."""
    if not isinstance(entries, list | tuple) or not entries:
        raise CandidateError(
            f"candidates must be a non-empty list of {{kind, frames|joints, dims}}, got "
            f"{quoted(entries)}"
        )
    out: list[Candidate] = []
    seen: set[str] = set()
    for entry in entries:
        candidate = as_candidate(entry)
        for frame in candidate.frames:
            robot.frame_name(frame)  # unknown frames fail here, with the robot's aliases
        for joint in candidate.joints:
            robot.joint_id(joint)
        if candidate.name in seen:
            raise CandidateError(f"candidate {quoted(candidate.name)} is listed twice")
        seen.add(candidate.name)
        out.append(candidate)
    return out


def load_candidates(path: str | Path, robot: Robot) -> list[Candidate]:
    """Read and validate a candidate file: a YAML or JSON (``.json`` suffix) list of candidate
    entries, read as :mod:`taskrec.text_files` says.

    Raises:
        CandidateError: One line starting with the file's name (unreadable, not UTF-8, invalid
            YAML/JSON, or a bad entry, naming its field).
    """
    path = require_path(path, "path")
    content = load_data(path, CandidateError)
    if content is None:
        raise CandidateError(f"{path}: the candidate file is empty")
    try:
        return check_candidates(robot, content)
    except TaskrecError as exc:
        raise CandidateError(f"{path}: {exc}") from None


def default_candidates(robot: Robot) -> list[Candidate]:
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
                {"kind": "pose_decoupled", "frames": [hand]},
                {"kind": "frame", "frames": [hand], "dims": [0, 1, 2]},
            ]
    if "head" in has:
        entries += [
            {"kind": "position", "frames": ["head"]},
            {"kind": "frame", "frames": ["head"], "dims": [0, 1, 2]},
            {"kind": "orientation", "frames": ["head"]},
            {"kind": "gaze", "frames": ["head"]},
        ]
    for name in ("right_foot", "left_foot"):
        if name in has:
            entries += [
                {"kind": "position", "frames": [name]},
                {"kind": "orientation", "frames": [name]},
                {"kind": "pose", "frames": [name]},
            ]
    for name in ("right_elbow", "left_elbow"):
        if name in has:
            entries += [
                {"kind": "position", "frames": [name]},
                {"kind": "frame", "frames": [name], "dims": [0, 1, 2]},
            ]
    if "torso" in has:
        entries += [
            {"kind": "position", "frames": ["torso"]},
            {"kind": "frame", "frames": ["torso"], "dims": [0, 1, 2]},
            {"kind": "orientation", "frames": ["torso"]},
        ]
    entries += [{"kind": "com", "dims": [0, 1]}, {"kind": "com", "dims": [0, 1, 2]}]
    for pair in (("left_hand", "right_hand"), ("left_foot", "right_foot")):
        if set(pair) <= has:
            entries.append({"kind": "relative_position", "frames": list(pair)})
    if {"left_hand", "right_hand"} <= has:
        entries.append({"kind": "relative_position_in_a", "frames": ["left_hand", "right_hand"]})
    for part, joints in (("neck", _neck_joints(robot)), ("torso", _torso_joints(robot))):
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


def _neck_joints(robot: Robot) -> list[str]:
    """The one-dof joints between the torso and the head (empty when the model has none)."""
    if not {"torso", "head"} <= set(robot.aliases):
        return []
    return _one_dof_chain(robot, "torso", "head")


def _torso_joints(robot: Robot) -> list[str]:
    """The one-dof joints between the pelvis and the torso."""
    if not {"torso", "pelvis"} <= set(robot.aliases):
        return []
    return _one_dof_chain(robot, "pelvis", "torso")
