"""Scheduled stacks: tasks pushed, removed, re-targeted or re-tuned at given instants.

A stack file's ``events`` list changes the stack while the motion runs (section V.B of the
paper: a long motion is a sequence of stack-of-tasks instances)::

    transition: 0.02          # s, time constant of the continuous switch (0: switch abruptly)
    events:
      - {at: 1.0, push: {name: jab, kind: position, frames: [left_hand], gain: 8,
                         offset: [0.3, 0.0, 0.1]}, priority: 1}
      - {at: 1.6, set: jab, target: initial}           # back to its value at t = 0
      - {at: 2.2, remove: jab}
      - {at: 2.2, set: right_hand, offset: [0.1, 0, 0], gain: 4}

* ``push`` adds a task (a stack-file task entry; ``offset`` is relative to the feature's value
  at the event instant) at ``priority`` (1 = just below the contacts; the bottom when omitted).
* ``remove`` takes a task out of the stack.
* ``set`` gives a task a new ``target`` (absolute, or ``initial`` for its value at the first
  configuration), ``offset`` (relative to its value at the event instant), ``point`` (gaze) or
  ``gain``; what is not given is kept.
* ``lift`` takes a contact out of the stack (``lift: left_foot`` removes ``contact:left_foot``):
  the frame may move, driven by the tasks below. ``land`` puts a contact back at the top, holding
  the frame where it is at the event instant, with the gain it had (a step: ``lift``, a task
  that swings the foot, ``land``).

An event acts at the first control step at or after ``at``. Changing the stack changes the
control law abruptly; as the stack of tasks does, the switch is made continuous (Mansard,
Remazeilles & Chaumette, *Continuity of varying-feature-set control laws*, IEEE TAC 2009): the
joint velocity just before the switch minus the new law's, ``δ``, is added back and decays,
``q̇ = q̇_new + P_c δ exp(-(t - t_s)/τ)``, projected into the contacts' null space ``P_c`` so
that the feet stay fixed during the transition.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.control.controller import StackOfTasks, solve_hierarchy
from taskrec.errors import StackFileError, TaskrecError, TaskSpecError
from taskrec.robot import Robot, position_limits
from taskrec.tasks import build_task
from taskrec.tasks.pose import PoseTask
from taskrec.tasks.spec import task_name
from taskrec.text_files import quoted

ACTIONS = ("push", "remove", "set", "lift", "land")
_SET_KEYS = {"target", "offset", "point", "gain"}
_EVENT_KEYS = {"at", "priority", *ACTIONS, *_SET_KEYS}
#: Longest task name an event may give [characters].
_MAX_NAME = 200
#: A transition term below this fraction of its initial size is dropped.
_TRANSITION_END = 1e-9


@dataclass(frozen=True)
class Event:
    """One change of the stack.

    Attributes:
        time: Instant of the change [s] from the start of the motion.
        action: ``push``, ``remove``, ``set``, ``lift`` or ``land``.
        task: Name of the task concerned (``lift`` and ``land``: ``contact:<frame>``).
        entry: ``push``: the task entry; ``set``: the keys to change (target, offset, point,
            gain); ``remove``: empty.
        priority: ``push`` only: level below the contacts (1 = top), None for the bottom.
    """

    time: float
    action: str
    task: str
    entry: dict[str, Any] = field(default_factory=dict)
    priority: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """The event as a stack-file entry."""
        out: dict[str, Any] = {"at": self.time}
        if self.action == "push":
            out["push"] = dict(self.entry)
            if self.priority is not None:
                out["priority"] = self.priority
        elif self.action in ("remove", "lift", "land"):
            out[self.action] = (
                self.task.removeprefix("contact:") if self.action != "remove" else self.task
            )
        else:
            out["set"] = self.task
            out.update(self.entry)
        return out


def parse_events(content: Any, duration: float) -> list[Event]:
    """Check a stack file's ``events`` list and return the events in time order (stable)."""
    if content is None:
        return []
    if not isinstance(content, list):
        raise StackFileError("'events' must be a list of {at, push|remove|set, ...} entries")
    events = [_parse_event(item, duration) for item in content]
    return sorted(events, key=lambda e: e.time)


