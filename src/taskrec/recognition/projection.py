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

Energies are time integrals ``∫ ‖·‖² dt`` computed as ``Σ_k w_k ‖·‖²`` with ``w_k = Δt_k``. The
share of them a task would explain is in :mod:`taskrec.recognition.energy_shares`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

#: Singular values of ``J Z`` at or below this are directions the task does not control.
RANK_TOLERANCE = 1e-6
#: Samples per block of the batched computations over time, so that their temporaries stay in
#: cache on long motions (cost linear in the length).
TIME_BLOCK = 1024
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
        cache: Quantities of ``Z0`` and an array (``J Z0`` per Jacobian array, the
            coordinates of a velocity, the noise metric), shared by every null space grown
            from the same ``Z0`` (:meth:`shared`).
    """

    base: np.ndarray
    rows: np.ndarray
    cache: dict[object, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)

    @property
    def samples(self) -> int:
        """Number of samples ``T``."""
        return int(self.base.shape[0])

    def shared(
        self, kind: str, source: np.ndarray, compute: Callable[[], np.ndarray]
    ) -> np.ndarray:
        """``compute()``, a quantity of ``Z0`` and the array ``source``, computed once per
        ``kind`` and array and kept in :attr:`cache` (keyed by the array's identity; the entry
        keeps the array alive, so that the identity is not reused)."""
        key = (kind, id(source))
        entry = self.cache.get(key)
        if entry is None or entry[0] is not source:
            entry = (source, compute())
            self.cache[key] = entry
        return entry[1]

    def reduced(self, jacobians: np.ndarray) -> np.ndarray:
        """``J Z0``, shape ``(T, m, r)``, computed once per Jacobian array."""
        return self.shared("reduced", jacobians, lambda: jacobians @ self.base)

    def project(self, jacobians: np.ndarray) -> np.ndarray:
        """``J Z``, shape ``(T, m, r)``, for ``J`` of shape ``(T, m, nv)``."""
        reduced = self.reduced(jacobians)
        if self.rows.shape[1] == 0:
            return reduced
        return reduced - (reduced @ self.rows.transpose(0, 2, 1)) @ self.rows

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
    count = constraints.shape[1]
    eig = np.linalg.eigvalsh(constraints @ constraints.transpose(0, 2, 1))
    scale = np.maximum(1.0, np.sqrt(np.clip(eig[:, -1], 0.0, None)))
    if count < nv and np.all(eig[:, 0] > (WELL_CONDITIONED * scale) ** 2):
        # Full row rank at every sample (the usual contacts): the last columns of the complete
        # QR factorization of the constraints' transpose span their null space.
        base = np.empty((samples, nv, nv - count))
        for start in range(0, samples, TIME_BLOCK):
            block = slice(start, start + TIME_BLOCK)
            q, _ = np.linalg.qr(constraints[block].transpose(0, 2, 1), mode="complete")
            base[block] = q[:, :, count:]
        return NullSpace(base, np.zeros((samples, 0, nv - count)))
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
        uu, ss, vt = stacked_svd(product[poor])
        exact = (ss > RANK_TOLERANCE * np.maximum(1.0, ss[:, :1]))[:, :, None]
        m = product.shape[1]
        rows[poor], s[poor] = 0.0, 0.0
        rows[poor, : vt.shape[1]] = vt * exact
        left[poor] = 0.0
        left[poor, :, : uu.shape[2]] = uu * exact.transpose(0, 2, 1)
        s[poor, : min(m, ss.shape[1])] = ss
    return RowSpace(rows, left, s)


def stacked_svd(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(U, s, Vᵀ)``, the thin SVD of each matrix of ``matrices`` ``(T, m, n)``. NumPy's
    batched ``gesdd`` returns NaN vectors without an error where it does not converge (one
    sample of a 38 × 38 null-space basis of a random joint spline on Talos, entries down to
    1e-32): those samples are computed again by LAPACK's ``gesvd``, slower, which converges."""
    u, s, vt = np.linalg.svd(matrices, full_matrices=False)
    finite = np.isfinite(u).all(axis=(1, 2)) & np.isfinite(s).all(axis=1)
    failed = np.flatnonzero(~(finite & np.isfinite(vt).all(axis=(1, 2))))
    if len(failed):
        import scipy.linalg

        for k in failed:
            u[k], s[k], vt[k] = scipy.linalg.svd(
                matrices[k], full_matrices=False, lapack_driver="gesvd"
            )
    return u, s, vt


def reduce(basis: NullSpace, space: RowSpace) -> NullSpace:
    """``Z (I - VᵀV)``: the null space once the task of ``space`` is added."""
    return NullSpace(basis.base, np.concatenate([basis.rows, space.rows], axis=1), basis.cache)


def coordinates(basis: NullSpace, v: np.ndarray) -> np.ndarray:
    """``Zᵀ q̇`` at every sample, shape ``(T, r)``; ``‖Zᵀ q̇‖ = ‖P q̇‖``. ``Z0ᵀ q̇`` is computed
    once per velocity array and kept on the basis."""
    u = basis.shared("coordinates", v, lambda: (v[:, None, :] @ basis.base)[:, 0, :])
    if basis.rows.shape[1] == 0:
        return u
    return u - ((basis.rows @ u[:, :, None]).transpose(0, 2, 1) @ basis.rows)[:, 0, :]


def energy(weights: np.ndarray, x: np.ndarray) -> float:
    """``Σ_k w_k ‖x_k‖²`` for ``x`` of shape ``(T, ...)``."""
    return float(np.sum(weights * np.sum(x.reshape(len(x), -1) ** 2, axis=1)))


def noise_metric(basis: NullSpace, sigma_v: np.ndarray) -> np.ndarray:
    """``S = Z0ᵀ diag(σ²) Z0`` at every sample, shape ``(T, r, r)``: velocity noise of σ
    ``sigma_v`` per coordinate (``(nv,)``, or ``(T, nv)`` when it varies in time) seen in the
    coordinates of ``Z0``; a row ``x`` orthogonal to ``W`` sees the noise power ``x S xᵀ``.
    Cached on the basis per noise array."""

    def metric() -> np.ndarray:
        variance = np.broadcast_to(sigma_v**2, basis.base.shape[:2])
        return basis.base.transpose(0, 2, 1) @ (basis.base * variance[:, :, None])

    return basis.shared("noise", sigma_v, metric)


def noise_power(basis: NullSpace, sigma_v: np.ndarray) -> np.ndarray:
    """Expected ``‖P_k n_k‖²`` at every sample, shape ``(T,)``, for velocity noise ``n`` of σ
    ``sigma_v`` per coordinate (:func:`noise_metric`): ``trace(S) - trace(W S Wᵀ)``."""
    metric = noise_metric(basis, sigma_v)
    power = np.einsum("trr->t", metric)
    rows = basis.rows
    if rows.shape[1] == 0:
        return power
    for start in range(0, basis.samples, TIME_BLOCK):
        block = slice(start, start + TIME_BLOCK)
        power[block] -= np.einsum("tkr,tkr->t", rows[block] @ metric[block], rows[block])
    return power


def noise_energy(weights: np.ndarray, basis: NullSpace, sigma_v: np.ndarray) -> float:
    """Expected ``∫ ‖P n‖² dt`` of velocity noise (see :func:`noise_power`)."""
    return float(np.sum(weights * noise_power(basis, sigma_v)))
