"""Human motion capture as taskrec data.

* :mod:`taskrec.mocap.deepmimic`: the DeepMimic clips that ship with pybullet, as
  :class:`~taskrec.motion.Motion` objects of the ``deepmimic_humanoid`` (a Pinocchio model built
  from pybullet's humanoid URDF, z-up like taskrec's other robots).
* :mod:`taskrec.mocap.markers`: C3D marker files (with ezc3d) and BVH skeletons, as named 3-D
  points over time (:class:`~taskrec.mocap.markers.MarkerTrajectories`, metres).

pybullet and ezc3d are optional (``pip install 'taskrec[mocap]'``); they are imported only when a
clip, the humanoid or a C3D file is loaded, and their absence is reported as a one-line
:class:`~taskrec.errors.TaskrecError`.
"""

from taskrec.mocap.deepmimic import (
    ROBOT_NAME,
    available_clips,
    load_clip,
    load_humanoid,
)
from taskrec.mocap.markers import (
    Y_UP_TO_Z_UP,
    BvhClip,
    MarkerTrajectories,
    read_bvh,
    read_c3d,
)

__all__ = [
    "ROBOT_NAME",
    "Y_UP_TO_Z_UP",
    "BvhClip",
    "MarkerTrajectories",
    "available_clips",
    "load_clip",
    "load_humanoid",
    "read_bvh",
    "read_c3d",
]
