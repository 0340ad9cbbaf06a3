"""Random stack-of-tasks scenarios on Talos: fair test cases for recognition.

A scenario is a motion of Talos from the ``half_sitting`` posture with both feet fixed as contacts
(:func:`taskrec.stackfile.contact_tasks`), produced by a random stack of 2 to 6 tasks below the
contacts. Each task is drawn from the robot's default candidate library
(:func:`taskrec.candidates.default_candidates`), which is what recognition chooses from, so a
scenario can in principle be recognized exactly. The draw, seeded by a ``numpy`` Generator:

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

Excluded combinations (:func:`exclusion`), each because no motion could tell it from another
stack of candidates, so that a recognition "error" on it would not be one:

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
(:func:`rejection`); otherwise it is drawn again. It is rejected when

* a joint comes within ``LIMIT_MARGIN`` (0.01 rad) of a position limit while moving (the
  controller then clamps it, and recognition takes the joint as a prior constraint);
* a contact drifts more than 1 mm or 1 mrad;
* the motion is tiny: a moving task's error shrinks by less than a third of its initial value
  (it is blocked by the tasks above it), or no joint moves by 0.02 rad;
* a hold does not hold (its error exceeds 1e-3 in its units: m, rad, or image-plane tangent),
  or holds nothing: simulated without it, its error would stay below 1e-2 (then the motion
  does not show it).

Optionally (``reject_damped``), a scenario is also rejected when the controller damps a moving
task: the smallest singular value of ``J_i P_{i-1}`` drops below the solver's damping threshold
(0.1, :class:`taskrec.controller.SolverSettings`) somewhere along the motion, so the task does not
follow ``ė = -λ e`` exactly there. This happens often on Talos with both feet fixed: the torso's
position and the 3-D centre of mass move only through the legs' closed chain, and a task low in
the stack keeps few directions. By default such scenarios are kept (they are motions of the
project's own controller); :attr:`RandomScenario.conditioning` tells which tasks are damped.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.control.controller import SolverSettings, StackOfTasks
from taskrec.control.simulate import check_gains, simulate, task_errors
from taskrec.control.stackfile import DEFAULT_CONTACT_GAIN, contact_tasks
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.recognition.candidates import default_candidates
from taskrec.robot import Robot, position_limits
from taskrec.tasks import build_task

#: Frames kept fixed on the ground.
CONTACTS = ("left_foot", "right_foot")
#: Initial posture.
POSTURE = "half_sitting"
#: Control period [s] and duration [s] of a scenario.
DT = 0.005
DURATION = 4.0
#: Number of tasks below the contacts, inclusive range.
TASK_COUNT = (2, 6)
#: Gains [1/s], uniform.
GAIN_RANGE = (0.5, 10.0)
#: Chance that a task (other than a gaze) holds its initial value.
HOLD_PROBABILITY = 0.25

#: Size of a position offset [m] per frame alias.
TRANSLATION_RANGE = {
    "right_hand": (0.05, 0.25),
    "left_hand": (0.05, 0.25),
    "right_elbow": (0.03, 0.10),
    "left_elbow": (0.03, 0.10),
    "head": (0.02, 0.05),
    "torso": (0.02, 0.05),
}
#: Rotation angle [rad] of an orientation offset.
ROTATION_RANGE = (0.1, 0.4)
#: Ground-plane [m] and vertical [m] centre-of-mass offsets.
COM_XY_RANGE = (0.01, 0.03)
COM_Z_RANGE = (0.01, 0.03)
#: Change of the hands' relative position [m].
RELATIVE_RANGE = (0.05, 0.20)
#: Change of each posture joint [rad].
POSTURE_RANGE = (0.1, 0.3)
#: Gazed point: distance from the head [m] and angle off its initial optical axis [rad].
GAZE_DISTANCE_RANGE = (1.0, 3.0)
GAZE_ANGLE_RANGE = (0.1, 0.4)

#: Closest a moving joint may come to a position limit [rad].
LIMIT_MARGIN = 0.01
#: Largest contact drift: translation [m] and rotation [rad].
CONTACT_DRIFT = 1e-3
#: Least share of its initial error a moving task must remove.
MIN_PROGRESS = 1.0 / 3.0
#: Least travel [rad] of the joint that moves most.
MIN_JOINT_TRAVEL = 0.02
#: Largest error of a hold along the motion (units of its error: m, rad, tangent).
HOLD_TOLERANCE = 1e-3
#: Least error a hold's feature would reach without the hold (same units).
HOLD_EFFECT = 1e-2
#: Draws tried before giving up.
MAX_ATTEMPTS = 200

_SINGLE_FRAME_KINDS = frozenset({"position", "orientation", "pose", "gaze"})
_POSITION_KINDS = frozenset({"position", "pose"})
#: Candidates of which any two span the rows of any other two (module doc).
_NECK_GROUP = frozenset({"orientation:torso", "orientation:head", "posture:neck"})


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


def build_stack(
    robot: Robot,
    entries: Sequence[dict[str, Any]],
    q0: np.ndarray,
    dt: float,
    contacts: Sequence[str] = CONTACTS,
) -> StackOfTasks:
    """Contacts held at their placement in ``q0`` (gain ``min(50, 0.5/dt)`` 1/s), then the tasks
    of ``entries`` in order; offsets are relative to their values at ``q0`` (shape ``(nq,)``)."""
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    gain = min(DEFAULT_CONTACT_GAIN, 0.5 / dt)
    stack = StackOfTasks(robot, contact_tasks(robot, data0, list(contacts), gain))
    for entry in entries:
        stack.push(build_task(robot, entry, data0))
    check_gains(stack, dt)
    return stack


def scenario_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of scenario ``index`` of a seeded series: independent of the others, so a
    scenario is the same whichever others are drawn, and in whatever order."""
    return np.random.default_rng(np.random.SeedSequence([seed, index]))


