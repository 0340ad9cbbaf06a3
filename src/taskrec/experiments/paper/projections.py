"""Null-space projections of the paper's motions (fig. 3 and 7) and the hand paths (fig. 2).

The projections are computed as recognition computes them (:mod:`taskrec.recognition.projection`):
the null space starts as that of the contacts and of the joints sitting at a position limit (a
joint stopped at its limit by the controller moves no more, so its direction is constrained too),
then each task's Jacobian removes its row space (eq. 4).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from taskrec.experiments.paper.data import Experiment, ProjectedMotion
from taskrec.motion import Motion
from taskrec.recognition import projection as proj
from taskrec.recognition.candidates import check_candidates
from taskrec.recognition.constraints import prior_constraints
from taskrec.recognition.features import FeatureSeries, collect
from taskrec.recognition.gaze_fit import gaze_series
from taskrec.recognition.observation import limit_samples
from taskrec.recognition.result import RecognitionResult, RecognizedTask
from taskrec.robot import Robot, position_limits
from taskrec.velocity import joint_velocities


def limit_arrivals(robot: Robot, motion: Motion) -> dict[str, float]:
    """Joint name -> first time [s] it sits at a position limit, for the one-dof joints that
    start away from their limits and reach one during ``motion`` (noise-free)."""
    lower, upper = position_limits(robot.model)
    arrivals = {}
    for joint in robot.model.joints[1:]:
        if joint.nq != 1:
            continue
        q = motion.q[:, joint.idx_q]
        at_limit = (q <= lower[joint.idx_q] + 1e-9) | (q >= upper[joint.idx_q] - 1e-9)
        if at_limit.any() and not at_limit[0]:
            name = robot.model.names[joint.id]
            arrivals[name] = float(motion.t[np.argmax(at_limit)] - motion.t[0])
    return arrivals


def _project_successively(
    robot: Robot,
    motion: Motion,
    contacts: Sequence[str],
    series: Sequence[FeatureSeries],
) -> ProjectedMotion:
    """``‖P_i q̇(t)‖`` with ``P_0`` the null space of ``contacts`` and of the joints at a limit,
    and ``P_i`` that of ``P_{i-1}`` and ``series[i-1]``'s Jacobian (eq. 4)."""
    velocity = joint_velocities(robot, motion)
    _, paths = collect(robot, motion, [], list(contacts))
    limits = limit_samples(robot, motion, velocity)
    constraints, _ = prior_constraints(robot, len(motion), limits, list(contacts), paths)
    basis = proj.initial_basis(constraints, robot.nv, len(motion))
    bases = [basis]
    for item in series:
        basis = proj.reduce(basis, proj.row_space(item.jacobians, basis))
        bases.append(basis)
    total = proj.energy(velocity.weights, velocity.v)
    coords = [proj.coordinates(b, velocity.v) for b in bases]
    return ProjectedMotion(
        t=motion.t - motion.t[0],
        labels=["contacts and joint limits", *(f"+ {s.name}" for s in series)],
        norms=np.array([np.linalg.norm(u, axis=1) for u in coords]),
        noise_norms=np.array([np.sqrt(proj.noise_power(b, velocity.sigma_v)) for b in bases]),
        shares=np.array([proj.energy(velocity.weights, u) / total for u in coords]),
        noise_shares=np.array(
            [proj.noise_energy(velocity.weights, b, velocity.sigma_v) / total for b in bases]
        ),
        window=velocity.window,
    )


def position_series(robot: Robot, motion: Motion, frame: str) -> FeatureSeries:
    """The position feature of ``frame`` along ``motion``: ``values`` is the displacement from
    the start [m] ``(T, 3)``, ``initial`` the start (world axes)."""
    entries = check_candidates(robot, [{"kind": "position", "frames": [frame]}])
    (series,), _ = collect(robot, motion, entries, [])
    return series


def hand_positions(robot: Robot, motion: Motion, frame: str) -> np.ndarray:
    """World position of ``frame`` along ``motion`` [m], shape ``(T, 3)``."""
    series = position_series(robot, motion, frame)
    return series.values + np.asarray(series.initial)


def right_hand_projection(experiment: Experiment, motion: Motion) -> ProjectedMotion:
    """``motion`` projected into the null space of the stack file's contacts and of the right
    hand's position task (fig. 3)."""
    robot = experiment.robot
    series = position_series(robot, motion, "right_hand")
    return _project_successively(robot, motion, experiment.scenario.contacts, [series])


def _recognized_series(
    robot: Robot, motion: Motion, tasks: Sequence[RecognizedTask]
) -> list[FeatureSeries]:
    """Feature series of recognized tasks along ``motion`` (a gaze at its recognized point)."""
    entries = [task.candidate_entry() for task in tasks]
    plain = [entry for entry in entries if entry["kind"] != "gaze"]
    gaze_frames = [entry["frames"][0] for entry in entries if entry["kind"] == "gaze"]
    series, paths = collect(
        robot, motion, check_candidates(robot, plain) if plain else [], gaze_frames
    )
    by_name = {item.name: item for item in series}
    out = []
    for task, entry in zip(tasks, entries, strict=True):
        if entry["kind"] == "gaze":
            path = paths[entry["frames"][0]]
            out.append(gaze_series(entry, path, np.asarray(task.point, dtype=float)))
        else:
            out.append(by_name[task.name])
    return out


def recognized_projection(experiment: Experiment, result: RecognitionResult) -> ProjectedMotion:
    """The observed motion projected successively into the null spaces of the recognized tasks,
    in the order the selection loop pushed them (fig. 7)."""
    robot, motion = experiment.robot, experiment.observed
    series = _recognized_series(robot, motion, selection_order(result))
    return _project_successively(robot, motion, result.contacts, series)


def selection_order(result: RecognitionResult) -> list[RecognizedTask]:
    """The recognized tasks in the order the selection loop pushed them."""
    return sorted(result.tasks, key=lambda task: task.selected)
