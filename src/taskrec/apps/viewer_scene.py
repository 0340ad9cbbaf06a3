"""What both 3-D viewers draw: the robot's visual meshes, the markers at the recognized targets,
and the colours (:mod:`taskrec.apps.viewer`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskrecError
from taskrec.recognition.result import POSE_KINDS, RecognitionResult
from taskrec.robot import Robot
from taskrec.robots import quiet_parse, robots_directory

#: A colour: red, green, blue, opacity in [0, 1].
Rgba = tuple[float, float, float, float]

#: Colour (RGBA in [0, 1]) of the compared (replayed) robot.
COMPARE_COLOR: Rgba = (0.25, 0.55, 1.0, 0.45)
#: Marker colours (RGB in [0, 1]) for moving tasks' targets and holds' values.
TARGET_COLOR = (0.9, 0.15, 0.1)
HOLD_COLOR = (0.55, 0.55, 0.55)
#: Marker sphere radius [m].
MARKER_RADIUS = 0.025
#: Frames per second of the static page's animation.
STATIC_FPS = 30


@dataclass(frozen=True)
class Marker:
    """A point drawn in the scene.

    Attributes:
        name: Label (the task's name).
        position: World position [m], shape ``(3,)``.
        hold: True for a hold's value (grey), False for a moving task's target (red).
    """

    name: str
    position: np.ndarray
    hold: bool = False


def require_extra(module: str) -> Any:
    """The module ``module`` of the ``viewer`` extra, imported; a one-line error without it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise TaskrecError(
            f"the viewer needs {module.split('.')[0]}: pip install 'taskrec[viewer]'"
        ) from None


def visual_model(robot: Robot) -> pin.GeometryModel:
    """The robot's visual geometry (URDF meshes), for the viewers."""
    if robot.urdf_path is None:
        raise TaskrecError(f"robot '{robot.name}' has no URDF file, so no meshes to draw")
    urdf = Path(robot.urdf_path)
    dirs = [str(urdf.parent)]
    try:
        dirs.insert(0, str(robots_directory().parent.parent))  # package://example-robot-data/...
    except TaskrecError:
        pass
    return quiet_parse(  # what the mesh loaders print is caught, as for the URDF parser
        lambda: pin.buildGeomFromUrdf(
            robot.model, str(urdf), pin.GeometryType.VISUAL, package_dirs=dirs
        ),
        f"cannot load the meshes of '{robot.name}'",
        f"loading the meshes of '{robot.name}'",
    )


def target_markers(robot: Robot, result: RecognitionResult, q0: np.ndarray) -> list[Marker]:
    """Markers at the recognized targets that are points in the world: positions, poses'
    translations, gaze points and the centre of mass (missing axes at its value in ``q0``, shape
    ``(nq,)``); relative positions, orientations and postures have no point to draw."""
    if result.robot != robot.name:
        raise TaskrecError(f"the result is for robot '{result.robot}', not '{robot.name}'")
    data = robot.model.createData()
    com = np.array(pin.centerOfMass(robot.model, data, q0))
    markers = []
    for task in result.tasks:
        hold = not task.moving
        if task.kind == "gaze" and task.point is not None:
            point = np.asarray(task.point, dtype=float)
        elif task.kind == "position" and task.target is not None:
            target = np.asarray(task.target, dtype=float).ravel()
            if target.size == 3:
                point = target
            else:  # only some axes: the others at the frame's initial position
                data_q0 = robot.compute_kinematics(q0, data)
                point = data_q0.oMf[robot.frame_id(task.frames[0])].translation.copy()
                point[list(task.dims)] = target
        elif task.kind in POSE_KINDS and task.target is not None:
            point = np.asarray(task.target["translation"], dtype=float)
        elif task.kind == "com" and task.target is not None:
            point = com.copy()
            point[list(task.dims)] = np.asarray(task.target, dtype=float)
        else:
            continue
        markers.append(Marker(task.name, point, hold))
    return markers
