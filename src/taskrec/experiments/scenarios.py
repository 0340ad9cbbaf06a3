"""Random stack-of-tasks scenarios on Talos: fair test cases for recognition.

A scenario is a motion of Talos from the ``half_sitting`` posture with both feet fixed as contacts
(:func:`taskrec.control.stackfile.contact_tasks`), produced by a random stack of 2 to 6 tasks below
the contacts. Each task is drawn from the robot's default candidate library
(:func:`taskrec.recognition.candidates.default_candidates`), which is what recognition chooses from,
so a scenario can in principle be recognized exactly. The draw, seeded by a ``numpy`` Generator:

* **Which tasks.** A kind (position, orientation, pose, com, relative_position, gaze, posture) is
  drawn uniformly among the kinds that still have an admissible candidate, then a candidate of
  that kind; the stack's priority order is a random permutation.
* **Gains.** Uniform in ``[0.5, 10]`` 1/s.
* **Targets**, small offsets from the initial value so that they are reachable: hands 5–25 cm,
  elbows 3–10 cm, head and torso 2–5 cm (random direction); orientations 0.1–0.4 rad about a
  random axis (a pose combines both); centre of mass 1–3 cm in the ground plane (well inside the
  support polygon of the feet, which reaches about 10 cm around it) and, for the 3-D candidate,
  1–3 cm up or down; relative position of the hands 5–20 cm; posture 0.1–0.3 rad per joint (the
  sign chosen to stay inside the limits); gaze at a point 1–3 m away, 0.1–0.4 rad off the head's
  initial optical axis.
* **Holds.** Each task except a gaze holds its initial value (no offset) with probability
  ``hold_probability``; at least one task moves.

Excluded combinations (:func:`~taskrec.experiments.scenario_draws.exclusion`), each because no
motion could tell it from another stack of candidates, so that a recognition "error" on it would not
be one:

* *A task on a foot* (position or pose of a foot, relative position of the feet): the feet are
  contacts, which recognition removes first; a task on them cannot move.
* *Two candidates over the same frame* (position and pose of the right hand, orientation and gaze
  of the head, ...): their Jacobian rows together span the rows of the frame's pose (or of the
  bigger one alone), so another candidate set explains the same joint velocities and only the
  temporal model could separate them, not at all when the gains are close.
* *A relative position of the hands with a position or pose of one hand*: ``p_R - p_L`` and
  ``p_L`` span the same rows as the two hand positions.
* *Both centre-of-mass candidates*: the rows of ``com[xy]`` are rows of ``com``.
* *Two of torso orientation, head orientation and neck posture*: the head turns with the torso
  and the two neck joints (``ω_head = ω_torso + neck axes · q̇_neck``), so any two of the three span
  exactly the rows of any other two.

A drawn scenario is simulated (dt = 5 ms, 4 s by default) and kept only when it is a fair test
(:func:`~taskrec.experiments.scenario_checks.rejection`); otherwise it is drawn again. It is
rejected when

* a joint comes within ``LIMIT_MARGIN`` (0.01 rad) of a position limit while moving (the
  controller then clamps it, and recognition takes the joint as a prior constraint);
* a contact drifts more than 1 mm or 1 mrad;
* the motion is tiny: a moving task's error shrinks by less than a third of its initial value
  (it is blocked by the tasks above it), or no joint moves by 0.02 rad;
* a hold does not hold (its error exceeds 1e-3 in its units: m, rad, or image-plane tangent),
  or holds nothing: simulated without it, its error would stay below 1e-2 (then the motion
  does not show it).

Optionally (``reject_damped``), a scenario is also rejected when the controller damps a moving task:
the smallest singular value of ``J_i P_{i-1}`` drops below the solver's damping threshold (0.1,
:class:`taskrec.control.controller.SolverSettings`) somewhere along the motion, so the task does not
follow ``ė = -λ e`` exactly there. This happens often on Talos with both feet fixed: the torso's
position and the 3-D centre of mass move only through the legs' closed chain, and a task low in the
stack keeps few directions. By default such scenarios are kept (they are motions of the project's
own controller); :attr:`RandomScenario.conditioning` tells which tasks are damped."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskrec.control.controller import StackOfTasks
from taskrec.control.simulate import simulate
from taskrec.errors import TaskrecError
from taskrec.experiments.scenario_checks import (
    CONTACTS,
    build_stack,
    damped,
    rejection,
    task_conditioning,
)
from taskrec.experiments.scenario_draws import draw_candidates, draw_entry, draw_holds, exclusion
from taskrec.motion import Motion
from taskrec.recognition.candidates import default_candidates
from taskrec.robot import Robot

#: Initial posture.
POSTURE = "half_sitting"
#: Control period [s] and duration [s] of a scenario.
DT = 0.005
DURATION = 4.0
#: Number of tasks below the contacts, inclusive range.
TASK_COUNT = (2, 6)
#: Chance that a task (other than a gaze) holds its initial value.
HOLD_PROBABILITY = 0.25
#: Draws tried before giving up.
MAX_ATTEMPTS = 200


@dataclass
class RandomScenario:
    """A drawn and accepted scenario.

    Attributes:
        entries: Stack-file task entries in priority order (highest first, below the contacts),
            each with ``name`` (the candidate's), ``kind``, ``frames``/``joints``, ``dims``,
            ``gain`` [1/s] and ``offset`` (or ``point`` for a gaze; neither for a hold).
        holds: For each entry, True when it holds its initial value.
        targets: For each entry, the built task's absolute spec (:meth:`Task.spec`): ``target``
            in the task's units (position: world point [m]; orientation: 3×3 rotation; pose:
            ``{translation, rotation}``; com and relative position on ``dims`` [m]; posture [rad])
            or ``point`` [m] for a gaze.
        q0: Initial configuration, shape ``(nq,)``.
        dt: Control period [s].
        duration: Length of the motion [s].
        motion: The simulated, noise-free motion.
        contacts: Frames kept fixed.
        attempts: Draws it took (rejected ones included).
        rejections: Why the rejected draws were rejected: reason -> count.
        conditioning: Per task, the smallest singular value of ``J_i P_{i-1}`` over the motion
            (above the solver's rank tolerance; below 0.1 the controller damps the task, so it
            does not follow ``ė = -λ e`` exactly there).
    """

    entries: list[dict[str, Any]]
    holds: list[bool]
    targets: list[dict[str, Any]]
    q0: np.ndarray
    dt: float
    duration: float
    motion: Motion
    contacts: tuple[str, ...] = CONTACTS
    attempts: int = 1
    rejections: dict[str, int] = field(default_factory=dict)
    conditioning: dict[str, float] = field(default_factory=dict)

    def build_stack(
        self, robot: Robot, q0: np.ndarray | None = None, dt: float | None = None
    ) -> StackOfTasks:
        """The controller of this scenario: contacts, then the tasks in priority order.

        Args:
            robot: Talos (as loaded by :func:`taskrec.load_robot`).
            q0: Configuration the offsets are relative to, shape ``(nq,)`` (the scenario's own
                when None).
            dt: Control period [s] (sets the contacts' gain; the scenario's own when None).
        """
        return build_stack(
            robot,
            self.entries,
            self.q0 if q0 is None else q0,
            self.dt if dt is None else dt,
            self.contacts,
        )

    @property
    def moving_entries(self) -> list[dict[str, Any]]:
        """The entries that move (not holds), in priority order."""
        return [e for e, hold in zip(self.entries, self.holds, strict=True) if not hold]

    def stack_file(self) -> dict[str, Any]:
        """The scenario as stack-file content (:func:`taskrec.stackfile.scenario_from_dict`)."""
        return {
            "robot": "talos",
            "posture": POSTURE,
            "dt": self.dt,
            "duration": self.duration,
            "contacts": list(self.contacts),
            "tasks": [dict(e) for e in self.entries],
        }


def scenario_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of scenario ``index`` of a seeded series: independent of the others, so a
    scenario is the same whichever others are drawn, and in whatever order."""
    return np.random.default_rng(np.random.SeedSequence([seed, index]))


