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

The file is read safely (:mod:`taskrec.text_files`: regular files of at most 2 MiB of YAML or
64 MiB of JSON, UTF-8, no YAML aliases, no duplicate keys) and every value is checked where it
enters, with a one-line :class:`~taskrec.errors.StackFileError` naming the file and the field:
numbers are numbers (``duration: true`` is refused), ``dt`` is at least :data:`MIN_DT` (1 µs),
the ``duration`` at most :data:`MAX_DURATION` (600 s) and ``duration / dt`` at most
:data:`MAX_STACK_STEPS` (600 000) steps (``max_duration`` and ``max_steps`` of
:func:`load_stack_file` lift them), targets and offsets are flat lists of finite numbers within
±1000 (m, rad; :data:`taskrec.tasks.spec.MAX_VALUE`), and every gain keeps ``gain x dt < 1``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.arguments import require_path
from taskrec.control.controller import StackOfTasks
from taskrec.control.schedule import Event, check_events, parse_events
from taskrec.control.simulate import EncoderNoise, check_gains, simulate
from taskrec.errors import StackFileError, TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.tasks import PoseTask, build_task
from taskrec.text_files import is_number, load_data, quoted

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
#: Smallest control period a stack file may give [s] (1 µs; a smaller one only overflows).
MIN_DT = 1e-6
#: Longest motion a stack file may ask for [s] unless the caller lifts it (``max_duration``):
#: at the default 5 ms period, 120 000 steps, a few minutes of simulation.
MAX_DURATION = 600.0
#: Most control steps a stack file may ask for unless the caller lifts it (``max_steps``):
#: 600 s at 1 kHz.
MAX_STACK_STEPS = 600_000
#: Longest robot, frame or contact name accepted [characters].
_MAX_NAME = 200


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


def load_stack_file(
    path: str | Path, max_duration: float = MAX_DURATION, max_steps: int = MAX_STACK_STEPS
) -> Scenario:
    """Read and check a stack file (``.json``: JSON; ``.yaml``, ``.yml`` or any other suffix:
    YAML), read as :mod:`taskrec.text_files` says; ``max_duration`` [s] and ``max_steps`` bound
    the simulation it may ask for (:func:`scenario_from_dict`).

    Raises:
        StackFileError: One line starting with the file's name and naming the field.
        TypeError: ``path`` is not a path.
    """
    path = require_path(path, "path")
    content = load_data(path, StackFileError)
    try:
        return scenario_from_dict(content, path.parent, max_duration, max_steps)
    except TaskrecError as exc:
        raise StackFileError(f"{path}: {exc}") from None


def scenario_from_dict(
    content: Any,
    base_dir: Path | None = None,
    max_duration: float = MAX_DURATION,
    max_steps: int = MAX_STACK_STEPS,
) -> Scenario:
    """Build a scenario from the parsed content of a stack file; a relative URDF path given as
    ``robot`` is taken relative to ``base_dir`` (the stack file's folder). Every value is
    checked here: numbers are numbers (not booleans), ``dt`` at least :data:`MIN_DT`, the
    ``duration`` at most ``max_duration`` [s] and ``duration / dt`` at most ``max_steps``
    steps, targets finite and within :data:`taskrec.tasks.spec.MAX_VALUE`, ``gain x dt < 1``."""
    if not isinstance(content, dict):
        raise StackFileError("a stack file must be a mapping with at least 'duration' and 'tasks'")
    unknown = set(content) - _TOP_KEYS
    if unknown:
        keys = ", ".join(sorted(quoted(str(k), 40).strip("'") for k in unknown))
        raise StackFileError(f"unknown key(s): {keys}")
    robot = load_robot(_robot_name(content.get("robot", "talos"), base_dir))
    posture = content.get("posture")
    if posture is not None and not isinstance(posture, str):
        raise StackFileError(f"'posture' must be given by name, got {quoted(posture)}")
    q0 = robot.posture(posture)
    dt, duration = _timing(content, max_duration, max_steps)
    noise = _noise(content.get("noise"))

    data0 = robot.compute_kinematics(q0, robot.model.createData())
    stack = StackOfTasks(robot)
    contacts = _contacts(content.get("contacts"))
    default_gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)  # keeps gain x dt <= 0.5 at coarse dt
    contact_gain = _number(content.get("contact_gain", default_gain), "'contact_gain'", 0.0)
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
                f"event at {event.time:g} s: gain x dt = {float(gain):g} x {dt:g} s >= 1, the "
                f"discrete loop would overshoot; use a gain below {1 / dt:g} 1/s"
            )
    transition = _number(content.get("transition", DEFAULT_TRANSITION), "'transition'", 0.0, True)
    return Scenario(robot, q0, dt, duration, stack, contacts, noise, events, transition)


