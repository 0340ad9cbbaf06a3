"""The Python API given wrong types and bad data: each call of the table raises the exception it
names, with a one-line message naming the argument or the problem; a wrong Python type is a
``TypeError``, bad data a :class:`~taskrec.errors.TaskrecError` subclass, never an error from
deep inside numpy, Pinocchio or the pipeline (a ``KeyError``, an ``AttributeError``, ...).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from _text_formats import RESULT, STACK

from taskrec.control.simulate import EncoderNoise, simulate
from taskrec.control.stackfile import Scenario, load_stack_file, scenario_from_dict
from taskrec.errors import (
    CandidateError,
    MotionError,
    RobotError,
    SettingsError,
    StackFileError,
    TaskrecError,
    TaskSpecError,
)
from taskrec.importers.load import export_motion, import_motion, load_motion
from taskrec.models.exponential import ExponentialModel
from taskrec.motion import Motion, save_motion
from taskrec.recognition.pipeline import recognize
from taskrec.recognition.replay import replay
from taskrec.recognition.result import RecognitionResult
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.sequence.segmentation import segment
from taskrec.sequence.settings import SegmentationSettings


@dataclass
class Env:
    """What the calls of the table are made with: valid values, to be spoiled one at a time."""

    robot: Robot
    scenario: Scenario
    motion: Motion
    result: RecognitionResult
    folder: Path

    def spoiled(self, **changes: Any) -> Motion:
        """The valid motion with some of its fields replaced (unchecked)."""
        motion = Motion(self.motion.t, self.motion.q, self.motion.robot, self.motion.joint_names)
        for name, value in changes.items():
            setattr(motion, name, value)
        return motion

    def first(self, count: int) -> Motion:
        """The valid motion's first ``count`` samples."""
        m = self.motion
        return Motion(m.t[:count], m.q[:count], m.robot, m.joint_names)

    def task(self, **changes: Any) -> RecognitionResult:
        """The valid result with its first task's fields changed."""
        task = dataclasses.replace(self.result.tasks[0], **changes)
        return dataclasses.replace(self.result, tasks=[task])

    def q0(self, index: int, value: float) -> np.ndarray:
        """The scenario's initial configuration with entry ``index`` set to ``value``."""
        q = self.scenario.q0.copy()
        q[index] = value
        return q


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> Env:
    folder = tmp_path_factory.mktemp("api")
    scenario = scenario_from_dict(STACK)
    motion = scenario.simulate(noisy=False)
    save_motion(motion, folder / "m.npz", robot=scenario.robot)
    export_motion(motion, folder / "mujoco.csv", scenario.robot, format="mujoco")
    (folder / "m.txt").write_text("t,q\n")
    (folder / "bad.urdf").write_text("<robot name='x'><link name=")
    (folder / "stack.yaml").write_text("duration: [1]\ntasks: []\n")
    result = RecognitionResult.from_dict(RESULT)
    return Env(scenario.robot, scenario, motion, result, folder)


Call = Callable[[Env], object]


def _recognize(**changes: Any) -> Call:
    return lambda e: recognize(**({"robot": e.robot, "motion": e.motion} | changes))


def _segment(**changes: Any) -> Call:
    return lambda e: segment(**({"robot": e.robot, "motion": e.motion} | changes))


def _simulate(**changes: Any) -> Call:
    def call(e: Env) -> object:
        s = e.scenario
        args = {"robot": s.robot, "q0": s.q0, "stack": s.stack, "dt": s.dt, "duration": 0.05}
        return simulate(**(args | {k: v(e) if callable(v) else v for k, v in changes.items()}))

    return call


def _replay(**changes: Any) -> Call:
    def call(e: Env) -> object:
        args = {"robot": e.robot, "result": e.result, "motion": e.motion}
        return replay(**(args | {k: v(e) if callable(v) else v for k, v in changes.items()}))

    return call


def _load(path: str | None = "m.npz", **changes: Any) -> Call:
    return lambda e: load_motion(e.folder / path if path else None, **changes)  # type: ignore[arg-type]


