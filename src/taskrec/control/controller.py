"""The strict stack-of-tasks controller (eq. 2–4 of Hak, Mansard & Stasse, 2010).

Tasks are solved in priority order; each one acts only in the null space of all the tasks above it:

.. math::

    \\dot q_i = \\dot q_{i-1} + (J_i P_{i-1})^+ (\\dot e^*_i - J_i \\dot q_{i-1}),\\qquad
    P_i = P_{i-1} - (J_i P_{i-1})^+ (J_i P_{i-1}),\\qquad \\dot e^*_i = -\\lambda_i e_i

with :math:`\\dot q_0 = 0` and :math:`P_0 = I`. The projector is kept as an orthonormal basis
:math:`Z_i` of the null space of the augmented Jacobian, :math:`P_i = Z_i Z_i^T`: then
:math:`(J_i P_{i-1})^+ = Z_{i-1} (J_i Z_{i-1})^+`, an SVD of the small matrix :math:`J_i Z_{i-1}`
gives both the update and :math:`Z_i`, and a lower task can never leak into a higher one, whatever
the damping, because every increment lies in the span of :math:`Z_{i-1}`.

Robustness: the pseudo-inverse is exact for singular values above ``damping_threshold`` and
damped below it (variable damping that vanishes continuously at the threshold), so joint
velocities stay bounded through singularities and conflicting tasks; directions whose singular
value is below ``rank_tolerance`` are treated as not controllable by the task.

Joint limits are enforced, not merely reported: when a step would take a joint past a position
limit (or, optionally, past its velocity limit), the joint's velocity is clamped to reach the
limit exactly and the whole hierarchy is re-solved with the remaining joints (a top-priority
saturation, as in the saturation-in-the-null-space scheme), until no joint is violated.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.robot import Robot, position_limits
from taskrec.tasks.base import Task


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of the hierarchical solver.

    Attributes:
        rank_tolerance: Singular values of ``J_i Z_{i-1}`` below this are not controllable.
        damping: Damping ``μ0`` of the pseudo-inverse at a zero singular value.
        damping_threshold: Singular values at or above this (``ε``) are inverted exactly; below
            it the inverse is ``σ / (σ² + μ0² (1 - (σ/ε)²))``, which is continuous, vanishes at
            ``σ = 0`` and is bounded (:func:`damped_inverse_bound`). With the defaults
            (0.1 m/rad for a position row: a 10 cm lever arm) a joint velocity is at most 10 times
            the task velocity asked, which keeps a task driven into a singularity or a conflict
            from chattering (smaller damping lets the discrete-time loop chatter there, and the
            large steps then disturb even higher tasks through the curvature of their
            kinematics); singular values of ordinary motions are well above it.
        joint_limits: Enforce the model's position limits.
        velocity_limits: Also enforce the model's velocity limits (off by default: the reference
            behaviour ``ė* = -λ e`` is then reproduced exactly whenever it is feasible).
    """

    rank_tolerance: float = 1e-6
    damping: float = 0.1
    damping_threshold: float = 0.1
    joint_limits: bool = True
    velocity_limits: bool = False


def damped_inverse_singular_values(
    sigma: np.ndarray, damping: float, threshold: float
) -> np.ndarray:
    # Variable damping in the manner of Nakamura & Hanafusa (1986) / Maciejewski (1988).
    """Inverse of singular values with variable damping below ``threshold`` (see
    :class:`SolverSettings`); continuous in ``σ``, exact ``1/σ`` at and above the threshold."""
    sigma = np.asarray(sigma, dtype=float)
    if threshold <= 0:
        return np.divide(1.0, sigma, out=np.zeros_like(sigma), where=sigma > 0)
    mu2 = np.where(sigma < threshold, damping**2 * (1.0 - (sigma / threshold) ** 2), 0.0)
    denom = sigma**2 + mu2
    return np.divide(sigma, denom, out=np.zeros_like(sigma), where=denom > 0)


def damped_inverse_bound(damping: float, threshold: float) -> float:
    """The largest value :func:`damped_inverse_singular_values` takes, over all ``σ >= 0``."""
    if threshold <= 0:
        return np.inf
    if damping > 0 and damping**2 < threshold**2 / 2:
        # Interior maximum at σ = μ0 / sqrt(1 - μ0²/ε²).
        return 1.0 / (2.0 * damping * np.sqrt(1.0 - damping**2 / threshold**2))
    return 1.0 / threshold


