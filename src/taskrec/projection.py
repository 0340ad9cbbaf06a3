"""Null-space projections of a motion, batched over time.

Every sample ``k`` has its own Jacobians, so every projector is a stack of matrices. The projector
``P_k`` onto the null space of the tasks selected so far is kept factored, never as an
``nv × nv`` matrix: ``P_k = Z_k Z_kᵀ`` with ``Z = Z0 (I - WᵀW)``, where

* ``Z0`` (``(T, nv, r)``) is an orthonormal basis of the null space of the prior constraints
  (contacts, joints at a limit), with zero columns where a sample has lost more dimensions
  than others (a joint reaching its limit at some instants only);
* ``W`` (``(T, K, r)``) stacks, for each selected task with Jacobian ``J``, an orthonormal basis
  ``V`` of the row space of ``J Z`` (the recursive projector of eq. 4,
  ``P_i = P_{i-1} - (J_i P_{i-1})^+ J_i P_{i-1}``, in the coordinates of ``Z0``). Each ``V`` is
  orthogonal to the rows before it, so the product of the ``(I - VᵀV)`` is ``I - WᵀW``.

Adding a task appends rows to ``W``; ``J Z = (J Z0) - ((J Z0) Wᵀ) W`` costs ``O(T m r K)``
with ``J Z0`` computed once per Jacobian, where the explicit ``Z`` cost ``O(T nv² m)`` per task.

Energies are time integrals ``∫ ‖·‖² dt`` computed as ``Σ_k w_k ‖·‖²`` with ``w_k = Δt_k``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Singular values of ``J Z`` at or below this are directions the task does not control.
RANK_TOLERANCE = 1e-6
#: Singular values above this share of the largest are read accurately from the Gram matrix.
WELL_CONDITIONED = 1e-3


@dataclass
class RowSpace:
    """Row space of ``J_k Z_k`` at every sample.

    Attributes:
        rows: Orthonormal rows in ``Z0`` coordinates, shape ``(T, m, r)``; rows of directions
            the task does not control are zero.
        left: The matching task-space directions ``U``, shape ``(T, m, m)``, zero likewise.
        values: The singular values in decreasing order, shape ``(T, m)``.
    """

    rows: np.ndarray
    left: np.ndarray
    values: np.ndarray


@dataclass(frozen=True, eq=False)
class NullSpace:
    """The null space ``Z = Z0 (I - WᵀW)`` at every sample (module doc).

    Attributes:
        base: ``Z0``, shape ``(T, nv, r)``.
        rows: ``W``, shape ``(T, K, r)`` (``K = 0`` for the prior constraints alone).
        cache: ``J Z0`` per Jacobian array (keyed by identity), shared by every null space
            grown from the same ``Z0``.
    """

    base: np.ndarray
    rows: np.ndarray
    cache: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)

    @property
    def samples(self) -> int:
        """Number of samples ``T``."""
        return int(self.base.shape[0])

    def reduced(self, jacobians: np.ndarray) -> np.ndarray:
        """``J Z0``, shape ``(T, m, r)``, computed once per Jacobian array."""
        entry = self.cache.get(id(jacobians))
        if entry is None or entry[0] is not jacobians:
            entry = (jacobians, jacobians @ self.base)
            self.cache[id(jacobians)] = entry
        return entry[1]

    def project(self, jacobians: np.ndarray) -> np.ndarray:
        """``J Z``, shape ``(T, m, r)``, for ``J`` of shape ``(T, m, nv)``."""
        reduced = self.reduced(jacobians)
        if self.rows.shape[1] == 0:
            return reduced
        return reduced - (reduced @ self.rows.transpose(0, 2, 1)) @ self.rows

    def ambient(self, x: np.ndarray) -> np.ndarray:
        """``x Z0ᵀ`` for rows ``x`` in ``Z0`` coordinates ``(T, m, r)``: shape ``(T, m, nv)``;
        for rows orthogonal to ``W`` (as those of :meth:`project`) it is ``x Zᵀ``."""
        return x @ self.base.transpose(0, 2, 1)

    def matrix(self) -> np.ndarray:
        """``Z`` itself, shape ``(T, nv, r)`` (for inspection: the algorithms never form it)."""
        if self.rows.shape[1] == 0:
            return np.array(self.base)
        return self.base - (self.base @ self.rows.transpose(0, 2, 1)) @ self.rows


def initial_basis(constraints: np.ndarray | None, nv: int, samples: int) -> NullSpace:
    """The null space of prior constraint rows ``(T, c, nv)`` (zero rows allowed); every
    direction when there are none."""
    if constraints is None or constraints.shape[1] == 0:
        return NullSpace(np.broadcast_to(np.eye(nv), (samples, nv, nv)), np.zeros((samples, 0, nv)))
    _, s, vt = np.linalg.svd(constraints, full_matrices=True)
    scale = np.maximum(1.0, s[:, :1])
    rank = np.count_nonzero(s > RANK_TOLERANCE * scale, axis=1)
    lowest = int(rank.min())
    base = vt[:, lowest:, :].transpose(0, 2, 1).copy()  # (T, nv, nv - lowest)
    # A sample of higher rank keeps only its own null-space columns.
    lost = np.arange(nv - lowest)[None, :] < (rank - lowest)[:, None]
    base[np.broadcast_to(lost[:, None, :], base.shape)] = 0.0
    return NullSpace(base, np.zeros((samples, 0, nv - lowest)))


def row_space(jacobians: np.ndarray, basis: NullSpace) -> RowSpace:
    """Row space of ``J_k Z_k`` for ``J`` ``(T, m, nv)``, ``m ≤ r``.

    It is read from the eigendecomposition of the small Gram matrix ``(J Z)(J Z)ᵀ = J P Jᵀ``
    (``m × m``), several times cheaper than the SVD of ``J Z``; samples where a kept singular
    value is below :data:`WELL_CONDITIONED` of the largest, where eigenvectors of the Gram
    matrix would lose the rows' orthonormality, use the SVD."""
    return row_space_of(basis.project(jacobians))


