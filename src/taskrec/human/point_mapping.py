"""Which points of a capture are the hands, the head, the feet and the pelvis.

A *role* (:data:`ROLES`) is a body part the human pipeline uses; a mapping gives each role the
name of one capture point, or a list of names whose average is the role's point (a wrist between
its two markers, the pelvis at the centre of the four iliac-spine markers). ``pelvis_left`` and
``pelvis_right`` are two points across the pelvis, left and right: they give its heading (yaw).
The shoulders are needed by ``taskrec imitate`` only.

A mapping file is YAML (read safely, :mod:`taskrec.text_files`: no aliases, no duplicate keys)::

    right_hand: [RWRA, RWRB]     # averaged
    left_hand: [LWRA, LWRB]
    head: [LFHD, RFHD, LBHD, RBHD]
    pelvis: [LASI, RASI, LPSI, RPSI]
    pelvis_left: [LASI, LPSI]
    pelvis_right: [RASI, RPSI]
    right_foot: RTOE
    left_foot: null              # left out
    units: mm                    # BVH, CSV and npz files only (default: cm for BVH, m otherwise)
    up: z                        # the file's up axis (default: y for BVH, z otherwise)
    max_gap: 0.1                 # longest gap of a point filled by interpolation [s]

A role the file does not name keeps its built-in default (:data:`DEFAULT_POINTS`: the first of
its alternatives whose every point the capture has), which covers Plug-in Gait marker names,
SMPL joint lists and the usual BVH joint names (CMU, LAFAN, Mixamo); a BVH or Maya namespace
(``mixamorig:LeftHand``) and the case are ignored when a name is matched.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from taskrec.errors import MotionError
from taskrec.text_files import load_yaml, quoted

#: The body parts a mapping may name.
ROLES = (
    "right_hand",
    "left_hand",
    "head",
    "right_foot",
    "left_foot",
    "pelvis",
    "pelvis_left",
    "pelvis_right",
    "right_shoulder",
    "left_shoulder",
)
#: The other fields of a mapping file.
OPTIONS = ("units", "up", "max_gap")
#: Longest gap [s] of a point filled by interpolation unless the mapping says otherwise.
MAX_GAP = 0.1
#: Largest ``max_gap`` a mapping file may give [s] (about 115 days: no capture is longer).
MAX_TIME = 1e7

#: Role -> alternatives, each a list of points averaged: Plug-in Gait markers, then SMPL joints,
#: then BVH joints (CMU, LAFAN and Mixamo names; CMU's ASF names last).
DEFAULT_POINTS: dict[str, tuple[tuple[str, ...], ...]] = {
    "right_hand": (("RWRA", "RWRB"), ("RWRA",), ("RWRB",), ("right_wrist",), ("RightHand",),
                   ("rwrist",), ("right_hand",)),
    "left_hand": (("LWRA", "LWRB"), ("LWRA",), ("LWRB",), ("left_wrist",), ("LeftHand",),
                  ("lwrist",), ("left_hand",)),
    "head": (("LFHD", "RFHD", "LBHD", "RBHD"), ("LFHD", "RFHD"), ("head",)),
    "right_foot": (("RTOE", "RHEE"), ("RTOE",), ("RHEE",), ("RANK",), ("right_ankle",),
                   ("RightFoot",), ("rfoot",)),
    "left_foot": (("LTOE", "LHEE"), ("LTOE",), ("LHEE",), ("LANK",), ("left_ankle",),
                  ("LeftFoot",), ("lfoot",)),
    "pelvis": (("LASI", "RASI", "LPSI", "RPSI"), ("LASI", "RASI", "SACR"), ("LASI", "RASI"),
               ("pelvis",), ("Hips",), ("hip",), ("root",)),
    "pelvis_left": (("LASI", "LPSI"), ("LASI",), ("left_hip",), ("LeftUpLeg",), ("lfemur",)),
    "pelvis_right": (("RASI", "RPSI"), ("RASI",), ("right_hip",), ("RightUpLeg",), ("rfemur",)),
    "right_shoulder": (("RSHO",), ("right_shoulder",), ("RightArm",), ("rhumerus",)),
    "left_shoulder": (("LSHO",), ("left_shoulder",), ("LeftArm",), ("lhumerus",)),
}  # fmt: skip


@dataclass(frozen=True)
class PointMapping:
    """A capture's roles and reading options (see the module doc).

    Attributes:
        roles: Role -> the points averaged into it, or None for a role left out; a role absent
            here keeps its default.
        units: Length unit of the file (BVH, CSV, npz), None for the format's default.
        up: The file's up axis, ``"y"`` or ``"z"``, None for the format's default.
        max_gap: Longest run of missing samples of a point filled by interpolation [s].
        source: Where the mapping comes from (the file, or ``"built-in"``), for messages.
    """

    roles: dict[str, tuple[str, ...] | None] = field(default_factory=dict)
    units: str | None = None
    up: str | None = None
    max_gap: float = MAX_GAP
    source: str = "built-in"


def _points(value: Any, where: str, role: str) -> tuple[str, ...] | None:
    """A role's value in a mapping file: a name, a non-empty list of names, or null."""
    if value is None:
        return None
    names = [value] if isinstance(value, str) else value
    if (
        not isinstance(names, list)
        or not names
        or not all(isinstance(n, str) and n.strip() for n in names)
    ):
        raise MotionError(
            f"{where}: field '{role}' must be a point name or a list of names, "
            f"got {quoted(value, 60)}"
        )
    return tuple(n.strip() for n in names)


