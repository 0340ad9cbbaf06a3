"""Stack files: a YAML or JSON description of a scenario to simulate.

A stack file names the robot, its initial posture, the control period and duration, optional
encoder noise, the contacts (frames kept fixed, as top-priority pose tasks), and the ordered tasks
(first = highest priority below the contacts). Example::

    robot: talos
    posture: half_sitting
    dt: 0.005            # s
    duration: 4.0        # s
    noise: {joints: 1.0e-4, free_flyer: 0.0, seed: 1}   # rad, m/rad (also: correlation,
                                                        # quantization; see EncoderNoise)
    contacts: [left_foot, right_foot]
    tasks:
      - {kind: position, frames: [right_hand], gain: 2.0, offset: [0.45, -0.05, 0.25]}
      - {kind: com, dims: [0, 1], gain: 1.0}             # holds its initial value
    events:                                              # optional: a scheduled stack
      - {at: 2.0, set: position:right_hand, target: initial}

Task entries are described in :mod:`taskrec.tasks.spec`, events in :mod:`taskrec.schedule`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml

from taskrec.control.controller import StackOfTasks
from taskrec.control.schedule import Event, check_events, parse_events
from taskrec.control.simulate import EncoderNoise, check_gains, simulate
from taskrec.errors import StackFileError, TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.tasks import PoseTask, build_task

_TOP_KEYS = {
    "robot",
    "posture",
    "dt",
    "duration",
    "noise",
    "contacts",
    "contact_gain",
    "tasks",
    "events",
    "transition",
}
_NOISE_KEYS = {"joints", "free_flyer", "seed", "correlation", "quantization"}
#: Gain [1/s] of the pose tasks that hold the contacts fixed (at most 0.5/dt). Their error
#: stays ~0: each step adds an O(dt²) drift (curved kinematics) that this feedback removes,
#: leaving O(dt·|v|²/gain).
DEFAULT_CONTACT_GAIN = 50.0
#: Time constant [s] of the continuous switch at a scheduled event (``transition``): 95 % of the
#: velocity jump a bare switch would make is gone after 3τ = 60 ms.
DEFAULT_TRANSITION = 0.02


@dataclass
class Scenario:
    """Everything needed to simulate a stack file.

    Attributes:
        robot: The robot.
        q0: Initial configuration, shape ``(nq,)``.
        dt: Control period [s].
        duration: Length of the motion [s].
        stack: The stack, contacts first.
        contacts: Names (as written in the file) of the frames kept fixed.
        noise: Encoder noise added to the recorded motion, or None.
        events: Scheduled changes of the stack, in time order (:mod:`taskrec.schedule`).
        transition: Time constant [s] of the continuous switch at each event.
    """

    robot: Robot
    q0: np.ndarray
    dt: float
    duration: float
    stack: StackOfTasks
    contacts: list[str]
    noise: EncoderNoise | None
    events: list[Event] = field(default_factory=list)
    transition: float = DEFAULT_TRANSITION

    def simulate(
        self, noisy: bool = True, progress: Callable[[int, int], None] | None = None
    ) -> Motion:
        """Run the scenario: the motion, with the file's encoder noise unless ``noisy=False``;
        ``progress(steps_done, steps)`` is called as :func:`taskrec.simulate` says."""
        return simulate(
            self.robot,
            self.q0,
            self.stack,
            self.dt,
            self.duration,
            self.noise if noisy else None,
            self.events,
            self.transition,
            progress,
        )


def load_stack_file(path: str | Path) -> Scenario:
    """Read and check a stack file (``.yaml``, ``.yml`` or ``.json``)."""
    path = Path(path)
    if not path.is_file():
        raise StackFileError(f"stack file not found: {path}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise StackFileError(f"{path}: cannot read the file ({exc})") from None
    try:
        content = _parse(path, text)
    except RecursionError:
        raise StackFileError(f"{path}: nested too deeply to be a stack file") from None
    try:
        return scenario_from_dict(content, base_dir=path.parent)
    except TaskrecError as exc:
        raise StackFileError(f"{path}: {exc}") from None


def _parse(path: Path, text: str) -> Any:
    if path.suffix.lower() == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise StackFileError(f"{path}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "syntax error"
        raise StackFileError(f"{path}: invalid YAML{where}: {problem}") from None


def scenario_from_dict(content: Any, base_dir: Path | None = None) -> Scenario:
    """Build a scenario from the parsed content of a stack file; a relative URDF path given as
    ``robot`` is taken relative to ``base_dir`` (the stack file's folder)."""
    if not isinstance(content, dict):
        raise StackFileError("a stack file must be a mapping with at least 'duration' and 'tasks'")
    unknown = set(content) - _TOP_KEYS
    if unknown:
        raise StackFileError(f"unknown key(s): {', '.join(sorted(map(str, unknown)))}")
    robot_name = content.get("robot", "talos")
    if not isinstance(robot_name, str):
        raise StackFileError(f"'robot' must be a robot name or a .urdf path, got {robot_name!r}")
    if robot_name.lower().endswith(".urdf") and base_dir is not None:
        robot_name = str(base_dir / robot_name)
    robot = load_robot(robot_name)
    q0 = robot.posture(content.get("posture"))
    dt = _positive(content.get("dt", 0.005), "dt")
    if "duration" not in content:
        raise StackFileError("missing 'duration' (s)")
    duration = _positive(content["duration"], "duration")
    if duration < dt:
        raise StackFileError(f"duration {duration} s is shorter than one step dt = {dt} s")
    noise = _noise(content.get("noise"))

    data0 = robot.compute_kinematics(q0, robot.model.createData())
    stack = StackOfTasks(robot)
    contacts = content.get("contacts", []) or []
    if not isinstance(contacts, list) or not all(isinstance(c, str) for c in contacts):
        raise StackFileError("'contacts' must be a list of frame names")
    default_gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)  # keeps gain x dt <= 0.5 at coarse dt
    contact_gain = _positive(content.get("contact_gain", default_gain), "contact_gain")
    for task in contact_tasks(robot, data0, contacts, contact_gain):
        stack.push(task)

    tasks = content.get("tasks")
    if not isinstance(tasks, list) or not tasks:
        raise StackFileError("'tasks' must be a non-empty list of task entries")
    for entry in tasks:
        stack.push(build_task(robot, entry, data0))
    check_gains(stack, dt)
    events = parse_events(content.get("events"), duration)
    check_events(robot, stack, events, q0)
    for event in events:
        gain = event.entry.get("gain")
        if gain is not None and float(gain) * dt >= 1.0:
            raise StackFileError(
                f"event at {event.time:g} s: gain x dt = {gain} x {dt:g} s >= 1, the discrete "
                f"loop would overshoot; use a gain below {1 / dt:g} 1/s"
            )
    transition = content.get("transition", DEFAULT_TRANSITION)
    transition = 0.0 if transition == 0 else _positive(transition, "transition")
    return Scenario(robot, q0, dt, duration, stack, list(contacts), noise, events, transition)