def row_space_of(product: np.ndarray) -> RowSpace:
    """:func:`row_space` of ``J Z`` already computed (``(T, m, r)``, :meth:`NullSpace.project`)."""
    eig, u = np.linalg.eigh(product @ product.transpose(0, 2, 1))
    s = np.sqrt(np.clip(eig[:, ::-1], 0.0, None))
    u = u[:, :, ::-1]
    scale = np.maximum(1.0, s[:, :1])
    keep = s > RANK_TOLERANCE * scale
    inverse = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    rows = (u.transpose(0, 2, 1) @ product) * inverse[:, :, None]
    left = u * keep[:, None, :]
    poor = np.any(keep & (s < WELL_CONDITIONED * scale), axis=1)
    if np.any(poor):
        uu, ss, vt = np.linalg.svd(product[poor], full_matrices=False)
        exact = (ss > RANK_TOLERANCE * np.maximum(1.0, ss[:, :1]))[:, :, None]
        m = product.shape[1]
        rows[poor], s[poor] = 0.0, 0.0
        rows[poor, : vt.shape[1]] = vt * exact
        left[poor] = 0.0
        left[poor, :, : uu.shape[2]] = uu * exact.transpose(0, 2, 1)
        s[poor, : min(m, ss.shape[1])] = ss
    return RowSpace(rows, left, s)


def reduce(basis: NullSpace, space: RowSpace) -> NullSpace:
    """``Z (I - VᵀV)``: the null space once the task of ``space`` is added."""
    return NullSpace(basis.base, np.concatenate([basis.rows, space.rows], axis=1), basis.cache)


def coordinates(basis: NullSpace, v: np.ndarray) -> np.ndarray:
    """``Zᵀ q̇`` at every sample, shape ``(T, r)``; ``‖Zᵀ q̇‖ = ‖P q̇‖``."""
    u = (v[:, None, :] @ basis.base)[:, 0, :]
    if basis.rows.shape[1] == 0:
        return u
    return u - ((basis.rows @ u[:, :, None]).transpose(0, 2, 1) @ basis.rows)[:, 0, :]


def energy(weights: np.ndarray, x: np.ndarray) -> float:
    """``Σ_k w_k ‖x_k‖²`` for ``x`` of shape ``(T, ...)``."""
    return float(np.sum(weights * np.sum(x.reshape(len(x), -1) ** 2, axis=1)))


def noise_power(basis: NullSpace, sigma_v: np.ndarray) -> np.ndarray:
    """Expected ``‖P_k n_k‖²`` at every sample, shape ``(T,)``, for velocity noise ``n`` of σ
    ``sigma_v`` per coordinate (shape ``(nv,)``, or ``(T, nv)`` when it varies in time):
    ``trace(diag(σ_k²) P_k)`` with ``P = Z0 Z0ᵀ - (Z0 Wᵀ)(Z0 Wᵀ)ᵀ``."""
    variance = np.broadcast_to(sigma_v**2, basis.base.shape[:2])
    power = np.einsum("tvr,tv->t", basis.base**2, variance)
    if basis.rows.shape[1] == 0:
        return power
    lifted = basis.base @ basis.rows.transpose(0, 2, 1)  # (T, nv, K)
    return power - np.einsum("tvk,tv->t", lifted**2, variance)


def noise_energy(weights: np.ndarray, basis: NullSpace, sigma_v: np.ndarray) -> float:
    """Expected ``∫ ‖P n‖² dt`` of velocity noise (see :func:`noise_power`)."""
    return float(np.sum(weights * noise_power(basis, sigma_v)))


def explained(
    weights: np.ndarray,
    basis: NullSpace,
    u: np.ndarray,
    space: RowSpace,
    sigma_v: np.ndarray,
) -> tuple[float, float]:
    """``(E, N)``: the remaining-motion energy a task with row space ``space`` would remove, and
    what velocity noise alone would make it remove."""
    part = (space.rows @ u[:, :, None])[:, :, 0]
    through = basis.ambient(space.rows)  # V Zᵀ (the rows are orthogonal to W), (T, m, nv)
    variance = np.broadcast_to(sigma_v**2, (basis.samples, through.shape[2]))
    noise = float(np.sum(weights * np.einsum("tmv,tv->t", through**2, variance)))
    return energy(weights, part), noise