def _options(content: dict[str, Any], where: str) -> dict[str, Any]:
    """The ``units``, ``up`` and ``max_gap`` of a mapping file, checked."""
    out: dict[str, Any] = {}
    for key in ("units", "up"):
        if content.get(key) is not None:
            if not isinstance(content[key], str):
                raise MotionError(f"{where}: field '{key}' must be a string")
            out[key] = content[key]
    if content.get("up") is not None and content["up"].strip().lower() not in ("y", "z"):
        got = quoted(content["up"], 20)
        raise MotionError(f"{where}: field 'up' must be 'y' or 'z', got {got}")
    if content.get("max_gap") is not None:
        gap = content["max_gap"]
        if isinstance(gap, bool) or not isinstance(gap, int | float) or not 0 <= gap <= MAX_TIME:
            raise MotionError(
                f"{where}: field 'max_gap' must be a time >= 0 [s] (at most {MAX_TIME:g})"
            )
        out["max_gap"] = float(gap)
    return out


def load_point_mapping(path: str | Path) -> PointMapping:
    """Read a mapping file (YAML, the module doc's fields, read as :mod:`taskrec.text_files`
    says); any other content is refused with a one-line :class:`~taskrec.errors.MotionError`
    naming the file and the field."""
    path = Path(path)
    where = f"mapping file {path}"
    if not path.exists():
        raise MotionError(f"{where} not found")
    try:
        content = load_yaml(path, MotionError)
    except MotionError as exc:
        raise MotionError(f"cannot read {where}: {str(exc).removeprefix(f'{path}: ')}") from None
    if not isinstance(content, dict):
        kind = "empty" if content is None else type(content).__name__
        raise MotionError(f"{where}: must be a mapping of role: point(s), got {kind}")
    for key in content:
        if key not in ROLES and key not in OPTIONS:
            raise MotionError(
                f"{where}: unknown field {quoted(str(key), 40)} (known: "
                f"{', '.join(ROLES + OPTIONS)})"
            )
    roles = {key: _points(value, where, key) for key, value in content.items() if key in ROLES}
    return PointMapping(roles, source=str(path), **_options(content, where))


def normalized(name: str) -> str:
    """A point name as defaults are matched: without a namespace (the text up to the last ``:``
    or ``|``), lower case."""
    return name.replace("|", ":").rpartition(":")[2].strip().lower()


def _find(name: str, names: list[str]) -> str | None:
    """The capture point called ``name``: the exact name, else the only one that matches it
    :func:`normalized`."""
    if name in names:
        return name
    matches = [n for n in names if normalized(n) == normalized(name)]
    return matches[0] if len(matches) == 1 else None


def _have(names: list[str]) -> str:
    """The first capture points, for messages."""
    return ", ".join(names[:10]) + (" ..." if len(names) > 10 else "")


def resolve_mapping(
    mapping: PointMapping, names: list[str], capture: str
) -> dict[str, tuple[str, ...]]:
    """Role -> the capture's points averaged into it, for the roles found: the mapping's own
    (each of its points must be in the capture: :class:`~taskrec.errors.MotionError` naming the
    file, the field and the point) and the defaults of the others. At least one hand is
    needed."""
    found: dict[str, tuple[str, ...]] = {}
    for role in ROLES:
        if role in mapping.roles:
            given = mapping.roles[role]
            if given is None:
                continue
            points = [_find(n, names) for n in given]
            for name, point in zip(given, points, strict=True):
                if point is None:
                    raise MotionError(
                        f"mapping {mapping.source}: field '{role}': point {name[:40]!r} is not "
                        f"in {capture} (have: {_have(names)})"
                    )
            found[role] = tuple(p for p in points if p is not None)
            continue
        for alternative in DEFAULT_POINTS[role]:
            points = [_find(n, names) for n in alternative]
            if all(p is not None for p in points):
                found[role] = tuple(p for p in points if p is not None)
                break
    if "right_hand" not in found and "left_hand" not in found:
        raise MotionError(
            f"{capture}: no hand among its points ({_have(names)}); name right_hand or left_hand "
            "in a mapping file (--mapping)"
        )
    return found