def random_scenario(
    robot: Robot,
    rng: np.random.Generator,
    n_tasks: int | None = None,
    dt: float = DT,
    duration: float = DURATION,
    hold_probability: float = HOLD_PROBABILITY,
    max_attempts: int = MAX_ATTEMPTS,
    reject_damped: bool = False,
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
    """
    if n_tasks is not None and not TASK_COUNT[0] <= n_tasks <= TASK_COUNT[1]:
        raise TaskrecError(f"n_tasks must be in {TASK_COUNT[0]}..{TASK_COUNT[1]}, got {n_tasks}")
    q0 = robot.posture(POSTURE)
    data0 = robot.compute_kinematics(q0, robot.model.createData())
    pool = [c for c in default_candidates(robot) if exclusion([c]) is None]
    rejections: Counter[str] = Counter()
    for attempt in range(1, max_attempts + 1):
        count = (
            n_tasks if n_tasks is not None else int(rng.integers(TASK_COUNT[0], TASK_COUNT[1] + 1))
        )
        candidates = draw_candidates(pool, rng, count)
        holds = draw_holds(candidates, rng, hold_probability)
        entries = [
            draw_entry(robot, c, rng, q0, data0, hold)
            for c, hold in zip(candidates, holds, strict=True)
        ]
        stack = build_stack(robot, entries, q0, dt)
        motion = simulate(robot, q0, stack, dt, duration)
        reason = rejection(robot, entries, holds, stack, motion)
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


# --- drawing -----------------------------------------------------------------------------------


def exclusion(entries: Sequence[dict[str, Any]], contacts: Sequence[str] = CONTACTS) -> str | None:
    """Why a set of task entries is inherently ambiguous (module doc), or None when it is not."""
    names = [str(e["name"]) for e in entries]
    if len(set(names)) != len(names):
        return "the same candidate twice"
    for entry in entries:
        if set(entry.get("frames", [])) & set(contacts):
            return f"{entry['name']} acts on a contact"
    for a, b in combinations(entries, 2):
        reason = _pair_exclusion(a, b)
        if reason is not None:
            return reason
    neck = sorted(_NECK_GROUP & set(names))
    if len(neck) > 1:
        return f"{' and '.join(neck)} span the rows of the third of the neck group"
    return None


def _pair_exclusion(a: dict[str, Any], b: dict[str, Any]) -> str | None:
    kinds = {a["kind"], b["kind"]}
    if kinds == {"com"}:
        return "both centre-of-mass candidates"
    if a["kind"] in _SINGLE_FRAME_KINDS and b["kind"] in _SINGLE_FRAME_KINDS:
        if a["frames"] == b["frames"]:
            return f"{a['name']} and {b['name']} are over the same frame"
    for rel, other in ((a, b), (b, a)):
        if rel["kind"] == "relative_position" and other["kind"] in _POSITION_KINDS:
            if other["frames"][0] in rel["frames"]:
                return f"{rel['name']} with {other['name']} spans two positions"
    return None


def draw_candidates(
    pool: Sequence[dict[str, Any]], rng: np.random.Generator, count: int
) -> list[dict[str, Any]]:
    """``count`` candidates of ``pool`` with no excluded combination, in a random priority
    order: each one of a kind drawn uniformly among the kinds still admissible."""
    chosen: list[dict[str, Any]] = []
    for _ in range(count):
        admissible = [c for c in pool if exclusion([*chosen, c]) is None]
        if not admissible:
            break
        kinds = sorted({c["kind"] for c in admissible})
        kind = kinds[int(rng.integers(len(kinds)))]
        of_kind = [c for c in admissible if c["kind"] == kind]
        chosen.append(of_kind[int(rng.integers(len(of_kind)))])
    return [chosen[i] for i in rng.permutation(len(chosen))]


def draw_holds(
    candidates: Sequence[dict[str, Any]], rng: np.random.Generator, probability: float
) -> list[bool]:
    """For each candidate, whether it holds its initial value; a gaze never does, and at least
    one task moves."""
    holds = [c["kind"] != "gaze" and bool(rng.random() < probability) for c in candidates]
    if all(holds):
        holds[int(rng.integers(len(holds)))] = False
    return holds


def draw_entry(
    robot: Robot,
    candidate: dict[str, Any],
    rng: np.random.Generator,
    q0: np.ndarray,
    data0: pin.Data,
    hold: bool,
) -> dict[str, Any]:
    """The stack-file entry of ``candidate`` with a random gain and target offset (module doc);
    ``data0`` holds the kinematics of ``q0`` (shape ``(nq,)``)."""
    entry = {
        k: candidate[k] for k in ("name", "kind", "frames", "joints", "dims") if k in candidate
    }
    entry["gain"] = float(rng.uniform(*GAIN_RANGE))
    kind = entry["kind"]
    if kind == "gaze":
        entry["point"] = gaze_point(robot, entry["frames"][0], rng, data0).tolist()
    elif not hold:
        entry["offset"] = _offset(robot, entry, rng, q0)
    return entry


def _offset(robot: Robot, entry: dict[str, Any], rng: np.random.Generator, q0: np.ndarray) -> Any:
    kind = entry["kind"]
    if kind == "position":
        shift = _vector(rng, 3, TRANSLATION_RANGE[entry["frames"][0]])
        return shift[list(entry.get("dims", [0, 1, 2]))].tolist()
    if kind == "orientation":
        return _vector(rng, 3, ROTATION_RANGE).tolist()
    if kind == "pose":
        return {
            "translation": _vector(rng, 3, TRANSLATION_RANGE[entry["frames"][0]]).tolist(),
            "rotation": _vector(rng, 3, ROTATION_RANGE).tolist(),
        }
    if kind == "com":
        shift = [*_vector(rng, 2, COM_XY_RANGE), _signed(rng, COM_Z_RANGE)]
        return [float(shift[d]) for d in entry.get("dims", [0, 1, 2])]
    if kind == "relative_position":
        return _vector(rng, 3, RELATIVE_RANGE)[list(entry.get("dims", [0, 1, 2]))].tolist()
    if kind == "posture":
        return posture_offset(robot, entry["joints"], rng, q0).tolist()
    raise TaskrecError(f"no offset for kind '{kind}'")


def _vector(rng: np.random.Generator, size: int, length: tuple[float, float]) -> np.ndarray:
    """A vector of random direction and length uniform in ``length``."""
    direction = rng.standard_normal(size)
    return direction / np.linalg.norm(direction) * rng.uniform(*length)


def _signed(rng: np.random.Generator, size: tuple[float, float]) -> float:
    return float(rng.choice([-1.0, 1.0]) * rng.uniform(*size))


def posture_offset(
    robot: Robot, joints: Sequence[str], rng: np.random.Generator, q0: np.ndarray
) -> np.ndarray:
    """Per joint, a change [rad] of size uniform in ``POSTURE_RANGE`` with a random sign,
    flipped when the target would come within ``LIMIT_MARGIN`` of a limit."""
    lower, upper = position_limits(robot.model)
    out = []
    for name in joints:
        iq = robot.model.joints[robot.joint_id(name)].idx_q
        step = _signed(rng, POSTURE_RANGE)
        if not lower[iq] + LIMIT_MARGIN <= q0[iq] + step <= upper[iq] - LIMIT_MARGIN:
            step = -step
        out.append(step)
    return np.array(out)


def gaze_point(robot: Robot, frame: str, rng: np.random.Generator, data0: pin.Data) -> np.ndarray:
    """A world point [m] at a distance in ``GAZE_DISTANCE_RANGE`` from ``frame``, at an angle in
    ``GAZE_ANGLE_RANGE`` off its initial optical axis (+x), in a random direction."""
    placement = data0.oMf[robot.frame_id(frame)]
    angle = rng.uniform(*GAZE_ANGLE_RANGE)
    side = rng.uniform(0.0, 2.0 * np.pi)
    local = np.array([np.cos(angle), np.sin(angle) * np.cos(side), np.sin(angle) * np.sin(side)])
    return placement.act(rng.uniform(*GAZE_DISTANCE_RANGE) * local)


# --- acceptance --------------------------------------------------------------------------------


def rejection(
    robot: Robot,
    entries: Sequence[dict[str, Any]],
    holds: Sequence[bool],
    stack: StackOfTasks,
    motion: Motion,
) -> str | None:
    """Why the simulated ``motion`` of ``stack`` (contacts, then ``entries``) is not a fair test
    (module doc), or None when it is."""
    if limit_hit(robot, motion):
        return "joint limit"
    errors = task_errors(robot, motion, stack)
    if contact_drift(errors, len(CONTACTS), stack) > CONTACT_DRIFT:
        return "contact drift"
    for entry, hold in zip(entries, holds, strict=True):
        error = errors[entry["name"]]
        if hold and float(np.linalg.norm(error, axis=1).max()) > HOLD_TOLERANCE:
            return "hold does not hold"
        if not hold and progress(error) < MIN_PROGRESS:
            return "blocked task"
    if joint_travel(robot, motion) < MIN_JOINT_TRAVEL:
        return "tiny motion"
    for i, hold in enumerate(holds):
        if hold and hold_effect(robot, entries, i, motion) < HOLD_EFFECT:
            return "hold without effect"
    return None


def limit_hit(robot: Robot, motion: Motion, margin: float = LIMIT_MARGIN) -> bool:
    """True when a joint comes within ``margin`` [rad, m] of a position limit while it has moved
    from its initial value (a joint resting at a limit, like Talos's grippers, is fine)."""
    lower, upper = position_limits(robot.model)
    bounded = np.isfinite(lower)
    q = motion.q[:, bounded]
    distance = np.minimum(q - lower[bounded], upper[bounded] - q)
    moved = np.abs(q - q[0]) > 1e-6
    return bool(np.any((distance < margin) & moved))


def contact_drift(errors: dict[str, np.ndarray], count: int, stack: StackOfTasks) -> float:
    """Largest error of the first ``count`` tasks of ``stack`` (the contacts' pose tasks), as the
    larger of its translation [m] and rotation [rad] parts."""
    drift = 0.0
    for task in stack.tasks[:count]:
        error = errors[task.name]
        drift = max(
            drift,
            float(np.linalg.norm(error[:, :3], axis=1).max()),
            float(np.linalg.norm(error[:, 3:], axis=1).max()),
        )
    return drift


def progress(error: np.ndarray) -> float:
    """Share of its initial error a task removed: ``‖e_0 - e_T‖ / ‖e_0‖`` (error ``(T, m)``)."""
    initial = float(np.linalg.norm(error[0]))
    if initial == 0.0:
        return 0.0
    return float(np.linalg.norm(error[0] - error[-1])) / initial


def joint_travel(robot: Robot, motion: Motion) -> float:
    """Largest displacement [rad, m] of an actuated joint from its initial value."""
    start = 6 if robot.has_free_flyer else 0
    travel = np.array([pin.difference(robot.model, motion.q[0], q)[start:] for q in motion.q])
    return float(np.abs(travel).max())


def hold_effect(
    robot: Robot, entries: Sequence[dict[str, Any]], index: int, motion: Motion
) -> float:
    """Largest error (its units) the hold ``entries[index]`` would reach if the stack ran
    without it, from the same start and for as long as ``motion``."""
    q0 = motion.q[0]
    others = [e for k, e in enumerate(entries) if k != index]
    stack = build_stack(robot, others, q0, motion.dt)
    without = simulate(robot, q0, stack, motion.dt, motion.t[-1] - motion.t[0])
    hold_only = build_stack(robot, [entries[index]], q0, motion.dt, contacts=())
    error = task_errors(robot, without, hold_only)[entries[index]["name"]]
    return float(np.linalg.norm(error, axis=1).max())


def damped(
    entries: Sequence[dict[str, Any]], holds: Sequence[bool], conditioning: dict[str, float]
) -> list[str]:
    """Names of the moving tasks whose smallest singular value in ``conditioning``
    (:func:`task_conditioning`) is below the controller's damping threshold."""
    threshold = SolverSettings().damping_threshold
    return [
        e["name"]
        for e, hold in zip(entries, holds, strict=True)
        if not hold and conditioning.get(e["name"], np.inf) < threshold
    ]


def task_conditioning(
    robot: Robot, stack: StackOfTasks, motion: Motion, stride: int = 10
) -> dict[str, float]:
    """Per task of ``stack``, the smallest singular value of ``J_i P_{i-1}`` (above the solver's
    rank tolerance) over every ``stride``-th sample of ``motion``; ``inf`` when the task has no
    free direction left."""
    tolerance = SolverSettings().rank_tolerance
    data = robot.model.createData()
    smallest = {task.name: np.inf for task in stack.tasks}
    for q in motion.q[::stride]:
        robot.compute_kinematics(q, data)
        basis = np.eye(robot.nv)
        for task in stack.tasks:
            if basis.shape[1] == 0:
                break
            _, sigma, vt = np.linalg.svd(task.jacobian(robot, data) @ basis, full_matrices=True)
            kept = sigma[sigma > tolerance]
            if kept.size:
                smallest[task.name] = min(smallest[task.name], float(kept.min()))
            basis = basis @ vt[kept.size :].T
    return smallest
