"""taskrec: recognize which tasks (controllers) produced a humanoid motion.

The forward side builds motions from stacks of tasks::

    import taskrec
    robot = taskrec.load_robot("talos")
    scenario = taskrec.load_stack_file("reach.yaml")
    motion = taskrec.simulate(robot, scenario.q0, scenario.stack, dt=0.005, duration=4.0)
    taskrec.save_motion(motion, "reach.npz")

and the inverse side says which tasks produced a motion, then re-executes them::

    result = taskrec.recognize(robot, motion)        # contacts detected, default candidates
    print(result.to_json())
    report = taskrec.replay(robot, result, motion)    # report.joint_rms [rad]
    taskrec.write_report(robot, result, motion, "report.html")   # one self-contained page

or cuts a long motion into a sequence of stacks::

    segments = taskrec.segment(robot, motion)        # segments.segments[i].result

or follows a motion as it arrives, one sample at a time::

    recognizer = taskrec.stream.Recognizer(robot)
    for event in recognizer.push(t, q):              # started / finished / refined
        print(event.line())

and scales to many files (``taskrec.run_batch``) or shows them in 3-D (``taskrec.viewer``).
"""

from taskrec import stream
from taskrec.batch import BatchOptions, BatchSummary, run_batch
from taskrec.candidates import default_candidates, load_candidates
from taskrec.controller import SolverSettings, StackOfTasks, solve_hierarchy
from taskrec.errors import (
    MotionError,
    RobotError,
    StackFileError,
    TaskrecError,
    TaskSpecError,
)
from taskrec.motion import Motion, load_motion, save_motion
from taskrec.recognition import RecognitionSettings, recognize
from taskrec.replay import ReplayReport, replay
from taskrec.report import build_report, write_report
from taskrec.result import RecognitionResult, RecognizedTask, load_result, save_result
from taskrec.robots import Robot, available_robots, load_robot
from taskrec.segmentation import (
    SegmentationResult,
    SegmentationSettings,
    save_segmentation,
    segment,
)
from taskrec.simulate import EncoderNoise, add_encoder_noise, simulate, task_errors
from taskrec.stackfile import Scenario, load_stack_file, scenario_from_dict

__version__ = "0.1.0"

__all__ = [
    "BatchOptions",
    "BatchSummary",
    "EncoderNoise",
    "Motion",
    "MotionError",
    "RecognitionResult",
    "RecognitionSettings",
    "RecognizedTask",
    "ReplayReport",
    "Robot",
    "RobotError",
    "Scenario",
    "SegmentationResult",
    "SegmentationSettings",
    "SolverSettings",
    "StackFileError",
    "StackOfTasks",
    "TaskSpecError",
    "TaskrecError",
    "add_encoder_noise",
    "available_robots",
    "build_report",
    "default_candidates",
    "load_candidates",
    "load_motion",
    "load_result",
    "load_robot",
    "load_stack_file",
    "recognize",
    "replay",
    "run_batch",
    "save_motion",
    "save_result",
    "save_segmentation",
    "scenario_from_dict",
    "segment",
    "simulate",
    "solve_hierarchy",
    "stream",
    "task_errors",
    "write_report",
]
