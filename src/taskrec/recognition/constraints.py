"""Step 2 of recognition (:mod:`taskrec.recognition.pipeline`): the prior constraints.

Contacts (given, or detected among the feet as frames that do not move,
:mod:`taskrec.recognition.contacts`) and joints sitting at a position limit are removed first:
the selection starts from the projector onto their null space (:class:`Problem`). The
kinematics of the candidates are computed in the same pass as the contacts' paths
(:func:`taskrec.recognition.features.candidate_kinematics`), and candidates whose frames are all
contacts are left out (a contact does not move).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from taskrec.errors import MotionError, StillMotionError, TaskrecError
from taskrec.kinematics import FramePath
from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.contacts import FrameMotion, frame_motion
from taskrec.recognition.features import CandidateKinematics, candidate_kinematics
from taskrec.recognition.observation import Observation
from taskrec.recognition.problem import UNDAMPED, Problem
from taskrec.recognition.settings import RecognitionSettings
from taskrec.robot import Robot
from taskrec.velocity import JointVelocity

#: Frame aliases checked as contacts when the user names none.
CONTACT_CANDIDATES = ("left_foot", "right_foot")


@dataclass
class PriorConstraints:
    """The prior constraints of a motion and what the later steps need of their pass.

    Attributes:
        contacts: The contacts found (as given or detected), in the order asked for.
        saturated: Names of the joints that reach a position limit.
        problem: The selection's problem, starting in the constraints' null space.
        kinematics: The candidates' tasks and the kinematics along the decision samples.
        paths: Paths of the contact candidates' and the gaze candidates' frames, by name.
        contact_frames: The contacts' frame names (aliases resolved).
        contact_motion: How far each contact moved during the motion, by name.
    """

    contacts: list[str]
    saturated: list[str]
    problem: Problem
    kinematics: CandidateKinematics
    paths: dict[str, FramePath]
    contact_frames: frozenset[str]
    contact_motion: dict[str, FrameMotion]

    def on_contacts(self, robot: Robot, candidate: Candidate) -> bool:
        """True for a candidate whose frames are all contacts (it cannot move)."""
        frames = candidate.frames
        return bool(frames) and all(robot.frame_name(f) in self.contact_frames for f in frames)


def constrain(
    robot: Robot,
    observed: Observation,
    library: list[Candidate],
    contacts: Sequence[str] | None,
    settings: RecognitionSettings,
) -> PriorConstraints:
    """The prior constraints of the observed motion (module doc): ``contacts`` checked to be
    fixed, or the fixed ones among the feet when None, and the joints at a limit."""
    frame_names = _contact_frames(robot, contacts)
    gaze_frames = [c.frames[0] for c in library if c.kind == "gaze"]
    path_frames = list(dict.fromkeys([*frame_names, *gaze_frames]))
    prepared = candidate_kinematics(robot, observed.motion, library, path_frames)
    paths = {name: prepared.path(name) for name in path_frames}
    motions = _contact_motions(contacts, frame_names, paths, observed.velocity, settings)
    found = list(motions)
    samples = len(observed.grid)
    constraints, saturated = prior_constraints(robot, samples, observed.at_limit, found, paths)
    problem = _problem(robot, observed.velocity, constraints, settings)
    contact_set = frozenset(robot.frame_name(f) for f in found)
    return PriorConstraints(found, saturated, problem, prepared, paths, contact_set, motions)


def _contact_frames(robot: Robot, contacts: Sequence[str] | None) -> list[str]:
    """The frames to check as contacts: the given ones (checked to exist, each once), or the
    robot's feet when None (none for a fixed-base robot)."""
    if contacts is None:
        if not robot.has_free_flyer:
            return []
        return [c for c in CONTACT_CANDIDATES if c in robot.aliases]
    if isinstance(contacts, str):
        raise TaskrecError("contacts must be a list of frame names, not a string")
    names = [str(c) for c in contacts]
    for name in names:
        robot.frame_name(name)
    if len(set(names)) != len(names):
        raise TaskrecError(f"a contact is listed twice: {names}")
    return names


def _contact_motions(
    contacts: Sequence[str] | None,
    frames: list[str],
    paths: dict[str, FramePath],
    velocity: JointVelocity,
    settings: RecognitionSettings,
) -> dict[str, FrameMotion]:
    """The contacts and how far each moved: the given ones, checked to be fixed (up to
    ``settings.contact_slip``), or the fixed ones among ``frames``."""
    found: dict[str, FrameMotion] = {}
    slip = settings.contact_slip if contacts is not None else 0.0
    for name in frames:
        measured = frame_motion(paths[name], velocity.sigma_q, slip)
        if measured.fixed:
            found[name] = measured
        elif contacts is not None:
            raise MotionError(
                f"contact '{name}' moves ({measured.displacement * 1e3:.1f} mm, "
                f"{measured.rotation:.3f} rad) during the motion; a contact must stay fixed "
                "(segment a motion whose contacts change: taskrec segment)"
            )
    return found


def prior_constraints(
    robot: Robot,
    samples: int,
    at_limit: dict[str, np.ndarray],
    contacts: list[str],
    paths: dict[str, FramePath],
) -> tuple[np.ndarray, list[str]]:
    """Rows of the prior constraints at every sample, shape ``(T, c, nv)``, and the names of the
    joints that reach a limit: the contacts' local Jacobians (from ``paths``), and a unit row for
    each joint of ``at_limit`` (:func:`taskrec.recognition.observation.limit_samples`, at the
    same ``samples``) where flagged."""
    n, nv = samples, robot.nv
    blocks = [paths[name].jacobians for name in contacts]
    rows = []
    for name, flags in at_limit.items():
        if not np.any(flags):
            continue
        row = np.zeros((n, 1, nv))
        row[flags, 0, robot.model.joints[robot.model.getJointId(name)].idx_v] = 1.0
        rows.append(row)
    if rows:
        blocks.append(np.concatenate(rows, axis=1))
    saturated = [name for name, flags in at_limit.items() if np.any(flags)]
    if not blocks:
        return np.zeros((n, 0, nv)), saturated
    return np.concatenate(blocks, axis=1), saturated


def _problem(
    robot: Robot, velocity: JointVelocity, constraints: np.ndarray, settings: RecognitionSettings
) -> Problem:
    """The selection's problem in the null space of ``constraints`` ``(T, c, nv)``; refuses a
    motion whose energy is within its noise."""
    v, weights = velocity.v, velocity.weights
    basis0 = proj.initial_basis(constraints, robot.nv, len(v))
    total = proj.energy(weights, v)
    variance = np.broadcast_to(velocity.sigma_v**2, v.shape)
    noise_total = float(np.sum(weights * np.sum(variance, axis=1)))
    if total <= settings.significance * noise_total or total < 1e-20:
        raise StillMotionError(
            "the motion does not move: its joint-velocity energy is within the encoder noise"
        )
    law = settings.controller if settings.controller is not None else UNDAMPED
    return Problem(
        v,
        weights,
        velocity.sigma_v,
        basis0,
        total,
        settings,
        noise_total,
        velocity.window,
        law,
        max_gain=1.0 / velocity.period,
    )