def _motion(**changes: Any) -> Call:
    def call(e: Env) -> object:
        m = e.motion
        args = {"t": m.t, "q": m.q, "robot": m.robot, "joint_names": m.joint_names}
        return Motion(**(args | {k: v(e) if callable(v) else v for k, v in changes.items()}))

    return call


NAN, INF = float("nan"), float("inf")
RIGHT_HAND = {"kind": "position", "frames": ["right_hand"]}

#: id -> (call, exception, fragment of its message).
CASES: dict[str, tuple[Call, type[Exception], str]] = {
    # --- recognize ---------------------------------------------------------------------------
    "recognize-robot-str": (_recognize(robot="talos"), TypeError, "robot must be a taskrec Robot"),
    "recognize-robot-none": (_recognize(robot=None), TypeError, "not NoneType"),
    "recognize-motion-none": (
        _recognize(motion=None),
        TypeError,
        "motion must be a taskrec Motion",
    ),
    "recognize-motion-array": (
        lambda e: recognize(e.robot, e.motion.q),  # type: ignore[arg-type]
        TypeError,
        "motion must be",
    ),
    "recognize-motion-path": (_recognize(motion="m.npz"), TypeError, "motion must be"),
    "recognize-motion-romeo": (
        lambda e: recognize(e.robot, e.spoiled(robot="romeo")),
        MotionError,
        "romeo",
    ),
    "recognize-motion-short": (lambda e: recognize(e.robot, e.first(5)), MotionError, "too few"),
    "recognize-motion-joints": (
        lambda e: recognize(e.robot, e.spoiled(joint_names=["a", *e.motion.joint_names[1:]])),
        MotionError,
        "missing",
    ),
    "recognize-motion-t-spoiled": (
        lambda e: recognize(e.robot, e.spoiled(t=e.motion.t[::-1])),
        MotionError,
        "strictly increasing",
    ),
    "recognize-motion-q-nan": (
        lambda e: recognize(e.robot, e.spoiled(q=np.full_like(e.motion.q, NAN))),
        MotionError,
        "NaN",
    ),
    "recognize-motion-q-shape": (
        lambda e: recognize(e.robot, e.spoiled(q=e.motion.q[:, :5])),
        MotionError,
        "columns",
    ),
    "recognize-contacts-str": (_recognize(contacts="left_foot"), TypeError, "contacts must be"),
    "recognize-contacts-ints": (_recognize(contacts=[1, 2]), TypeError, "contacts[0] must be"),
    "recognize-contacts-int": (_recognize(contacts=5), TypeError, "contacts must be"),
    "recognize-contacts-unknown": (_recognize(contacts=["nowhere"]), RobotError, "nowhere"),
    "recognize-candidates-str": (_recognize(candidates="position"), TypeError, "candidates"),
    "recognize-candidates-dict": (_recognize(candidates=RIGHT_HAND), TypeError, "candidates"),
    "recognize-candidates-int": (_recognize(candidates=[5]), TypeError, "candidates[0]"),
    "recognize-candidates-empty": (_recognize(candidates=[]), CandidateError, "non-empty"),
    "recognize-candidates-kind": (
        _recognize(candidates=[{"kind": "teleport"}]),
        CandidateError,
        "teleport",
    ),
    "recognize-candidates-frame": (
        _recognize(candidates=[{"kind": "position", "frames": ["nowhere"]}]),
        RobotError,
        "nowhere",
    ),
    "recognize-candidates-joint": (
        _recognize(candidates=[{"kind": "posture", "joints": ["no_joint"]}]),
        RobotError,
        "no_joint",
    ),
    "recognize-candidates-frames-int": (
        _recognize(candidates=[{"kind": "position", "frames": 3}]),
        CandidateError,
        "frames",
    ),
    "recognize-model-str": (_recognize(model="exponential"), TypeError, "model must be"),
    "recognize-model-class": (_recognize(model=ExponentialModel), TypeError, "model must be"),
    "recognize-settings-dict": (
        _recognize(settings={"floor": 0.1}),
        TypeError,
        "settings must be a taskrec RecognitionSettings",
    ),
    "recognize-settings-segmentation": (
        _recognize(settings=SegmentationSettings()),
        TypeError,
        "settings must be",
    ),
    "recognize-settings-floor": (
        _recognize(settings=RecognitionSettings(floor=-1.0)),
        SettingsError,
        "'floor'",
    ),
    "recognize-settings-significance": (
        _recognize(settings=RecognitionSettings(significance="high")),  # type: ignore[arg-type]
        SettingsError,
        "'significance'",
    ),
    "recognize-settings-window": (
        _recognize(settings=RecognitionSettings(window=2)),
        SettingsError,
        "'window'",
    ),
    "recognize-settings-controller": (
        _recognize(settings=RecognitionSettings(controller="damped")),  # type: ignore[arg-type]
        SettingsError,
        "controller",
    ),
    "recognize-settings-step-nan": (
        _recognize(settings=RecognitionSettings(decision_step=NAN)),
        SettingsError,
        "'decision_step'",
    ),
    # --- segment -----------------------------------------------------------------------------
    "segment-robot-str": (_segment(robot="talos"), TypeError, "robot must be a taskrec Robot"),
    "segment-motion-none": (_segment(motion=None), TypeError, "motion must be"),
    "segment-motion-list": (
        lambda e: segment(e.robot, e.motion.q.tolist()),  # type: ignore[arg-type]
        TypeError,
        "motion must be",
    ),
    "segment-motion-romeo": (
        lambda e: segment(e.robot, e.spoiled(robot="romeo")),
        MotionError,
        "romeo",
    ),
    "segment-motion-short": (lambda e: segment(e.robot, e.first(5)), MotionError, "too few"),
    "segment-contacts-str": (_segment(contacts="left_foot"), TypeError, "contacts must be"),
    "segment-contacts-unknown": (_segment(contacts=["nowhere"]), RobotError, "nowhere"),
    "segment-candidates-int": (_segment(candidates=[5]), TypeError, "candidates[0]"),
    "segment-candidates-kind": (
        _segment(candidates=[{"kind": "teleport"}]),
        CandidateError,
        "teleport",
    ),
    "segment-model-int": (_segment(model=5), TypeError, "model must be"),
    "segment-settings-recognition": (
        _segment(settings=RecognitionSettings()),
        TypeError,
        "settings must be a taskrec SegmentationSettings",
    ),
    "segment-settings-dict": (_segment(settings={"min_segment": 1.0}), TypeError, "settings"),
    "segment-settings-settle-str": (
        _segment(settings=SegmentationSettings(settle="long")),  # type: ignore[arg-type]
        TypeError,
        "settle",
    ),
    "segment-settings-window-negative": (
        _segment(settings=SegmentationSettings(window=-1.0)),
        SettingsError,
        "window",
    ),
    "segment-settings-min-segment-nan": (
        _segment(settings=SegmentationSettings(min_segment=NAN)),
        SettingsError,
        "min_segment",
    ),
    "segment-settings-frames-str": (
        _segment(settings=SegmentationSettings(contact_frames="left_foot")),  # type: ignore[arg-type]
        TypeError,
        "contact_frames",
    ),
    "segment-settings-nested-dict": (
        _segment(settings=SegmentationSettings(recognition={"floor": 1.0})),  # type: ignore[arg-type]
        TypeError,
        "recognition",
    ),
    "segment-settings-nested-floor": (
        _segment(settings=SegmentationSettings(recognition=RecognitionSettings(floor=2.0))),
        SettingsError,
        "'floor'",
    ),
    # --- simulate ----------------------------------------------------------------------------
    "simulate-robot-str": (_simulate(robot="talos"), TypeError, "robot must be a taskrec Robot"),
    "simulate-q0-none": (_simulate(q0=None), TypeError, "q0 must be"),
    "simulate-q0-str": (_simulate(q0="half_sitting"), TypeError, "q0 must be"),
    "simulate-q0-strings": (_simulate(q0=np.array(["a", "b"])), TypeError, "q0 must be"),
    "simulate-q0-shape": (_simulate(q0=np.zeros(3)), RobotError, "shape"),
    "simulate-q0-nan": (_simulate(q0=lambda e: e.q0(10, NAN)), RobotError, "NaN"),
    "simulate-q0-inf": (_simulate(q0=lambda e: e.q0(10, INF)), RobotError, "infinite"),
    "simulate-q0-quaternion": (_simulate(q0=lambda e: e.q0(6, 3.0)), RobotError, "unit norm"),
    "simulate-q0-limits": (_simulate(q0=lambda e: e.q0(10, 3.0)), TaskrecError, "joint limits"),
    "simulate-stack-none": (_simulate(stack=None), TypeError, "stack must be"),
    "simulate-stack-list": (
        _simulate(stack=lambda e: list(e.scenario.stack.tasks)),
        TypeError,
        "stack must be a taskrec StackOfTasks",
    ),
    "simulate-dt-str": (_simulate(dt="0.01"), TypeError, "dt must be"),
    "simulate-dt-none": (_simulate(dt=None), TypeError, "dt must be"),
    "simulate-dt-bool": (_simulate(dt=True), TypeError, "dt must be"),
    "simulate-dt-negative": (_simulate(dt=-0.01), TaskrecError, "dt must be a positive"),
    "simulate-dt-nan": (_simulate(dt=NAN), TaskrecError, "dt"),
    "simulate-dt-tiny": (_simulate(dt=5e-303), TaskrecError, "steps"),
    "simulate-duration-inf": (_simulate(duration=INF), TaskrecError, "duration"),
    "simulate-duration-zero": (_simulate(duration=0), TaskrecError, "duration"),
    "simulate-duration-str": (_simulate(duration="1"), TypeError, "duration must be"),
    "simulate-gain-dt": (_simulate(dt=1.0, duration=2.0), TaskrecError, "gain x dt"),
    "simulate-noise-dict": (_simulate(noise={"joints": 0.1}), TypeError, "noise must be"),
    "simulate-noise-str": (
        lambda e: EncoderNoise(joints="0.1"),  # type: ignore[arg-type]
        TypeError,
        "joints",
    ),
    "simulate-noise-negative": (lambda e: EncoderNoise(joints=-1.0), TaskrecError, "'joints'"),
    "simulate-events-ints": (_simulate(events=[1]), TypeError, "events[0] must be"),
    "simulate-events-str": (_simulate(events="push"), TypeError, "events must be"),
    "simulate-transition-str": (_simulate(transition="x"), TypeError, "transition must be"),
    "simulate-transition-negative": (_simulate(transition=-1.0), TaskrecError, "transition"),
    "simulate-progress-int": (_simulate(progress=5), TypeError, "progress must be"),
    # --- replay ------------------------------------------------------------------------------
    "replay-robot-str": (_replay(robot="talos"), TypeError, "robot must be a taskrec Robot"),
    "replay-result-dict": (
        _replay(result=RESULT),
        TypeError,
        "result must be a taskrec RecognitionResult",
    ),
    "replay-result-none": (_replay(result=None), TypeError, "result must be"),
    "replay-motion-none": (_replay(motion=None), TypeError, "motion must be"),
    "replay-motion-path": (_replay(motion="m.npz"), TypeError, "motion must be"),
    "replay-motion-single": (_replay(motion=lambda e: e.first(1)), MotionError, "samples"),
    "replay-motion-romeo": (
        _replay(motion=lambda e: e.spoiled(robot="romeo")),
        MotionError,
        "romeo",
    ),
    "replay-result-romeo": (
        _replay(result=lambda e: dataclasses.replace(e.result, robot="romeo")),
        TaskrecError,
        "romeo",
    ),
    "replay-result-contact": (
        _replay(result=lambda e: dataclasses.replace(e.result, contacts=["nowhere"])),
        RobotError,
        "nowhere",
    ),
    "replay-result-contacts-str": (
        _replay(result=lambda e: dataclasses.replace(e.result, contacts="left_foot")),
        TypeError,
        "contacts",
    ),
    "replay-result-tasks-int": (
        _replay(result=lambda e: dataclasses.replace(e.result, tasks=5)),
        TypeError,
        "tasks",
    ),
    "replay-result-tasks-dicts": (
        _replay(result=lambda e: dataclasses.replace(e.result, tasks=[{"kind": "position"}])),
        TypeError,
        "tasks[0]",
    ),
    "replay-task-frame": (
        _replay(result=lambda e: e.task(frames=["nowhere"])),
        RobotError,
        "nowhere",
    ),
    "replay-task-kind": (_replay(result=lambda e: e.task(kind="teleport")), TaskSpecError, "kind"),
    "replay-task-target-shape": (
        _replay(result=lambda e: e.task(target=[1.0, 2.0])),
        TaskSpecError,
        "target",
    ),
    "replay-task-target-nan": (
        _replay(result=lambda e: e.task(target=[NAN, 0.0, 0.0])),
        TaskSpecError,
        "target",
    ),
    "replay-task-gain-str": (
        _replay(result=lambda e: e.task(gain="fast")),
        TaskSpecError,
        "gain",
    ),
    # --- load_motion / import_motion / export_motion -----------------------------------------
    "load-path-none": (_load(None), TypeError, "path must be"),
    "load-path-int": (lambda e: load_motion(5), TypeError, "path must be"),  # type: ignore[arg-type]
    "load-path-missing": (_load("none.npz"), MotionError, "not found"),
    "load-path-folder": (lambda e: load_motion(e.folder), MotionError, "api"),
    "load-path-suffix": (_load("m.txt"), MotionError, "unknown motion file type"),
    "load-robot-str": (_load(robot="talos"), TypeError, "robot must be a taskrec Robot"),
    "load-format-int": (_load(format=5), TypeError, "format must be"),
    "load-format-unknown": (_load(format="fbx"), MotionError, "unknown motion format"),
    "load-fps-str": (_load("mujoco.csv", fps="30"), TypeError, "fps must be"),
    "load-fps-negative": (
        lambda e: load_motion(e.folder / "mujoco.csv", e.robot, fps=-30.0),
        MotionError,
        "fps",
    ),
    "load-fps-nan": (
        lambda e: load_motion(e.folder / "mujoco.csv", e.robot, fps=NAN),
        MotionError,
        "fps",
    ),
    "load-quaternion-int": (_load(quaternion=5), TypeError, "quaternion must be"),
    "load-quaternion-unknown": (
        lambda e: load_motion(e.folder / "mujoco.csv", e.robot, quaternion="abcd"),
        MotionError,
        "quaternion order",
    ),
    "load-max-samples-str": (_load(max_samples="10"), TypeError, "max_samples must be"),
    "load-max-samples-float": (_load(max_samples=1.5), TypeError, "max_samples must be"),
    "load-max-samples-small": (_load(max_samples=5), MotionError, "more than the 5"),
    "import-path-none": (
        lambda e: import_motion(None),  # type: ignore[arg-type]
        TypeError,
        "path must be",
    ),
    "export-motion-none": (
        lambda e: export_motion(None, e.folder / "o.npz", e.robot),  # type: ignore[arg-type]
        TypeError,
        "motion must be",
    ),
    "export-robot-str": (
        lambda e: export_motion(e.motion, e.folder / "o.npz", "talos"),  # type: ignore[arg-type]
        TypeError,
        "robot must be",
    ),
    "export-path-none": (
        lambda e: export_motion(e.motion, None, e.robot),  # type: ignore[arg-type]
        TypeError,
        "path must be",
    ),
    "export-format-unknown": (
        lambda e: export_motion(e.motion, e.folder / "o.npz", e.robot, format="fbx"),
        MotionError,
        "unknown motion format",
    ),
    # --- load_robot --------------------------------------------------------------------------
    "robot-none": (lambda e: load_robot(None), TypeError, "name_or_path must be"),  # type: ignore[arg-type]
    "robot-int": (lambda e: load_robot(5), TypeError, "name_or_path must be"),  # type: ignore[arg-type]
    "robot-unknown": (lambda e: load_robot("marvin"), RobotError, "marvin"),
    "robot-urdf-missing": (lambda e: load_robot("none.urdf"), RobotError, "not found"),
    "robot-urdf-garbage": (lambda e: load_robot(e.folder / "bad.urdf"), RobotError, "bad.urdf"),
    "robot-free-flyer-str": (
        lambda e: load_robot("talos", free_flyer="yes"),  # type: ignore[arg-type]
        TypeError,
        "free_flyer must be",
    ),
    "robot-srdf-int": (
        lambda e: load_robot(e.folder / "bad.urdf", srdf=5),  # type: ignore[arg-type]
        TypeError,
        "srdf must be",
    ),
    # --- Motion ------------------------------------------------------------------------------
    "motion-t-none": (_motion(t=None), TypeError, "t must be"),
    "motion-t-str": (_motion(t="0 0.01"), TypeError, "t must be"),
    "motion-q-none": (_motion(q=None), TypeError, "q must be"),
    "motion-q-dict": (_motion(q={"a": 1}), TypeError, "q must be"),
    "motion-t-empty": (_motion(t=[], q=np.zeros((0, 3))), MotionError, "non-empty"),
    "motion-t-strings": (
        _motion(t=lambda e: e.motion.t.astype(str)),
        MotionError,
        "must hold numbers",
    ),
    "motion-q-shape": (_motion(q=lambda e: e.motion.q[:5]), MotionError, "q must have shape"),
    "motion-t-nan": (_motion(t=lambda e: np.r_[NAN, e.motion.t[1:]]), MotionError, "NaN"),
    "motion-q-inf": (_motion(q=lambda e: np.full_like(e.motion.q, INF)), MotionError, "infinite"),
    "motion-t-decreasing": (_motion(t=lambda e: -e.motion.t), MotionError, "strictly increasing"),
    "motion-robot-int": (_motion(robot=5), TypeError, "robot must be"),
    "motion-robot-robot": (_motion(robot=lambda e: e.robot), TypeError, "robot must be"),
    "motion-robot-empty": (_motion(robot=""), MotionError, "robot"),
    "motion-joints-str": (_motion(joint_names="a,b"), TypeError, "joint_names must be"),
    "motion-joints-ints": (_motion(joint_names=[1, 2]), TypeError, "joint_names"),
    "motion-joints-none": (_motion(joint_names=None), TypeError, "joint_names must be"),
    "motion-joints-duplicates": (
        _motion(joint_names=lambda e: ["a", "a", *e.motion.joint_names[2:]]),
        MotionError,
        "duplicates",
    ),
    # --- load_stack_file ---------------------------------------------------------------------
    "stack-missing": (lambda e: load_stack_file(e.folder / "none.yaml"), StackFileError, "none"),
    "stack-content": (
        lambda e: load_stack_file(e.folder / "stack.yaml"),
        StackFileError,
        "duration",
    ),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_a_bad_call_raises_a_clear_error(case: str, env: Env) -> None:
    call, expected, fragment = CASES[case]
    with pytest.raises(Exception) as caught:
        call(env)
    error = caught.value
    assert type(error) is expected or (
        expected is TaskrecError and isinstance(error, TaskrecError)
    ), f"{type(error).__name__}: {error}"
    message = str(error)
    assert fragment in message, message
    assert "\n" not in message and len(message) < 400, message
    if expected is TypeError:
        assert " must be " in message, message


def test_valid_calls_still_work(env: Env) -> None:
    """The checks let valid calls through, with numpy numbers, lists and tuples where arrays and
    lists are expected: a few samples simulated, the motion file read back, a reach replayed, a
    motion made."""
    s = env.scenario
    motion = simulate(s.robot, list(s.q0), s.stack, np.float64(s.dt), 0.05, progress=None)
    assert len(motion) == 6
    loaded = load_motion(str(env.folder / "m.npz"), env.robot, max_samples=np.int64(100))
    np.testing.assert_allclose(loaded.q, env.motion.q)
    replayed = replay(env.robot, env.task(), env.motion)
    assert replayed.joint_rms >= 0.0
    assert Motion((0.0,), [list(s.q0)], "talos", tuple(env.robot.joint_names)).q.shape == (
        1,
        env.robot.nq,
    )