def contact_tasks(
    robot: Robot, data0: pin.Data, frames: list[str], gain: float = DEFAULT_CONTACT_GAIN
) -> list[PoseTask]:
    """Pose tasks named ``contact:<frame>`` holding each frame at its placement in ``data0``
    (kinematics of the initial configuration): a foot kept fixed on the ground."""
    return [
        PoseTask(robot, f, data0.oMf[robot.frame_id(f)], gain, name=f"contact:{f}") for f in frames
    ]


def _positive(value: Any, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise StackFileError(f"'{name}' must be a number, got {value!r}") from None
    if not np.isfinite(number) or number <= 0:
        raise StackFileError(f"'{name}' must be a positive number, got {value!r}")
    return number


def _noise(value: Any) -> EncoderNoise | None:
    if value is None:
        return None
    if not isinstance(value, dict) or not set(value) <= _NOISE_KEYS:
        raise StackFileError(
            "'noise' must be a mapping with keys joints, free_flyer, seed, correlation, "
            "quantization"
        )
    try:
        joints = float(value.get("joints", 0.0))
        free_flyer = float(value.get("free_flyer", 0.0))
        correlation = float(value.get("correlation", 0.0))
        quantization = float(value.get("quantization", 0.0))
        seed = value.get("seed")
    except (TypeError, ValueError):
        raise StackFileError(f"'noise' values must be numbers, got {value!r}") from None
    return EncoderNoise(joints, free_flyer, seed, correlation, quantization)
