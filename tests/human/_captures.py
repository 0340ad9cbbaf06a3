"""Synthetic point captures: a standing (or walking) body whose wrists make minimum-jerk
reaches, with Plug-in Gait marker names, written as C3D, BVH-free point sets, CSV or npz."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taskrec.models.minimum_jerk import minimum_jerk_position

#: Marker -> offset from the pelvis centre in the heading frame [m] (x forward, y left, z up),
#: for the markers carried by the pelvis and the trunk.
BODY_MARKERS = {
    "LASI": (0.10, 0.12, 0.0),
    "RASI": (0.10, -0.12, 0.0),
    "LPSI": (-0.10, 0.05, 0.0),
    "RPSI": (-0.10, -0.05, 0.0),
    "LSHO": (0.0, 0.18, 0.45),
    "RSHO": (0.0, -0.18, 0.45),
    "LFHD": (0.08, 0.06, 0.70),
    "RFHD": (0.08, -0.06, 0.70),
    "LBHD": (-0.08, 0.06, 0.70),
    "RBHD": (-0.08, -0.06, 0.70),
}
#: The two markers of each wrist, either side of its centre [m].
WRIST_SPREAD = np.array([0.0, 0.025, 0.0])
#: Where a wrist rests, from the pelvis centre [m].
REST = {"right": np.array([0.05, -0.25, 0.05]), "left": np.array([0.05, 0.25, 0.05])}


@dataclass(frozen=True)
class Reach:
    """A minimum-jerk reach of one wrist: onset [s], duration [s], displacement [m] (heading
    frame)."""

    side: str
    onset: float
    duration: float
    displacement: tuple[float, float, float]


def wrist_path(t: np.ndarray, side: str, reaches: list[Reach]) -> np.ndarray:
    """The wrist centre from the pelvis centre in the heading frame ``(T, 3)`` [m]: at rest,
    then each of its reaches in turn (each starts where the last ended)."""
    path = np.tile(REST[side], (len(t), 1))
    for reach in reaches:
        if reach.side != side:
            continue
        phase = minimum_jerk_position(np.clip((t - reach.onset) / reach.duration, 0.0, 1.0))
        path = path + np.outer(phase, reach.displacement)
    return path


def capture(
    reaches: list[Reach],
    duration: float = 3.0,
    rate: float = 100.0,
    walking: float = 0.0,
    noise: float = 3e-4,
    seed: int = 0,
) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Times ``(T,)`` [s], marker names and positions ``(T, M, 3)`` [m, z up] of a body facing
    +x whose pelvis walks along x at ``walking`` [m/s] (1 m above the floor), wrists reaching,
    feet (toe and heel markers) on the floor; Gaussian noise of ``noise`` [m] on every marker."""
    t = np.arange(0.0, duration, 1.0 / rate)
    pelvis = np.column_stack([walking * t, 0 * t, 0 * t + 1.0])
    markers = {name: pelvis + np.array(offset) for name, offset in BODY_MARKERS.items()}
    for side, prefix in (("right", "R"), ("left", "L")):
        wrist = pelvis + wrist_path(t, side, reaches)
        markers[f"{prefix}WRA"] = wrist + WRIST_SPREAD
        markers[f"{prefix}WRB"] = wrist - WRIST_SPREAD
        y = 0.1 if side == "left" else -0.1
        markers[f"{prefix}TOE"] = np.column_stack([0.1 + walking * t, 0 * t + y, 0 * t + 0.02])
        markers[f"{prefix}HEE"] = np.column_stack([-0.1 + walking * t, 0 * t + y, 0 * t + 0.05])
    names = list(markers)
    positions = np.stack([markers[n] for n in names], axis=1)
    positions += np.random.default_rng(seed).normal(0.0, noise, positions.shape)
    return t, names, positions


