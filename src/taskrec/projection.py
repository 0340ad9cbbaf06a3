"""Null-space projections of a motion, batched over time.

Every sample ``k`` has its own Jacobians, so every projector is a stack of matrices. The projector
``P_k`` onto the null space of the tasks selected so far is kept as ``Z_k`` with
``P_k = Z_k Z_kᵀ``: ``Z`` starts as an orthonormal basis of the null space of the prior
constraints (contacts, joints at a limit) and each selected task with Jacobian ``J`` updates it as
``Z ← Z (I - VᵀV)``, where the rows of ``V`` are an orthonormal basis of the row space of ``J Z``
(the recursive projector of eq. 4, ``P_i = P_{i-1} - (J_i P_{i-1})^+ J_i P_{i-1}``, in the
coordinates of ``Z``). Columns are never dropped, so samples may lose different numbers of
dimensions (a joint reaching its limit at some instants only).

Energies are time integrals ``∫ ‖·‖² dt`` computed as ``Σ_k w_k ‖·‖²`` with ``w_k = Δt_k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Singular values of ``J Z`` at or below this are directions the task does not control.
RANK_TOLERANCE = 1e-6


@dataclass
class RowSpace:
    """Row space of ``J Z`` at every sample.

    Attributes:
        rows: Orthonormal rows in ``Z`` coordinates, shape ``(T, m, r)``; rows of directions the
            task does not control are zero.
        left: The matching task-space directions ``U``, shape ``(T, m, k)``, zero likewise.
        values: The singular values, shape ``(T, k)`` (``k = min(m, r)``).
    """

    rows: np.ndarray
    left: np.ndarray
    values: np.ndarray


def initial_basis(constraints: np.ndarray | None, nv: int, samples: int) -> np.ndarray:
    """Orthonormal null-space basis of prior constraint rows ``(T, c, nv)`` (zero rows allowed),
    shape ``(T, nv, nv)`` with zero columns for the constrained directions; the identity when
    there are no constraints."""
    eye = np.broadcast_to(np.eye(nv), (samples, nv, nv)).copy()
    if constraints is None or constraints.shape[1] == 0:
        return eye
    space = row_space(constraints, eye)
    return reduce(eye, space)


def row_space(jacobians: np.ndarray, basis: np.ndarray) -> RowSpace:
    """Row space of ``J_k Z_k`` for ``J`` ``(T, m, nv)`` and ``Z`` ``(T, nv, r)``."""
    product = jacobians @ basis
    u, s, vt = np.linalg.svd(product, full_matrices=False)
    scale = np.maximum(1.0, s[:, :1])
    keep = (s > RANK_TOLERANCE * scale)[:, :, None]
    return RowSpace(vt * keep, u * keep.transpose(0, 2, 1), s)


def reduce(basis: np.ndarray, space: RowSpace) -> np.ndarray:
    """``Z (I - VᵀV)``: the basis of the null space once the task of ``space`` is added."""
    rows = space.rows
    return basis - (basis @ rows.transpose(0, 2, 1)) @ rows


def coordinates(basis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``Zᵀ q̇`` at every sample, shape ``(T, r)``; ``‖Zᵀ q̇‖ = ‖P q̇‖``."""
    return (v[:, None, :] @ basis)[:, 0, :]


def energy(weights: np.ndarray, x: np.ndarray) -> float:
    """``Σ_k w_k ‖x_k‖²`` for ``x`` of shape ``(T, ...)``."""
    return float(np.sum(weights * np.sum(x.reshape(len(x), -1) ** 2, axis=1)))


def noise_power(basis: np.ndarray, sigma_v: np.ndarray) -> np.ndarray:
    """Expected ``‖P_k n_k‖²`` at every sample, shape ``(T,)``, for velocity noise ``n`` of σ
    ``sigma_v`` per coordinate (shape ``(nv,)``, or ``(T, nv)`` when it varies in time):
    ``trace(Z_kᵀ diag(σ_k²) Z_k)``."""
    variance = np.broadcast_to(sigma_v**2, basis.shape[:2])
    return np.einsum("tvr,tv->t", basis**2, variance)


def noise_energy(weights: np.ndarray, basis: np.ndarray, sigma_v: np.ndarray) -> float:
    """Expected ``∫ ‖P n‖² dt`` of velocity noise (see :func:`noise_power`)."""
    return float(np.sum(weights * noise_power(basis, sigma_v)))


def explained(
    weights: np.ndarray,
    basis: np.ndarray,
    u: np.ndarray,
    space: RowSpace,
    sigma_v: np.ndarray,
) -> tuple[float, float]:
    """``(E, N)``: the remaining-motion energy a task with row space ``space`` would remove, and
    what velocity noise alone would make it remove."""
    part = (space.rows @ u[:, :, None])[:, :, 0]
    through = space.rows @ basis.transpose(0, 2, 1)  # (T, m, nv)
    variance = np.broadcast_to(sigma_v**2, (len(basis), basis.shape[1]))
    noise = float(np.sum(weights * np.einsum("tmv,tv->t", through**2, variance)))
    return energy(weights, part), noise
