"""Arguments and helpers that several ``taskrec`` subcommands share.

Only the standard library is imported here at import time: :mod:`taskrec.apps.cli` builds its
parser from these without loading NumPy or Pinocchio.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypeAlias, TypeVar

from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    from taskrec.importers.load import ImportedMotion
    from taskrec.motion import Motion
    from taskrec.recognition.result import RecognitionResult
    from taskrec.robot import Robot

    #: The ``add_subparsers()`` object subcommands are added to.
    SubParsers: TypeAlias = argparse._SubParsersAction[argparse.ArgumentParser]

_T = TypeVar("_T")


def contacts_argument(text: str | None) -> list[str] | None:
    """``--contacts``: None (detect), ``none`` (no contacts) or a comma-separated frame list."""
    if text is None:
        return None
    if text.strip().lower() == "none":
        return []
    names = [name.strip() for name in text.split(",")]
    if not all(names):
        raise TaskrecError(f"--contacts: empty frame name in '{text}'")
    return names


def with_indicator(
    args: argparse.Namespace, label: str, work: Callable[..., _T], *inputs: object
) -> _T:
    """``work(*inputs)`` under an activity indicator (on a terminal, not ``--quiet``)."""
    from taskrec.apps.progress import Working

    with Working(label, enabled=False if getattr(args, "quiet", False) else None):
        return work(*inputs)


def motion_and_robot(args: argparse.Namespace) -> tuple[Robot, Motion]:
    """The robot (``--robot``, else the one the motion file names) and the motion, checked."""
    robot = robot_argument(args.robot) if args.robot else None
    imported = import_input(args, args.motion, robot)
    return robot or imported.robot or robot_argument(imported.motion.robot), imported.motion


def result_inputs(args: argparse.Namespace) -> tuple[RecognitionResult, Robot, Motion]:
    """A saved result, its robot (``--robot``, else the result's) and the ``--motion``."""
    from taskrec.recognition.result import load_result

    result = load_result(args.result)
    robot = robot_named(args, result.robot)
    return result, robot, read_motion(args, args.motion, robot)


def robot_named(args: argparse.Namespace, name: str) -> Robot:
    """The robot ``--robot`` gives, else the one a saved result names (``name``); a BVH
    skeleton's name (``bvh:<stem>``) is read from the ``--motion`` file when that is a BVH
    file, since no registry holds it."""
    if args.robot:
        return robot_argument(args.robot)
    motion = getattr(args, "motion", None)
    if name.startswith("bvh:") and motion and Path(motion).suffix.lower() == ".bvh":
        return robot_argument(motion)
    return robot_argument(name)


def robot_argument(name: str) -> Robot:
    """The robot a ``--robot`` names: a registry name or URDF (:func:`taskrec.load_robot`), or
    a BVH file, whose skeleton is the robot (:func:`taskrec.mocap.bvh_model.skeleton_robot`)."""
    if Path(name).suffix.lower() != ".bvh":
        from taskrec.robots import load_robot

        return load_robot(name)
    from taskrec.errors import RobotError
    from taskrec.mocap.bvh_model import skeleton_robot

    if not Path(name).is_file():
        raise RobotError(f"BVH file not found: {name}")
    return skeleton_robot(name)


def read_motion(args: argparse.Namespace, path: str, robot: Robot | None) -> Motion:
    """The motion file ``path`` read with the ``--format``, ``--fps`` and ``--quaternion``
    options (:func:`add_motion_format_options`) where the command has them."""
    return import_input(args, path, robot).motion


def import_input(args: argparse.Namespace, path: str, robot: Robot | None) -> ImportedMotion:
    """The motion file ``path`` as :func:`read_motion` reads it, with what the reader noted
    (issued as :class:`~taskrec.errors.TaskrecWarning`, which the command line prints as
    ``taskrec: warning:`` lines) and the robot a BVH file defines."""
    import warnings

    from taskrec.errors import TaskrecWarning
    from taskrec.importers.load import MAX_SAMPLES, import_motion

    imported = import_motion(
        path,
        robot,
        format=getattr(args, "format", None),
        fps=getattr(args, "fps", None),
        quaternion=getattr(args, "quaternion", None),
        max_samples=getattr(args, "max_samples", None) or MAX_SAMPLES,
    )
    for note in imported.notes:
        warnings.warn(f"{path}: {note}", TaskrecWarning, stacklevel=2)
    return imported


def add_motion_format_options(parser: argparse.ArgumentParser) -> None:
    """``--format``, ``--fps`` and ``--quaternion``: how to read a motion of another tool."""
    parser.add_argument(
        "--format",
        choices=("taskrec", "mujoco", "retargeted-csv", "bvh"),
        help="motion file format (default: from the file: an .npz with 'qpos' is mujoco, a "
        "CSV without header is retargeted-csv, a .bvh is bvh); mujoco and retargeted-csv "
        "need --robot, a BVH skeleton is its own robot",
    )
    parser.add_argument(
        "--fps", type=float, help="sample rate [Hz] of a file that states none (foreign formats)"
    )
    parser.add_argument(
        "--max-samples",
        type=int,
        help="most samples of a motion file read (default 500000: 500 s at 1 kHz)",
    )
    parser.add_argument(
        "--quaternion",
        choices=("wxyz", "xyzw"),
        help="root quaternion order of a foreign file (default: mujoco wxyz, retargeted-csv "
        "xyzw; a wrong order is detected and swapped with a warning)",
    )


def optional_path(text: str | None) -> Path | None:
    """An optional path argument as a :class:`~pathlib.Path` (None when not given)."""
    return Path(text) if text else None


def add_recognition_inputs(parser: argparse.ArgumentParser, motion_optional: bool = False) -> None:
    """The motion, robot, contacts and candidates arguments of recognize and segment."""
    if motion_optional:
        parser.add_argument(
            "motion", nargs="?", help="motion file (.npz or .csv; with --follow: CSV, '-' stdin)"
        )
    else:
        parser.add_argument("motion", help="motion file (.npz, .csv or .bvh)")
    add_robot_contacts_candidates(
        parser, "robot name, URDF or BVH file (default: the one the motion names)"
    )
    add_motion_format_options(parser)


def add_robot_contacts_candidates(parser: argparse.ArgumentParser, robot_help: str) -> None:
    """The ``--robot``, ``--contacts`` and ``--candidates`` options."""
    parser.add_argument("--robot", help=robot_help)
    parser.add_argument(
        "--contacts",
        help="comma-separated frames held fixed, or 'none' (default: detected among the feet)",
    )
    parser.add_argument("--candidates", help="candidate file (YAML or JSON list of tasks)")


def add_quiet_option(
    parser: argparse.ArgumentParser, help: str = "no progress bar and no closing summary line"
) -> None:
    """The ``--quiet`` option."""
    parser.add_argument("--quiet", action="store_true", help=help)


def add_overwrite_option(
    parser: argparse.ArgumentParser, help: str = "replace existing output files"
) -> None:
    """The ``--overwrite`` option."""
    parser.add_argument("--overwrite", action="store_true", help=help)