def write_csv(path: Path, t: np.ndarray, names: list[str], positions: np.ndarray) -> Path:
    """The capture as a point CSV (``t,<name>_x,<name>_y,<name>_z,...``, metres)."""
    header = ["t"] + [f"{n}_{a}" for n in names for a in "xyz"]
    rows = np.column_stack([t, positions.reshape(len(t), -1)])
    lines = [",".join(header)] + [
        ",".join("" if np.isnan(v) else f"{v:.6f}" for v in row) for row in rows
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_c3d(path: Path, t: np.ndarray, names: list[str], positions: np.ndarray) -> Path:
    """The capture as a C3D file (millimetres), written with ezc3d."""
    import ezc3d

    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [1.0 / float(np.median(np.diff(t)))]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c3d.add_parameter("POINT", "UNITS", ["mm"])
    homogeneous = np.ones((4, len(names), len(t)))
    homogeneous[:3] = np.transpose(positions * 1000.0, (2, 1, 0))
    c3d["data"]["points"] = homogeneous
    c3d.write(str(path))
    return path


def write_npz(path: Path, t: np.ndarray, names: list[str], positions: np.ndarray) -> Path:
    """The capture as an npz of one ``(T, 3)`` array per point and its ``fps``."""
    arrays = {name: positions[:, i] for i, name in enumerate(names)}
    np.savez(path, fps=np.array(1.0 / float(np.median(np.diff(t)))), **arrays)
    return path


_BVH_HIERARCHY = """HIERARCHY
ROOT {p}Hips
{{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT {p}LeftUpLeg
  {{
    OFFSET 10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT {p}LeftFoot
    {{
      OFFSET 0 -90 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {{
        OFFSET 0 0 10
      }}
    }}
  }}
  JOINT {p}RightUpLeg
  {{
    OFFSET -10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT {p}RightFoot
    {{
      OFFSET 0 -90 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {{
        OFFSET 0 0 10
      }}
    }}
  }}
  JOINT {p}Spine
  {{
    OFFSET 0 20 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT {p}Head
    {{
      OFFSET 0 50 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {{
        OFFSET 0 10 0
      }}
    }}
    JOINT {p}LeftArm
    {{
      OFFSET 18 25 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT {p}LeftHand
      {{
        OFFSET 7 -40 5
        CHANNELS 3 Xposition Yposition Zposition
        End Site
        {{
          OFFSET 0 -8 0
        }}
      }}
    }}
    JOINT {p}RightArm
    {{
      OFFSET -18 25 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT {p}RightHand
      {{
        OFFSET -7 -40 5
        CHANNELS 3 Xposition Yposition Zposition
        End Site
        {{
          OFFSET 0 -8 0
        }}
      }}
    }}
  }}
}}
"""


def write_bvh(
    path: Path, reach: Reach, duration: float = 2.5, rate: float = 60.0, prefix: str = ""
) -> Path:
    """A BVH file (y-up, centimetres, the character facing +z with its left on +x, Mixamo-like
    joint names after ``prefix``) standing still, its right hand making ``reach`` (whose
    displacement is in the heading frame: x forward, y left, z up [m])."""
    t = np.arange(0.0, duration, 1.0 / rate)
    phase = minimum_jerk_position(np.clip((t - reach.onset) / reach.duration, 0.0, 1.0))
    forward, left, up = reach.displacement
    hand = 100.0 * np.outer(phase, [left, up, forward])  # BVH axes: x left, y up, z forward
    rows = []
    for k in range(len(t)):
        values = [0.0, 100.0, 0.0, 0, 0, 0] + [0.0] * 21 + [0.0, 0.0, 0.0] + [0.0] * 3
        values += list(hand[k])
        rows.append(" ".join(f"{v:.4f}" for v in values))
    motion = f"MOTION\nFrames: {len(t)}\nFrame Time: {1.0 / rate:.8f}\n" + "\n".join(rows)
    path.write_text(_BVH_HIERARCHY.format(p=prefix) + motion + "\n")
    return path
