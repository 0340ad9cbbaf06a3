"""Motion-capture points over time: C3D marker files and BVH skeletons.

:class:`MarkerTrajectories` holds named 3-D points over time (times ``(T,)`` in s, positions
``(T, M, 3)`` in metres, in the file's own lab frame; NaN where a marker was not seen).
:func:`read_c3d` fills one from a C3D file (with ``ezc3d``, converting the file's ``POINT:UNITS``
to metres); :func:`read_bvh` reads a BVH file into a :class:`BvhClip` (the skeleton and its channel
values per frame), whose :meth:`BvhClip.joint_positions` gives the joints' world positions by
forward kinematics, as a :class:`MarkerTrajectories` too.

Lab frames differ: C3D files are usually z-up, BVH files usually y-up. Turn a y-up recording into
taskrec's z-up world with ``trajectories.transformed(Y_UP_TO_Z_UP)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.errors import MotionError, TaskrecError
from taskrec.motion_npz import MAX_MOTION_BYTES
from taskrec.text_files import read_text

#: Rotation (3x3) from a y-up frame (x forward, y up, z right) to a z-up one (x forward, y left,
#: z up): +90° about x.
Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])

#: Metres per length unit, for the units C3D files state and BVH files are read in.
UNITS_IN_METRES: dict[str, float] = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "in": 0.0254}

_INSTALL_HINT = "pip install 'taskrec[mocap]'"


def metres_per_unit(unit: str, where: str) -> float:
    """Metres in one ``unit`` (``mm``, ``cm``, ...); :class:`MotionError` for an unknown unit."""
    key = unit.strip().lower()
    if key not in UNITS_IN_METRES:
        known = ", ".join(UNITS_IN_METRES)
        raise MotionError(f"{where}: unknown length unit {unit!r} (known: {known})")
    return UNITS_IN_METRES[key]


@dataclass(eq=False)
class MarkerTrajectories:
    """Named 3-D points sampled over time.

    Attributes:
        times: Sample times in seconds, shape ``(T,)``, finite and strictly increasing.
        names: The points' names (marker labels or joint names), ``M`` distinct strings.
        positions: Positions in metres, shape ``(T, M, 3)``, in the recording's frame; NaN where a
            marker was not seen (a gap in the capture).
    """

    times: np.ndarray
    names: list[str]
    positions: np.ndarray

    def __post_init__(self) -> None:
        self.times = np.asarray(self.times, dtype=float)
        self.positions = np.asarray(self.positions, dtype=float)
        self.names = [str(n) for n in self.names]
        t, m = len(self.times), len(self.names)
        if self.times.ndim != 1 or t == 0:
            raise MotionError(f"times must be a non-empty 1-D array, got shape {self.times.shape}")
        if self.positions.shape != (t, m, 3):
            raise MotionError(
                f"positions must have shape ({t}, {m}, 3), got {self.positions.shape}"
            )
        if not np.isfinite(self.times).all() or (np.diff(self.times) <= 0).any():
            raise MotionError("times must be finite and strictly increasing")
        if len(set(self.names)) != m:
            raise MotionError("marker names must be distinct")

    def __len__(self) -> int:
        return len(self.times)

    def __repr__(self) -> str:
        return f"MarkerTrajectories(T={len(self)}, markers={len(self.names)})"

    @property
    def rate(self) -> float:
        """Median sampling rate in Hz (NaN for a single sample)."""
        return 1.0 / float(np.median(np.diff(self.times))) if len(self) > 1 else float("nan")

    def _indices(self, names: list[str]) -> list[int]:
        index = {n: i for i, n in enumerate(self.names)}
        missing = [n for n in names if n not in index]
        if missing:
            have = ", ".join(self.names[:12]) + (" ..." if len(self.names) > 12 else "")
            raise MotionError(
                f"missing marker(s) {', '.join(repr(n) for n in missing)} (have: {have})"
            )
        return [index[n] for n in names]

    def marker(self, name: str) -> np.ndarray:
        """The positions of one point, shape ``(T, 3)`` in metres."""
        return self.positions[:, self._indices([name])[0]]

    def select(self, names: list[str]) -> MarkerTrajectories:
        """The named points only, in the order given; :class:`MotionError` names missing ones."""
        idx = self._indices(list(names))
        return MarkerTrajectories(self.times.copy(), list(names), self.positions[:, idx])

    def transformed(
        self, rotation: np.ndarray, translation: np.ndarray | None = None
    ) -> MarkerTrajectories:
        """Positions mapped to another frame: ``rotation @ p + translation`` (3x3, (3,) m)."""
        shift = np.zeros(3) if translation is None else np.asarray(translation, dtype=float)
        moved = self.positions @ np.asarray(rotation, dtype=float).T + shift
        return MarkerTrajectories(self.times.copy(), list(self.names), moved)


# --- C3D ----------------------------------------------------------------------------------------


def _import_ezc3d():
    try:
        import ezc3d
    except ImportError:
        raise TaskrecError(
            f"reading C3D files needs ezc3d, which is not installed ({_INSTALL_HINT})"
        ) from None
    return ezc3d


def _c3d_parameter(c3d: Any, group: str, name: str) -> list | None:
    try:
        return list(c3d["parameters"][group][name]["value"])
    except (KeyError, TypeError):
        return None


def read_c3d(path: str | Path, markers: list[str] | None = None) -> MarkerTrajectories:
    """The marker trajectories of a C3D file, in metres (converted from ``POINT:UNITS``).

    Args:
        path: The ``.c3d`` file.
        markers: Keep only these labels, in this order; :class:`MotionError` names any the file
            lacks. Default: every point of the file.

    Returns:
        Times ``(first_frame + k) / rate`` in s, the labels (stripped of padding), positions
        ``(T, M, 3)`` in the file's lab frame, NaN where a marker was not seen.
    """
    ezc3d = _import_ezc3d()
    path = Path(path)
    if not path.is_file():
        raise MotionError(f"C3D file not found: {path}")
    try:
        c3d = ezc3d.c3d(str(path))
    except (OSError, RuntimeError, ValueError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise MotionError(f"cannot read C3D file {path}: {first}") from None
    points = np.asarray(c3d["data"]["points"], dtype=float)  # (4, M, T), homogeneous
    labels = [str(s).strip() for s in (_c3d_parameter(c3d, "POINT", "LABELS") or [])]
    if points.ndim != 3 or points.shape[1] == 0 or points.shape[2] == 0:
        raise MotionError(f"C3D file {path} holds no marker samples")
    if len(labels) < points.shape[1]:
        labels += [f"point{i}" for i in range(len(labels), points.shape[1])]
    units = _c3d_parameter(c3d, "POINT", "UNITS") or ["mm"]  # the C3D default
    scale = metres_per_unit(str(units[0]), f"C3D file {path} (POINT:UNITS)")
    header = c3d["header"]["points"]
    rate = float(header["frame_rate"])
    if not np.isfinite(rate) or rate <= 0:
        raise MotionError(f"C3D file {path} has a point rate of {rate:g} Hz")
    times = (float(header["first_frame"]) + np.arange(points.shape[2])) / rate
    positions = scale * np.transpose(points[:3], (2, 1, 0))
    try:
        trajectories = MarkerTrajectories(times, labels[: points.shape[1]], positions)
        return trajectories if markers is None else trajectories.select(list(markers))
    except MotionError as exc:
        raise MotionError(f"C3D file {path}: {exc}") from None


# --- BVH ----------------------------------------------------------------------------------------

_AXES = {"X": 0, "Y": 1, "Z": 2}


def _axis_rotations(axis: str, degrees: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(T, 3, 3)`` about one axis, from angles ``(T,)`` in degrees."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    i = _AXES[axis]
    j, k = (i + 1) % 3, (i + 2) % 3
    r = np.zeros((len(a), 3, 3))
    r[:, i, i] = 1.0
    r[:, j, j], r[:, j, k] = c, -s
    r[:, k, j], r[:, k, k] = s, c
    return r


@dataclass(eq=False)
class BvhClip:
    """A BVH file's skeleton and motion.

    Joints are in file order (parents first); an ``End Site`` is a joint named after its parent
    with ``_end`` appended, with no channels.

    Attributes:
        joint_names: ``J`` joint names.
        parents: Index of each joint's parent, ``-1`` for the root.
        offsets: Each joint's offset from its parent, ``(J, 3)`` in metres, parent's axes.
        channels: Each joint's channel names in file order, e.g. ``["Zrotation", "Xrotation",
            "Yrotation"]``.
        frame_time: Seconds between frames.
        values: Channel values per frame, ``(T, C)``, in the channels' order joint after joint;
            positions in metres, angles in degrees.
    """

    joint_names: list[str]
    parents: list[int]
    offsets: np.ndarray
    channels: list[list[str]]
    frame_time: float
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.values)

    @property
    def times(self) -> np.ndarray:
        """Frame times in seconds, shape ``(T,)``, from 0."""
        return self.frame_time * np.arange(len(self.values))

    def _joint_columns(self) -> list[range]:
        starts = np.cumsum([0] + [len(c) for c in self.channels])
        return [range(starts[j], starts[j + 1]) for j in range(len(self.channels))]

    def local_transforms(self) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's rotation ``(T, J, 3, 3)`` and translation ``(T, J, 3)`` (m) relative to its
        parent: translation = offset + position channels; rotation = the rotation channels'
        elementary rotations multiplied in file order (``Zrotation Xrotation Yrotation`` gives
        ``Rz @ Rx @ Ry``)."""
        t, j = len(self.values), len(self.joint_names)
        rotations = np.tile(np.eye(3), (t, j, 1, 1))
        translations = np.tile(self.offsets, (t, 1, 1))
        for joint, columns in enumerate(self._joint_columns()):
            for name, column in zip(self.channels[joint], columns, strict=True):
                axis, kind = name[0].upper(), name[1:].lower()
                if kind == "position":
                    translations[:, joint, _AXES[axis]] += self.values[:, column]
                else:
                    step = _axis_rotations(axis, self.values[:, column])
                    rotations[:, joint] = rotations[:, joint] @ step
        return rotations, translations

    def joint_positions(self) -> MarkerTrajectories:
        """World positions of every joint (and end site) over time, by forward kinematics of the
        offsets and channels, in metres, in the file's frame (usually y-up)."""
        local_r, local_p = self.local_transforms()
        world_r = np.empty_like(local_r)
        world_p = np.empty_like(local_p)
        for joint, parent in enumerate(self.parents):
            if parent < 0:
                world_r[:, joint], world_p[:, joint] = local_r[:, joint], local_p[:, joint]
                continue
            world_r[:, joint] = world_r[:, parent] @ local_r[:, joint]
            world_p[:, joint] = world_p[:, parent] + np.einsum(
                "tab,tb->ta", world_r[:, parent], local_p[:, joint]
            )
        return MarkerTrajectories(self.times, list(self.joint_names), world_p)


