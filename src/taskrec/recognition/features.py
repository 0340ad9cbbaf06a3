"""Feature trajectories of candidate tasks along a motion, with their Jacobians.

For every candidate, recognition needs the trajectory of its feature and its Jacobian at every
sample. Both come from one pass over the motion: the kinematics of each sample are computed once
(:meth:`taskrec.robot.Robot.compute_kinematics`) and every candidate reads them.

The feature of a candidate is its task error with the target put at the initial value, so it
starts at 0 and lives in a vector space even for Lie-group features:

* vector features (position, com, relative_position, posture): ``s(q) - s(q_0)`` [m, rad];
* orientation: ``log3(R_0ᵀ R(q))`` [rad], pose: ``log6(M_0⁻¹ M(q))`` [m, rad], both in the
  frame's local axes at the start. Under the controller ``R(t) = R* exp(e_0 a(t))`` with ``a``
  decaying from 1 to 0, so ``log3(R_0ᵀ R(t)) = e_0 (a(t) - 1)`` decays exponentially too, and the
  fitted final value ``x3`` gives the target ``R* = R_0 exp3(x3)`` (``M* = M_0 exp6(x3)``);
* decoupled pose (TSID's): ``[p - p_0, log3(R_0ᵀ R)]``, the position's and the orientation's
  features side by side;
* gaze: the image-plane position ``(y/x, z/x)`` of a point that is itself fitted
  (:mod:`taskrec.recognition.gaze_fit`), so its series is built after that fit;
* frame (rows ``dims`` of ``log6(M*⁻¹ M)``): with a proper subset of the rows, the error decays
  as ``e_0 a(t)`` only in the axes of the true target ``M*``, and its Jacobian's row space
  depends on ``M*``; the target at the initial value would give neither. Like a gaze's point,
  ``M*`` is fitted first (:mod:`taskrec.recognition.frame_fit`), and the series is
  ``e(t) - e(0)`` at the fitted target (kept in :attr:`FeatureSeries.target`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.kinematics import FramePath, MotionKinematics, along_motion, placements_along
from taskrec.motion import Motion
from taskrec.recognition.candidates import Candidate
from taskrec.recognition.projection import TIME_BLOCK
from taskrec.robot import Robot
from taskrec.tasks import build_task
from taskrec.tasks.base import Task
from taskrec.tasks.frame import DEFAULT_ROWS as FRAME_ROWS


@dataclass
class FeatureSeries:
    """One candidate's feature along a motion.

    Attributes:
        candidate: The candidate (kind, frames or joints, dims, name).
        values: The feature (see the module doc), shape ``(T, m)``, ``values[0] = 0``.
        jacobians: ``∂values/∂q`` in the tangent space, shape ``(T, m, nv)``.
        initial: The task's value at ``q_0`` (vector, 3×3 rotation or ``pin.SE3``).
        sigma: Predicted standard deviation of each feature component due to encoder noise,
            shape ``(m,)``, in the feature's units.
        point: The gazed world point of a gaze candidate [m], shape ``(3,)``; None otherwise.
        target: The fitted target placement ``M*`` (``pin.SE3``, world ← target) of a frame
            candidate whose series is taken at it (:mod:`taskrec.recognition.frame_fit`);
            None otherwise.
        target_error: The error at the first sample at that target, ``e(0)``, shape ``(m,)``
            (the series is ``e - e(0)``); None otherwise.
    """

    candidate: Candidate
    values: np.ndarray
    jacobians: np.ndarray
    initial: Any
    sigma: np.ndarray = field(default_factory=lambda: np.zeros(0))
    point: np.ndarray | None = None
    target: Any = None
    target_error: np.ndarray | None = None

    @property
    def name(self) -> str:
        """The candidate's name (``position:right_hand``...)."""
        return self.candidate.name

    @property
    def kind(self) -> str:
        """The candidate's task kind (``position``, ``gaze``...)."""
        return self.candidate.kind

    @property
    def dim(self) -> int:
        """Number of feature components ``m``."""
        return int(self.values.shape[1])