def _parse_event(item: Any, duration: float) -> Event:
    if not isinstance(item, dict):
        raise StackFileError(f"an event must be a mapping, got {quoted(item)}")
    unknown = set(item) - _EVENT_KEYS
    if unknown:
        keys = ", ".join(sorted(quoted(str(k), 40).strip("'") for k in unknown))
        raise StackFileError(f"event {quoted(item)}: unknown key(s) {keys}")
    actions = [a for a in ACTIONS if a in item]
    if len(actions) != 1:
        raise StackFileError(f"event {quoted(item)}: give exactly one of {', '.join(ACTIONS)}")
    action = actions[0]
    time = _event_time(item, duration)
    extra = set(item) & (_SET_KEYS | {"priority"})
    if action == "push":
        entry = item["push"]
        if not isinstance(entry, dict):
            raise StackFileError(f"event at {time:g} s: 'push' must be a task entry")
        if extra - {"priority"}:
            raise StackFileError(f"event at {time:g} s: push takes the task entry and 'priority'")
        priority = item.get("priority")
        if priority is not None and (
            isinstance(priority, bool) or not isinstance(priority, int) or priority < 1
        ):
            raise StackFileError(f"event at {time:g} s: 'priority' must be an integer >= 1")
        return Event(time, "push", task_name(entry), dict(entry), priority)
    name = item[action]
    if not isinstance(name, str) or not name or len(name) > _MAX_NAME:
        raise StackFileError(f"event at {time:g} s: '{action}' must name a task")
    if action in ("remove", "lift", "land"):
        if extra:
            raise StackFileError(f"event at {time:g} s: {action} takes only a name")
        return Event(time, action, f"contact:{name}" if action != "remove" else name)
    if "priority" in extra or not extra:
        raise StackFileError(
            f"event at {time:g} s: set changes target, offset, point or gain (at least one)"
        )
    if "target" in item and "offset" in item:
        raise StackFileError(f"event at {time:g} s: give either 'target' or 'offset', not both")
    return Event(time, "set", name, {k: item[k] for k in _SET_KEYS if k in item})


def _event_time(item: dict[str, Any], duration: float) -> float:
    """The ``at`` of an event [s]: a number (not a boolean) inside the motion."""
    value = item.get("at")
    try:
        if isinstance(value, bool):
            raise TypeError
        time = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise StackFileError(
            f"event {quoted(item)}: 'at' must be a time in seconds, got {quoted(value)}"
        ) from None
    if not math.isfinite(time) or time <= 0 or time >= duration:
        raise StackFileError(
            f"event {quoted(item)}: 'at' = {time:g} s must lie inside the motion (0, {duration:g})"
        )
    return time


def check_events(
    robot: Robot, stack: StackOfTasks, events: Sequence[Event], q0: np.ndarray
) -> None:
    """Apply the events to a copy of the stack at the initial configuration, so that an event
    naming a missing task, a duplicate name or a bad entry is refused before simulating."""
    trial = Timeline(robot, stack, events, q0)
    data = robot.compute_kinematics(q0, robot.model.createData())
    for index in range(len(events)):
        try:
            trial.apply_event(events[index], data)
        except TaskrecError as exc:
            raise StackFileError(f"event at {events[index].time:g} s: {exc}") from None


