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

Every name here is imported on first use (PEP 562): ``import taskrec`` and the command line start
without loading Pinocchio, SciPy or matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from taskrec import _lazy

if TYPE_CHECKING:
    from taskrec.apps import viewer
    from taskrec.apps.batch import BatchOptions, run_batch
    from taskrec.apps.batch_summary import BatchSummary
    from taskrec.apps.report import build_report, write_report
    from taskrec.control.controller import SolverSettings, StackOfTasks, solve_hierarchy
    from taskrec.control.simulate import EncoderNoise, add_encoder_noise, simulate, task_errors
    from taskrec.control.stackfile import Scenario, load_stack_file, scenario_from_dict
    from taskrec.errors import (
        MotionError,
        RobotError,
        SettingsError,
        StackFileError,
        TaskrecError,
        TaskSpecError,
    )
    from taskrec.importers.load import load_motion
    from taskrec.motion import Motion, save_motion
    from taskrec.recognition.candidates import default_candidates, load_candidates
    from taskrec.recognition.pipeline import recognize
    from taskrec.recognition.replay import ReplayReport, replay
    from taskrec.recognition.result import (
        RecognitionResult,
        RecognizedTask,
        load_result,
        save_result,
    )
    from taskrec.recognition.settings import RecognitionSettings, load_settings
    from taskrec.robot import Robot
    from taskrec.robots import available_robots, load_robot
    from taskrec.sequence import stream
    from taskrec.sequence.segmentation import segment
    from taskrec.sequence.segments import SegmentationResult, save_segmentation
    from taskrec.sequence.settings import SegmentationSettings

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "BatchOptions": "taskrec.apps.batch",
    "BatchSummary": "taskrec.apps.batch_summary",
    "run_batch": "taskrec.apps.batch",
    "default_candidates": "taskrec.recognition.candidates",
    "load_candidates": "taskrec.recognition.candidates",
    "SolverSettings": "taskrec.control.controller",
    "StackOfTasks": "taskrec.control.controller",
    "solve_hierarchy": "taskrec.control.controller",
    "MotionError": "taskrec.errors",
    "RobotError": "taskrec.errors",
    "SettingsError": "taskrec.errors",
    "StackFileError": "taskrec.errors",
    "TaskrecError": "taskrec.errors",
    "TaskSpecError": "taskrec.errors",
    "Motion": "taskrec.motion",
    "load_motion": "taskrec.importers.load",
    "save_motion": "taskrec.motion",
    "RecognitionSettings": "taskrec.recognition.settings",
    "load_settings": "taskrec.recognition.settings",
    "recognize": "taskrec.recognition.pipeline",
    "ReplayReport": "taskrec.recognition.replay",
    "replay": "taskrec.recognition.replay",
    "build_report": "taskrec.apps.report",
    "write_report": "taskrec.apps.report",
    "RecognitionResult": "taskrec.recognition.result",
    "RecognizedTask": "taskrec.recognition.result",
    "load_result": "taskrec.recognition.result",
    "save_result": "taskrec.recognition.result",
    "Robot": "taskrec.robot",
    "available_robots": "taskrec.robots",
    "load_robot": "taskrec.robots",
    "SegmentationResult": "taskrec.sequence.segments",
    "SegmentationSettings": "taskrec.sequence.settings",
    "save_segmentation": "taskrec.sequence.segments",
    "segment": "taskrec.sequence.segmentation",
    "EncoderNoise": "taskrec.control.simulate",
    "add_encoder_noise": "taskrec.control.simulate",
    "simulate": "taskrec.control.simulate",
    "task_errors": "taskrec.control.simulate",
    "Scenario": "taskrec.control.stackfile",
    "load_stack_file": "taskrec.control.stackfile",
    "scenario_from_dict": "taskrec.control.stackfile",
}
#: Public submodules, by their short name.
_MODULES: dict[str, str] = {
    "stream": "taskrec.sequence.stream",
    "viewer": "taskrec.apps.viewer",
}

__all__ = sorted([*_EXPORTS, *_MODULES])
__getattr__, __dir__ = _lazy.exports(__name__, _EXPORTS, _MODULES)