def _task_entry(candidate: Candidate) -> dict[str, Any]:
    """A stack-file entry for a candidate: gain 1, target held at the initial value."""
    out = candidate.to_dict()
    del out["name"]
    out["gain"] = 1.0
    return out


@dataclass
class CandidateKinematics:
    """The candidate tasks of a motion and the kinematics of its samples, before their
    features are computed (so that the contacts can be found from the frame paths first, and
    the candidates on them left out).

    Attributes:
        kinematics: The frames' paths and the CoM along the motion.
        tasks: ``(candidate, task)`` of each non-gaze candidate, target at the initial value.
        initial: Each task's value at the first sample.
        frame_ids: The frame id of each name whose path was asked for.
    """

    kinematics: MotionKinematics
    tasks: list[tuple[Candidate, Task]]
    initial: list[Any]
    frame_ids: dict[str, int]

    def path(self, name: str) -> FramePath:
        """The path of a frame asked for by name."""
        return self.kinematics.frame(self.frame_ids[name])

    def candidate_path(self, robot: Robot, candidate: Candidate) -> FramePath:
        """The path of a one-frame candidate's frame (computed for its task)."""
        return self.kinematics.frame(robot.frame_id(candidate.frames[0]))

    def series(self, robot: Robot, keep: Callable[[Candidate], bool]) -> list[FeatureSeries]:
        """The feature series of the candidates that ``keep`` accepts, computed in blocks of
        samples whose temporaries stay in cache."""
        chosen = [k for k, (candidate, _) in enumerate(self.tasks) if keep(candidate)]
        n, nv = self.kinematics.samples, robot.nv
        dims = [self.tasks[k][1].dim for k in chosen]
        values = [np.empty((n, m)) for m in dims]
        jacobians = [np.empty((n, m, nv)) for m in dims]
        for start in range(0, n, TIME_BLOCK):
            block = slice(start, start + TIME_BLOCK)
            part = self.kinematics.block(block)
            for k, value, jacobian in zip(chosen, values, jacobians, strict=True):
                value[block], jacobian[block] = self.tasks[k][1].along(robot, part)
        return [
            FeatureSeries(self.tasks[k][0], value, jacobian, self.initial[k])
            for k, value, jacobian in zip(chosen, values, jacobians, strict=True)
        ]


def candidate_kinematics(
    robot: Robot,
    motion: Motion,
    candidates: list[Candidate],
    frames: list[str],
) -> CandidateKinematics:
    """The non-gaze ``candidates`` as tasks, and one pass of kinematics over the motion's
    samples (:func:`taskrec.kinematics.along_motion`) for their frames and ``frames``."""
    data = robot.model.createData()
    q = motion.q
    robot.compute_kinematics(q[0], data)
    tasks: list[tuple[Candidate, Task]] = []
    for candidate in candidates:
        if candidate.kind == "gaze":
            continue
        try:
            tasks.append((candidate, build_task(robot, _task_entry(candidate), data)))
        except TaskSpecError as exc:
            raise TaskSpecError(f"candidate '{candidate.name}': {exc}") from None
    frame_ids = {name: robot.frame_id(name) for name in frames}
    needed = {*frame_ids.values(), *(fid for _, task in tasks for fid in task.frame_ids)}
    kinematics = along_motion(robot, q, needed, any(task.reads_com for _, task in tasks))
    initial = [task.value(robot, data) for _, task in tasks]
    return CandidateKinematics(kinematics, tasks, initial, frame_ids)


def collect(
    robot: Robot,
    motion: Motion,
    candidates: list[Candidate],
    frames: list[str],
) -> tuple[list[FeatureSeries], dict[str, FramePath]]:
    """Feature series of the non-gaze ``candidates`` and the paths of ``frames`` (gaze and
    contact candidates), from one pass of kinematics over the motion's samples."""
    prepared = candidate_kinematics(robot, motion, candidates, frames)
    paths = {name: prepared.path(name) for name in frames}
    return prepared.series(robot, lambda candidate: True), paths