#: Kinds of the default library that are drawn: the scenarios' own, fixed, so that a candidate
#: added to the library for another controller's convention leaves every draw as it was.
DRAWN_KINDS = ("position", "orientation", "pose", "com", "relative_position", "gaze", "posture")


def _library(robot: Robot) -> list[dict[str, Any]]:
    """The robot's default candidates of :data:`DRAWN_KINDS` as stack-file style entries (the
    drawn tasks' base)."""
    candidates = default_candidates(robot)
    return [c.to_dict() for c in candidates if c.kind in DRAWN_KINDS]


def _task_count(rng: np.random.Generator, n_tasks: int | None) -> int:
    """``n_tasks``, or a count drawn uniformly in :data:`TASK_COUNT` when None."""
    if n_tasks is not None:
        return n_tasks
    return int(rng.integers(TASK_COUNT[0], TASK_COUNT[1] + 1))


def random_scenario(
    robot: Robot,
    rng: np.random.Generator,
    n_tasks: int | None = None,
    dt: float = DT,
    duration: float = DURATION,
    hold_probability: float = HOLD_PROBABILITY,
    max_attempts: int = MAX_ATTEMPTS,
    reject_damped: bool = False,
    keep_limits: bool = False,
) -> RandomScenario:
    """Draw stacks until one is a fair test (module doc), and return it with its motion.

    Args:
        robot: Talos, as loaded by ``taskrec.load_robot("talos")``.
        rng: The random generator (the draw is reproducible given its state).
        n_tasks: Number of tasks below the contacts; uniform in 2–6 when None (per draw).
        dt: Control period [s].
        duration: Length of the motion [s].
        hold_probability: Chance that a task other than a gaze holds its initial value.
        max_attempts: Draws tried before raising :class:`TaskrecError`.
        reject_damped: Also reject a draw where the controller damps a moving task (module doc).
        keep_limits: Keep a draw whose motion reaches a joint limit (scored as it comes, the
            clamped joint a prior constraint where it is) instead of drawing again.
    """
    if n_tasks is not None and not TASK_COUNT[0] <= n_tasks <= TASK_COUNT[1]:
        raise TaskrecError(f"n_tasks must be in {TASK_COUNT[0]}..{TASK_COUNT[1]}, got {n_tasks}")
    q0 = robot.posture(POSTURE)
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    pool = [c for c in _library(robot) if exclusion([c]) is None]
    rejections: Counter[str] = Counter()
    for attempt in range(1, max_attempts + 1):
        candidates = draw_candidates(pool, rng, _task_count(rng, n_tasks))
        holds = draw_holds(candidates, rng, hold_probability)
        entries = [
            draw_entry(robot, c, rng, q0, data0, hold)
            for c, hold in zip(candidates, holds, strict=True)
        ]
        stack = build_stack(robot, entries, q0, dt)
        motion = simulate(robot, q0, stack, dt, duration)
        reason = rejection(robot, entries, holds, stack, motion, keep_limits)
        conditioning = {} if reason else task_conditioning(robot, stack, motion)
        if reason is None and reject_damped and damped(entries, holds, conditioning):
            reason = "damped task"
        if reason is not None:
            rejections[reason] += 1
            continue
        return RandomScenario(
            entries=entries,
            holds=holds,
            targets=[task.spec() for task in stack.tasks[len(CONTACTS) :]],
            q0=q0,
            dt=dt,
            duration=duration,
            motion=motion,
            attempts=attempt,
            rejections=dict(rejections),
            conditioning=conditioning,
        )
    raise TaskrecError(f"no fair scenario in {max_attempts} draws (rejections: {dict(rejections)})")