def _robot_name(value: Any, base_dir: Path | None) -> str:
    """The ``robot`` of a stack file: a name, or a URDF path (relative to ``base_dir``)."""
    if not isinstance(value, str) or not value or len(value) > _MAX_NAME:
        raise StackFileError(f"'robot' must be a robot name or a .urdf path, got {quoted(value)}")
    if value.lower().endswith(".urdf") and base_dir is not None:
        return str(base_dir / value)
    return value


def _timing(content: dict[str, Any], max_duration: float, max_steps: int) -> tuple[float, float]:
    """The ``dt`` and ``duration`` [s] of a stack file, checked against the bounds."""
    dt = _number(content.get("dt", 0.005), "'dt'", MIN_DT, True)
    if "duration" not in content:
        raise StackFileError("missing 'duration' (s)")
    duration = _number(content["duration"], "'duration'", 0.0)
    if duration > max_duration:
        raise StackFileError(
            f"'duration' = {duration:g} s is more than the {max_duration:g} s a stack file may "
            "simulate (split the scenario, or lift the bound: taskrec simulate --max-duration, "
            "load_stack_file(max_duration=...))"
        )
    if duration < dt:
        raise StackFileError(f"duration {duration:g} s is shorter than one step dt = {dt:g} s")
    if duration / dt > max_steps:
        raise StackFileError(
            f"duration {duration:g} s / dt {dt:g} s = {duration / dt:.0f} steps is more than the "
            f"{max_steps} a stack file may simulate (a larger dt, or pass max_steps)"
        )
    return dt, duration


def _contacts(value: Any) -> list[str]:
    """The ``contacts`` of a stack file: a list of frame names (none when absent)."""
    if value is None:
        return []
    if not isinstance(value, list) or not all(
        isinstance(c, str) and 0 < len(c) <= _MAX_NAME for c in value
    ):
        raise StackFileError(f"'contacts' must be a list of frame names, got {quoted(value)}")
    return list(value)


def contact_tasks(
    robot: Robot, data0: pin.Data, frames: list[str], gain: float = DEFAULT_CONTACT_GAIN
) -> list[PoseTask]:
    """Pose tasks named ``contact:<frame>`` holding each frame at its placement in ``data0``
    (kinematics of the initial configuration): a foot kept fixed on the ground."""
    return [
        PoseTask(robot, f, data0.oMf[robot.frame_id(f)], gain, name=f"contact:{f}") for f in frames
    ]


def _number(value: Any, name: str, low: float, inclusive: bool = False) -> float:
    """The number ``value`` of the field ``name`` (as messages name it: ``'dt'``): finite and
    above ``low`` (or equal to it when ``inclusive``). Numeric strings are accepted, as YAML
    1.1 reads ``1e-3`` (an exponent without a dot) as a string; booleans are refused."""
    number: float | None = None
    try:
        if isinstance(value, str) or is_number(value):
            number = float(value)
    except ValueError:
        number = None
    except OverflowError:  # an integer beyond the range of floats
        number = math.inf
    if number is None:
        raise StackFileError(f"{name} must be a number, got {quoted(value)}")
    if not math.isfinite(number) or number < low or (number == low and not inclusive):
        if inclusive:
            what = f"a finite number >= {low:g}"
        else:
            what = f"a finite number > {low:g}" if low else "a positive number"
        raise StackFileError(f"{name} must be {what}, got {quoted(value)}")
    return number


def _noise(value: Any) -> EncoderNoise | None:
    """The ``noise`` mapping of a stack file, as encoder noise (None when absent)."""
    if value is None:
        return None
    if not isinstance(value, dict) or not set(value) <= _NOISE_KEYS:
        raise StackFileError(
            "'noise' must be a mapping with keys joints, free_flyer, seed, correlation, "
            "quantization"
        )
    numbers = {
        key: _number(value.get(key, 0.0), f"noise '{key}'", 0.0, True)
        for key in ("joints", "free_flyer", "correlation", "quantization")
    }
    seed = value.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise StackFileError(f"noise 'seed' must be a non-negative integer, got {quoted(seed)}")
    return EncoderNoise(
        numbers["joints"],
        numbers["free_flyer"],
        seed,
        numbers["correlation"],
        numbers["quantization"],
    )