class _BvhTokens:
    """Whitespace-separated words of a BVH hierarchy, with the line each came from."""

    def __init__(self, lines: list[str], path: Path) -> None:
        self.words = [(w, n) for n, line in enumerate(lines, start=1) for w in line.split()]
        self.k = 0
        self.path = path

    def error(self, message: str) -> MotionError:
        line = self.words[min(self.k, len(self.words) - 1)][1] if self.words else 1
        return MotionError(f"BVH file {self.path}, line {line}: {message}")

    def next(self, what: str) -> str:
        if self.k >= len(self.words):
            raise self.error(f"file ends where {what} was expected")
        self.k += 1
        return self.words[self.k - 1][0]

    def expect(self, word: str) -> None:
        got = self.next(f"'{word}'")
        if got.upper() != word.upper():
            self.k -= 1
            raise self.error(f"expected '{word}', found '{got}'")

    def number(self, what: str) -> float:
        word = self.next(what)
        try:
            return float(word)
        except ValueError:
            self.k -= 1
            raise self.error(f"expected a number for {what}, found '{word}'") from None


_CHANNELS = {f"{a}{k}" for a in "XYZ" for k in ("position", "rotation")}


def _channel_name(word: str) -> str:
    """``XROTATION`` or ``xrotation`` -> ``Xrotation``."""
    return word[:1].upper() + word[1:].lower()


