"""Human motion capture as taskrec data.

* :mod:`taskrec.mocap.humanoid`: the ``deepmimic_humanoid``, a Pinocchio model built from
  pybullet's humanoid URDF, z-up like taskrec's other robots.
* :mod:`taskrec.mocap.deepmimic`: the DeepMimic clips that ship with pybullet, as
  :class:`~taskrec.motion.Motion` objects of that humanoid.
* :mod:`taskrec.mocap.markers`: C3D marker files (with ezc3d) and BVH skeletons, as named 3-D
  points over time (:class:`~taskrec.mocap.markers.MarkerTrajectories`, metres).
* :mod:`taskrec.mocap.point_files`: plain point trajectories in CSV and npz files, and
  :func:`~taskrec.mocap.point_files.read_points`, which reads any of the four formats by its
  extension, in metres, z up.

pybullet and ezc3d are optional (``pip install 'taskrec[mocap]'``); they are imported only when a
clip, the humanoid or a C3D file is loaded, and their absence is reported as a one-line
:class:`~taskrec.errors.TaskrecError`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from taskrec import _lazy

if TYPE_CHECKING:
    from taskrec.mocap.deepmimic import available_clips, load_clip
    from taskrec.mocap.humanoid import ROBOT_NAME, load_humanoid
    from taskrec.mocap.markers import Y_UP_TO_Z_UP, BvhClip, MarkerTrajectories, read_bvh, read_c3d
    from taskrec.mocap.point_files import read_point_csv, read_point_npz, read_points

#: Public name -> the module that defines it (imported on first use).
_EXPORTS: dict[str, str] = {
    "ROBOT_NAME": "taskrec.mocap.humanoid",
    "load_humanoid": "taskrec.mocap.humanoid",
    "available_clips": "taskrec.mocap.deepmimic",
    "load_clip": "taskrec.mocap.deepmimic",
    "Y_UP_TO_Z_UP": "taskrec.mocap.markers",
    "BvhClip": "taskrec.mocap.markers",
    "MarkerTrajectories": "taskrec.mocap.markers",
    "read_bvh": "taskrec.mocap.markers",
    "read_c3d": "taskrec.mocap.markers",
    "read_point_csv": "taskrec.mocap.point_files",
    "read_point_npz": "taskrec.mocap.point_files",
    "read_points": "taskrec.mocap.point_files",
}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = _lazy.exports(__name__, _EXPORTS)
