"""Task kinds: one small class per kind, all following :class:`taskrec.tasks.base.Task`."""

from taskrec.tasks.base import Task
from taskrec.tasks.com import ComTask
from taskrec.tasks.frame import FrameTask
from taskrec.tasks.gaze import GazeTask
from taskrec.tasks.orientation import OrientationTask
from taskrec.tasks.pose import PoseTask
from taskrec.tasks.pose_decoupled import DecoupledPoseTask
from taskrec.tasks.position import PositionTask
from taskrec.tasks.posture import PostureTask
from taskrec.tasks.relative_position import RelativePositionInATask, RelativePositionTask
from taskrec.tasks.spec import TASK_KINDS, build_task

__all__ = [
    "TASK_KINDS",
    "ComTask",
    "DecoupledPoseTask",
    "FrameTask",
    "GazeTask",
    "OrientationTask",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "RelativePositionInATask",
    "RelativePositionTask",
    "Task",
    "build_task",
]