class Timeline:
    """Runs a schedule: applies each event at its step and keeps the switches continuous.

    Args:
        robot: The robot.
        stack: The stack at ``t = 0`` (left untouched: the timeline works on a copy); its
            ``contact:`` tasks at the top are kept fixed through transitions.
        events: Events in time order.
        q0: Initial configuration (``target: initial`` refers to it).
        transition: Time constant ``τ`` [s] of the continuous switch; 0 switches abruptly.
    """

    def __init__(
        self,
        robot: Robot,
        stack: StackOfTasks,
        events: Sequence[Event],
        q0: np.ndarray,
        transition: float = 0.0,
    ) -> None:
        if not (math.isfinite(transition) and transition >= 0):
            raise TaskrecError(f"transition must be >= 0 seconds, got {transition!r}")
        self.robot = robot
        self.stack = StackOfTasks(robot, list(stack.tasks), stack.settings)
        self.entries = {t.name: t.spec() for t in stack.tasks}
        self.events = list(events)
        self._lifted: dict[str, float] = {}  # contact task name -> its gain while lifted
        self.contacts = 0
        while self.contacts < len(stack.tasks) and stack.tasks[self.contacts].name.startswith(
            "contact:"
        ):
            self.contacts += 1
        self.transition = float(transition)
        self._data0 = robot.compute_kinematics(q0, robot.model.createData())
        lower, upper = position_limits(robot.model)
        self._bounded_q = np.array(
            [j.idx_q for j in robot.model.joints[1:] if j.nq == 1 and np.isfinite(lower[j.idx_q])],
            dtype=int,
        )
        self._bounded_v = np.array(
            [j.idx_v for j in robot.model.joints[1:] if j.nq == 1 and np.isfinite(lower[j.idx_q])],
            dtype=int,
        )
        self._lower, self._upper = lower[self._bounded_q], upper[self._bounded_q]
        self._next = 0
        self._blend: np.ndarray | None = None
        self._blend_start = 0.0

    def due(self, time: float, dt: float) -> list[Event]:
        """The events not yet applied whose instant is at or before ``time`` (+ half a step)."""
        start = self._next
        while self._next < len(self.events) and self.events[self._next].time <= time + dt / 2:
            self._next += 1
        return self.events[start : self._next]

    def velocity(self, q: np.ndarray, time: float, dt: float, data: pin.Data) -> np.ndarray:
        """Joint velocity at ``q`` and ``time`` [s]: the stack's law, switched by due events."""
        events = self.due(time, dt)
        if events:
            before = self.stack.velocity(q, dt, data) + self._transition_term(q, time, data)
            for event in events:
                self.apply_event(event, data)
            after = self.stack.velocity(q, dt, data)
            if self.transition > 0:
                self._blend = before - after
                self._blend_start = time
            return before if self.transition > 0 else after
        return self.stack.velocity(q, dt, data) + self._transition_term(q, time, data)

    def _transition_term(self, q: np.ndarray, time: float, data: pin.Data) -> np.ndarray:
        """``P_c δ exp(-(t - t_s)/τ)``; uses the kinematics of ``q`` already in ``data``."""
        if self._blend is None:
            return np.zeros(self.robot.nv)
        decay = math.exp(-(time - self._blend_start) / self.transition)
        if decay < _TRANSITION_END:
            self._blend = None
            return np.zeros(self.robot.nv)
        term = decay * self._blend
        # A joint resting on a limit keeps the law's velocity (the law clamps it there).
        at_limit = (q[self._bounded_q] <= self._lower + 1e-9) | (
            q[self._bounded_q] >= self._upper - 1e-9
        )
        term[self._bounded_v[at_limit]] = 0.0
        fixed = self.stack.tasks[: self.contacts]
        if fixed:
            jacobians = [t.jacobian(self.robot, data) for t in fixed]
            _, basis = solve_hierarchy(
                jacobians, [np.zeros(j.shape[0]) for j in jacobians], self.stack.settings
            )
            term = basis @ (basis.T @ term)
        return term

    def apply_event(self, event: Event, data: pin.Data) -> None:
        """Change the stack as ``event`` says; ``data`` holds the current kinematics."""
        if event.action in ("lift", "land"):
            self._change_contact(event, data)
            return
        if event.task.startswith("contact:"):
            raise TaskSpecError(f"'{event.task}': contacts change by lift and land events")
        if event.action == "remove":
            if event.task not in self.entries:
                raise TaskSpecError(f"no task named '{event.task}' to remove")
            self.stack.remove(event.task)
            del self.entries[event.task]
            return
        if event.action == "push":
            if event.task in self.entries or any(t.name == event.task for t in self.stack.tasks):
                raise TaskSpecError(f"the stack already has a task named '{event.task}'")
            task = build_task(self.robot, event.entry, data)
            index = len(self.stack.tasks)
            if event.priority is not None:
                index = min(self.contacts + event.priority - 1, index)
            self.stack.insert(index, task)
            self.entries[event.task] = task.spec()
            return
        if event.task not in self.entries:
            raise TaskSpecError(f"no task named '{event.task}' to set")
        entry = dict(self.entries[event.task])  # absolute target: a task's spec()
        change = event.entry
        reference = data
        if "target" in change or "offset" in change:
            entry.pop("target", None)
            if change.get("target") == "initial":
                reference = self._data0  # neither target nor offset: its value at t = 0
            else:
                entry.update({k: change[k] for k in ("target", "offset") if k in change})
        entry.update({k: change[k] for k in ("point", "gain") if k in change})
        task = build_task(self.robot, entry, reference)
        index = next(i for i, t in enumerate(self.stack.tasks) if t.name == event.task)
        self.stack.tasks[index] = task
        self.entries[event.task] = task.spec()

    def _change_contact(self, event: Event, data: pin.Data) -> None:
        """``lift``: the contact task out of the top; ``land``: back at the top, holding the
        frame's current placement (``data``) with the gain it had."""
        names = [t.name for t in self.stack.tasks[: self.contacts]]
        if event.action == "lift":
            if event.task not in names:
                raise TaskSpecError(f"no contact '{event.task}' to lift")
            task = self.stack.tasks[names.index(event.task)]
            self._lifted[event.task] = task.gain
            self.stack.remove(event.task)
            self.entries.pop(event.task, None)
            self.contacts -= 1
            return
        if event.task not in self._lifted:
            raise TaskSpecError(f"'{event.task}' was not lifted, so it cannot land")
        frame = event.task.removeprefix("contact:")
        gain = self._lifted.pop(event.task)
        placement = data.oMf[self.robot.frame_id(frame)]
        task = PoseTask(self.robot, frame, placement, gain, name=event.task)
        self.stack.insert(self.contacts, task)
        self.entries[event.task] = task.spec()
        self.contacts += 1