def solve_hierarchy(
    jacobians: Sequence[np.ndarray],
    references: Sequence[np.ndarray],
    settings: SolverSettings = SolverSettings(),
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the strict hierarchy ``J_i q̇ = ė*_i``, ``i = 1..n`` in priority order.

    Args:
        jacobians: ``J_i``, each of shape ``(m_i, n)``.
        references: ``ė*_i``, each of shape ``(m_i,)``.
        settings: Pseudo-inverse settings.

    Returns:
        ``q̇`` of shape ``(n,)`` and ``Z`` of shape ``(n, r)``, an orthonormal basis of the null
        space left by all the tasks (``P_n = Z Zᵀ``).
    """
    if not jacobians:
        raise TaskSpecError("solve_hierarchy needs at least one task")
    n = jacobians[0].shape[1]
    qdot = np.zeros(n)
    basis = np.eye(n)
    for jac, ref in zip(jacobians, references, strict=True):
        if basis.shape[1] == 0:
            break
        reduced = jac @ basis
        u, sigma, vt = np.linalg.svd(reduced, full_matrices=True)
        inv = damped_inverse_singular_values(sigma, settings.damping, settings.damping_threshold)
        residual = ref - jac @ qdot
        k = len(sigma)
        qdot = qdot + basis @ (vt[:k].T @ (inv * (u[:, :k].T @ residual)))
        rank = int(np.count_nonzero(sigma > settings.rank_tolerance))
        basis = basis @ vt[rank:].T
    return qdot, basis


class StackOfTasks:
    """An ordered list of tasks (index 0 = highest priority) and the control law that runs it.

    ``velocity(q, dt)`` returns the joint velocity ``q̇`` (tangent space, ``(nv,)``) that makes
    every task follow ``ė = -λ e`` as far as the tasks above it allow, within the joint limits
    over a step of ``dt`` seconds.
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Iterable[Task] = (),
        settings: SolverSettings = SolverSettings(),
    ) -> None:
        self.robot = robot
        self.settings = settings
        self.tasks: list[Task] = []
        for task in tasks:
            self.push(task)
        lo, hi = position_limits(robot.model)
        self._bounded_q = np.flatnonzero(np.isfinite(lo))
        self._lower = lo[self._bounded_q]
        self._upper = hi[self._bounded_q]
        self._bounded_v = np.array(
            [_velocity_index(robot.model, int(i)) for i in self._bounded_q], dtype=np.intp
        )
        vmax = np.asarray(robot.model.velocityLimit, dtype=float)[self._bounded_v]
        self._vmax = np.where((vmax > 0) & np.isfinite(vmax), vmax, np.inf)

    def push(self, task: Task) -> None:
        """Add a task below all the current ones (lowest priority)."""
        self.insert(len(self.tasks), task)

    def insert(self, priority: int, task: Task) -> None:
        """Insert a task at a priority index (0 = top)."""
        if any(t.name == task.name for t in self.tasks):
            raise TaskSpecError(f"the stack already has a task named '{task.name}'")
        self.tasks.insert(priority, task)

    def remove(self, name: str) -> Task:
        """Remove the task of that name and return it."""
        for k, task in enumerate(self.tasks):
            if task.name == name:
                return self.tasks.pop(k)
        raise TaskSpecError(f"the stack has no task named '{name}'")

    def __getitem__(self, name: str) -> Task:
        for task in self.tasks:
            if task.name == name:
                return task
        raise TaskSpecError(f"the stack has no task named '{name}'")

    def __len__(self) -> int:
        return len(self.tasks)

    def errors(self, data: pin.Data) -> dict[str, np.ndarray]:
        """Every task's error at the kinematics in ``data``."""
        return {t.name: t.error(self.robot, data) for t in self.tasks}

    def velocity(self, q: np.ndarray, dt: float, data: pin.Data | None = None) -> np.ndarray:
        """Joint velocity ``q̇`` (``(nv,)``) at configuration ``q`` for a step of ``dt`` [s].

        Computes the kinematics of ``q`` in ``data`` (the robot's own data when None).
        """
        if not self.tasks:
            return np.zeros(self.robot.nv)
        data = self.robot.compute_kinematics(q, data)
        jacobians = [t.jacobian(self.robot, data) for t in self.tasks]
        references = [-t.gain * t.error(self.robot, data) for t in self.tasks]
        qdot, _ = solve_hierarchy(jacobians, references, self.settings)
        if self.settings.joint_limits:
            qdot = self._enforce_limits(q, dt, qdot, jacobians, references)
        return qdot

    def _enforce_limits(
        self,
        q: np.ndarray,
        dt: float,
        qdot: np.ndarray,
        jacobians: list[np.ndarray],
        references: list[np.ndarray],
    ) -> np.ndarray:
        if self._bounded_q.size == 0:
            return qdot
        current = q[self._bounded_q]
        vmin = (self._lower - current) / dt
        vmax = (self._upper - current) / dt
        if self.settings.velocity_limits:
            vmin = np.maximum(vmin, -self._vmax)
            vmax = np.minimum(vmax, self._vmax)
        vmin = np.minimum(vmin, vmax)  # a joint already outside its range is brought back in
        locked = np.zeros(self.robot.nv, dtype=bool)
        fixed = np.zeros(self.robot.nv)
        for _ in range(self._bounded_q.size):
            v = qdot[self._bounded_v]
            violated = ((v < vmin - 1e-12) | (v > vmax + 1e-12)) & ~locked[self._bounded_v]
            if not violated.any():
                break
            idx = self._bounded_v[violated]
            locked[idx] = True
            fixed[idx] = np.clip(v[violated], vmin[violated], vmax[violated])
            free = ~locked
            shifted = [
                r - j[:, locked] @ fixed[locked] for j, r in zip(jacobians, references, strict=True)
            ]
            qdot_free, _ = solve_hierarchy([j[:, free] for j in jacobians], shifted, self.settings)
            qdot = fixed.copy()
            qdot[free] = qdot_free
        return qdot


def _velocity_index(model: pin.Model, idx_q: int) -> int:
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if joint.idx_q == idx_q and joint.nq == 1:
            return joint.idx_v
    raise ValueError(f"no one-dof joint at configuration index {idx_q}")
