"""Any point capture (C3D markers, BVH joints, CSV or npz points) as the human pipeline's input.

:func:`capture_paths` is the one way in: named 3-D points over time
(:class:`~taskrec.mocap.markers.MarkerTrajectories`, metres, z up) and a
:class:`~taskrec.human.point_mapping.PointMapping` become the :class:`~taskrec.human.paths.
BodyPaths` that the segmentation, the fits and the episodes read.

* **Gaps.** Each point used is filled where it was not seen (NaN) by a cubic spline through
  its seen samples (the nearest seen value before its first or after its last sample), when
  the gap lasts at most ``mapping.max_gap``; a longer gap is refused, naming the point.
* **Roles.** A role's point is the average of its points (after filling).
* **Body frame.** With the pelvis and its two sides mapped, the hands (and the head, feet and
  shoulders) are expressed in the pelvis's *heading frame*: origin at the pelvis, x forward,
  y left (the horizontal part of ``pelvis_left - pelvis_right``), z up,
  ``p_body(t) = R_z(ψ(t))ᵀ (p(t) - p_pelvis(t))``: the body's walking and turning are removed,
  its leaning is kept (``frame = "pelvis_heading"``). With the pelvis alone, only its position is
  removed (``"pelvis_position"``); without it the paths stay in the world (``"world"``), where a
  walking body's hands never rest and its movements merge. The feet stay in the world too
  (:attr:`BodyPaths.feet`), for the support.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from taskrec.errors import MotionError
from taskrec.human.paths import FEET, HANDS, BodyPaths
from taskrec.human.point_mapping import PointMapping, load_point_mapping, resolve_mapping
from taskrec.mocap.markers import MarkerTrajectories

#: Roles expressed in the body frame besides the hands (:attr:`BodyPaths.points`).
BODY_POINTS = ("head", "right_foot", "left_foot", "right_shoulder", "left_shoulder")
#: Shortest horizontal distance [m] between the pelvis's two sides that gives a heading.
_MIN_WIDTH = 1e-3


def _runs(missing: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` index of every run of True in ``missing`` ``(T,)``."""
    edges = np.diff(np.concatenate([[0], missing.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))


def filled_path(
    t: np.ndarray, path: np.ndarray, max_gap: float, what: str
) -> tuple[np.ndarray, int]:
    """A point's path ``(T, 3)`` [m] with its gaps (samples with a NaN, times ``t`` ``(T,)``
    [s]) filled (module doc), and the number of samples filled; :class:`MotionError` naming
    ``what`` for a gap longer than ``max_gap`` [s] or a point never seen."""
    from scipy.interpolate import CubicSpline

    seen = np.isfinite(path).all(axis=1)
    if not seen.any():
        raise MotionError(f"{what} is never seen")
    if seen.all():
        return path, 0
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    for first, last in _runs(~seen):
        length = (last - first + 1) * dt
        if length > max_gap + 1e-9:
            raise MotionError(
                f"{what} is missing for {length:.3f} s from t = {t[first]:.3f} s "
                f"(gaps up to {max_gap:g} s are filled: max_gap in the mapping file)"
            )
    out = path.copy()
    inside = ~seen & (t > t[seen][0]) & (t < t[seen][-1])
    if inside.any():
        if seen.sum() >= 4:
            out[inside] = CubicSpline(t[seen], path[seen], axis=0)(t[inside])
        else:
            out[inside] = np.column_stack([np.interp(t[inside], t[seen], c) for c in path[seen].T])
    out[t < t[seen][0]] = path[seen][0]
    out[t > t[seen][-1]] = path[seen][-1]
    return out, int((~seen).sum())


def _role_paths(
    points: MarkerTrajectories, roles: dict[str, tuple[str, ...]], mapping: PointMapping, name: str
) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    """Each role's world path ``(T, 3)`` [m] (its points filled and averaged), and the samples
    filled per capture point."""
    t = points.times
    cache: dict[str, np.ndarray] = {}
    filled: dict[str, int] = {}
    paths = {}
    for role, members in roles.items():
        for member in members:
            if member not in cache:
                what = f"{name}: point {member[:40]!r} ({role})"
                cache[member], count = filled_path(t, points.marker(member), mapping.max_gap, what)
                if count:
                    filled[member] = count
        paths[role] = np.mean([cache[m] for m in members], axis=0)
    return paths, filled


def heading(left: np.ndarray, right: np.ndarray, name: str) -> np.ndarray:
    """The pelvis's yaw ``ψ(t)`` [rad] ``(T,)``, unwrapped: the angle from the world's y axis to
    the horizontal part of ``left - right`` (points ``(T, 3)`` [m] across the pelvis)."""
    across = left[:, :2] - right[:, :2]
    if np.min(np.linalg.norm(across, axis=1)) < _MIN_WIDTH:
        raise MotionError(f"{name}: pelvis_left and pelvis_right meet: no heading")
    return np.unwrap(np.arctan2(across[:, 1], across[:, 0]) - np.pi / 2)


def body_frame(
    world: dict[str, np.ndarray], name: str
) -> tuple[str, Callable[[np.ndarray], np.ndarray]]:
    """The body frame of a capture's role paths (module doc): its name and the map from a world
    path ``(T, 3)`` to that frame."""
    if "pelvis" not in world:
        return "world", lambda path: path
    pelvis = world["pelvis"]
    if "pelvis_left" not in world or "pelvis_right" not in world:
        return "pelvis_position", lambda path: path - pelvis
    yaw = heading(world["pelvis_left"], world["pelvis_right"], name)
    c, s = np.cos(yaw), np.sin(yaw)

    def to_heading(path: np.ndarray) -> np.ndarray:
        d = path - pelvis
        return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]])

    return "pelvis_heading", to_heading