def _parse_channels(tokens: _BvhTokens, joint: str) -> list[str]:
    """``CHANNELS n name...`` of a joint."""
    tokens.expect("CHANNELS")
    count = tokens.number(f"the channel count of {joint}")
    channels = []
    for _ in range(int(count)):
        channel = _channel_name(tokens.next(f"a channel of {joint}"))
        if channel not in _CHANNELS:
            tokens.k -= 1
            raise tokens.error(f"unknown channel '{channel}' of joint {joint}")
        channels.append(channel)
    return channels


def _parse_joint(
    tokens: _BvhTokens, name: str, parent: int, skeleton: dict[str, list], end_site: bool = False
) -> None:
    """Parse ``{ OFFSET x y z CHANNELS n ... (JOINT ... | End Site {...})* }`` of joint ``name``
    (an end site's block has only its OFFSET) and append it and its descendants to
    ``skeleton``."""
    index = len(skeleton["names"])
    skeleton["names"].append(name)
    skeleton["parents"].append(parent)
    tokens.expect("{")
    tokens.expect("OFFSET")
    skeleton["offsets"].append([tokens.number(f"the OFFSET of {name}") for _ in range(3)])
    skeleton["channels"].append([] if end_site else _parse_channels(tokens, name))
    while True:
        word = tokens.next(f"'}}' closing {name}")
        if word == "}":
            return
        if end_site:
            tokens.k -= 1
            raise tokens.error(f"expected '}}' closing {name}, found '{word}'")
        if word.upper() == "JOINT":
            _parse_joint(tokens, tokens.next("a joint name"), index, skeleton)
        elif word.upper() == "END":
            tokens.expect("Site")
            _parse_joint(tokens, f"{name}_end", index, skeleton, end_site=True)
        else:
            tokens.k -= 1
            raise tokens.error(f"expected JOINT, End Site or '}}' in {name}, found '{word}'")


