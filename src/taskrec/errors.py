"""Exceptions raised by taskrec.

Every error a user can cause (a bad file, an unknown frame, a motion for another robot) is one of
these, with a one-line message that names the problem. The command line prints that line and exits
with a non-zero code instead of showing a traceback.
"""

from __future__ import annotations


class TaskrecError(ValueError):
    """Base class of every error caused by the user's input."""


class RobotError(TaskrecError):
    """Unknown robot name, unreadable URDF/SRDF, unknown posture, frame or joint."""


class TaskSpecError(TaskrecError):
    """A task description that cannot be built (unknown kind, bad target shape, ...)."""


class MotionError(TaskrecError):
    """A motion (in memory or in a file) that is malformed or does not fit the robot."""


class StillMotionError(MotionError):
    """A motion whose joint-velocity energy is within its encoder noise: nothing to recognize."""


class StackFileError(TaskrecError):
    """A stack file (YAML/JSON) that is malformed or describes an impossible scenario."""


class SettingsError(TaskrecError):
    """Recognition settings (a mapping, a file or a flag) that are malformed or out of range."""


class CandidateError(TaskSpecError):
    """A candidate list or candidate file (YAML/JSON) that is malformed or names what the robot
    does not have."""


class ResultError(TaskrecError):
    """A recognition result or a segmentation (in memory or a JSON file) that is malformed: a
    missing field, or one of the wrong type or shape."""


class TaskrecWarning(UserWarning):
    """Something taskrec fixed or noticed in the user's input and went on with (a quaternion
    order it swapped, joint values beyond their limits): the command line prints it as
    ``taskrec: warning: ...``."""