def capture_paths(
    points: MarkerTrajectories, mapping: PointMapping | None = None, name: str = "capture"
) -> BodyPaths:
    """The :class:`BodyPaths` of a point capture (module doc): hands and other parts in the
    body frame, feet in the world, times from 0.

    Args:
        points: The capture's points, metres, z up (:func:`taskrec.mocap.point_files.
            read_points` reads any file).
        mapping: Which points are which part (:func:`~taskrec.human.point_mapping.
            resolve_mapping`); the built-in defaults when None.
        name: The capture, for messages (its file).
    """
    mapping = mapping or PointMapping()
    if len(points) < 2:
        raise MotionError(f"{name}: a capture needs at least 2 samples, got {len(points)}")
    roles = resolve_mapping(mapping, points.names, name)
    world, filled = _role_paths(points, roles, mapping, name)
    frame, to_body = body_frame(world, name)
    return BodyPaths(
        t=points.times - points.times[0],
        frame=frame,
        hands={h: to_body(world[h]) for h in HANDS if h in world},
        feet={f: world[f] for f in FEET if f in world},
        points={r: to_body(world[r]) for r in BODY_POINTS if r in world},
        mapping=roles,
        filled=filled,
    )


def load_capture(path: str | Path, mapping: PointMapping | str | Path | None = None) -> BodyPaths:
    """Read a capture file (``.c3d``, ``.bvh``, ``.csv``, ``.npz``) into its :class:`BodyPaths`;
    ``mapping`` is a :class:`PointMapping`, a mapping file's path, or None for the defaults."""
    from taskrec.mocap.point_files import point_format, read_points

    if mapping is not None and not isinstance(mapping, PointMapping):
        mapping = load_point_mapping(mapping)
    mapping = mapping or PointMapping()
    if mapping.units is not None and point_format(path) == ".c3d":
        raise MotionError(
            f"mapping {mapping.source}: field 'units' is not used for C3D file {path} "
            "(its POINT:UNITS is)"
        )
    points = read_points(path, units=mapping.units, up=mapping.up)
    return capture_paths(points, mapping, str(path))