def _motion_section(
    lines: list[str], start: int, path: Path, width: int
) -> tuple[float, np.ndarray]:
    """Frame time (s) and channel values ``(T, width)`` of the lines after ``MOTION``."""
    header: dict[str, str] = {}
    k = start
    while k < len(lines) and len(header) < 2:
        key, _, value = lines[k].partition(":")
        if value:
            header[key.strip().lower()] = value.strip()
        elif lines[k].strip():
            break
        k += 1
    try:
        count, frame_time = int(header["frames"]), float(header["frame time"])
    except (KeyError, ValueError):
        raise MotionError(
            f"BVH file {path}: 'Frames:' and 'Frame Time:' lines expected after MOTION"
        ) from None
    if not np.isfinite(frame_time) or frame_time <= 0:
        raise MotionError(f"BVH file {path}: the frame time must be positive, got {frame_time:g} s")
    rows = [line for line in lines[k:] if line.strip()]
    if count <= 0:
        raise MotionError(f"BVH file {path} has no frames ('Frames: {count}')")
    if len(rows) != count:
        raise MotionError(f"BVH file {path}: 'Frames: {count}' but {len(rows)} frame lines follow")
    values = np.empty((count, width))
    for i, row in enumerate(rows):
        try:
            numbers = [float(v) for v in row.split()]
        except ValueError:
            raise MotionError(
                f"BVH file {path}: frame {i} has a value that is not a number"
            ) from None
        if len(numbers) != width:
            raise MotionError(
                f"BVH file {path}: frame {i} has {len(numbers)} values, "
                f"the hierarchy has {width} channels"
            )
        values[i] = numbers
    if not np.isfinite(values).all():
        i = int(np.argmax(~np.isfinite(values).all(axis=1)))
        raise MotionError(f"BVH file {path}: frame {i} has a non-finite value")
    return frame_time, values


def read_bvh(path: str | Path, units: str = "cm") -> BvhClip:
    """Read a BVH (Biovision hierarchy) file.

    Args:
        path: The ``.bvh`` file.
        units: The length unit of its offsets and position channels (BVH files do not say; most
            exporters write centimetres). One of :data:`UNITS_IN_METRES`.

    Returns:
        The skeleton and channel values, lengths in metres (see :class:`BvhClip`); call
        :meth:`BvhClip.joint_positions` for the joints' world positions over time.
    """
    path = Path(path)
    if not path.exists():
        raise MotionError(f"BVH file not found: {path}")
    scale = metres_per_unit(units, f"BVH file {path}")
    lines = read_text(path, MotionError, MAX_MOTION_BYTES).splitlines()  # regular, bounded
    motion_at = next((i for i, line in enumerate(lines) if line.strip().upper() == "MOTION"), None)
    if motion_at is None:
        raise MotionError(f"BVH file {path} has no MOTION section")
    tokens = _BvhTokens(lines[:motion_at], path)
    tokens.expect("HIERARCHY")
    tokens.expect("ROOT")
    skeleton: dict[str, list] = {"names": [], "parents": [], "offsets": [], "channels": []}
    _parse_joint(tokens, tokens.next("the root's name"), -1, skeleton)
    if tokens.k != len(tokens.words):
        raise tokens.error("only one ROOT hierarchy is supported")
    names: list[str] = skeleton["names"]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise MotionError(f"BVH file {path} names several joints {', '.join(twice)}")
    channels: list[list[str]] = skeleton["channels"]
    width = sum(len(c) for c in channels)
    frame_time, values = _motion_section(lines, motion_at + 1, path, width)
    columns = np.cumsum([0] + [len(c) for c in channels])
    for joint, joint_channels in enumerate(channels):
        for n, channel in enumerate(joint_channels):
            if channel.endswith("position"):
                values[:, columns[joint] + n] *= scale
    return BvhClip(
        joint_names=names,
        parents=skeleton["parents"],
        offsets=scale * np.array(skeleton["offsets"], dtype=float),
        channels=channels,
        frame_time=frame_time,
        values=values,
    )