#: Samples per chunk of :func:`feature_values` (the chunk's placements are dropped after it).
VALUES_CHUNK = 4096


def feature_values(robot: Robot, motion: Motion, candidates: list[Candidate]) -> list[np.ndarray]:
    """The features of non-gaze, non-frame ``candidates`` at every sample of ``motion``, target
    at the first sample (module doc), shapes ``(T, m)``; from placements alone
    (:func:`taskrec.kinematics.placements_along`, no Jacobians), in chunks of
    :data:`VALUES_CHUNK` samples, so that memory stays bounded."""
    data = robot.model.createData()
    robot.compute_kinematics(motion.q[0], data)
    tasks = [build_task(robot, _task_entry(candidate), data) for candidate in candidates]
    needed = {fid for task in tasks for fid in task.frame_ids}
    com = any(task.reads_com for task in tasks)
    out = [np.empty((len(motion), task.dim)) for task in tasks]
    for start in range(0, len(motion), VALUES_CHUNK):
        chunk = slice(start, start + VALUES_CHUNK)
        kinematics = placements_along(robot, motion.q[chunk], needed, com)
        for task, values in zip(tasks, out, strict=True):
            values[chunk] = task.values_along(robot, kinematics)
    return out


def feature_noise(jacobians: np.ndarray, sigma_q: np.ndarray) -> np.ndarray:
    """Predicted noise σ of each feature component, shape ``(m,)``, from the Jacobians
    ``(T, m, nv)`` and the encoder noise per velocity coordinate ``(nv,)`` (time average)."""
    variance = np.einsum("tmv,v->tm", jacobians**2, sigma_q**2)
    return np.sqrt(variance.mean(axis=0))


def target_from_final(series: FeatureSeries, final: np.ndarray) -> Any:
    """The task target whose error would vanish at the feature value ``final`` (see module doc):
    a vector, a 3×3 rotation or a ``pin.SE3``.

    A frame candidate's series is ``e - e_0`` at its fitted target ``M*``: its error vanishes
    at ``final = -e_0``, which gives ``M*`` itself. Another ``final`` leaves the rows
    ``r = e_0 + final`` there, and the target is moved by them to first order,
    ``M* exp6(δ)`` with ``δ[dims] = r`` and 0 elsewhere (near convergence
    ``log6(exp6(-δ) X) ≈ log6(X) - δ``). A decoupled pose's series is
    ``[p - p_0, log3(R_0ᵀ R)]``: its target is ``(R_0 exp3(final[3:]), p_0 + final[:3])``."""
    kind = series.kind
    if kind == "orientation":
        return series.initial @ pin.exp3(final)
    if kind == "pose":
        return series.initial * pin.exp6(final)
    if kind == "pose_decoupled":
        initial, final = series.initial, np.asarray(final, dtype=float)
        return pin.SE3(initial.rotation @ pin.exp3(final[3:]), initial.translation + final[:3])
    if kind == "frame":
        target = series.target if series.target is not None else series.initial
        start = series.target_error if series.target_error is not None else 0.0
        rows = list(series.candidate.dims or FRAME_ROWS)
        left = np.zeros(6)
        left[rows] = start + np.asarray(final, dtype=float)
        return target * pin.exp6(left)
    return np.asarray(series.initial) + final


def target_json(kind: str, target: Any) -> Any:
    """A target in the stack-file format of its kind."""
    if target is None:
        return None
    if kind in ("pose", "pose_decoupled", "frame"):
        return {
            "translation": np.asarray(target.translation).tolist(),
            "rotation": np.asarray(target.rotation).tolist(),
        }
    return np.asarray(target).tolist()
