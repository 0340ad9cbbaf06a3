"""Explained energies: the share of the remaining motion a task's row space would remove, and
the share velocity noise alone would give it (:func:`explained` for a task whose row space is
known, :func:`shares` for many tasks at once from their Gram matrices ``J P Jᵀ``, with no
factorization where they are well conditioned); with the small batched linear algebra of those
Gram matrices (:func:`adjugate`, :func:`smallest_eigenvalue_bound`).

The null spaces and their coordinates are those of :mod:`taskrec.recognition.projection`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from taskrec.recognition.projection import (
    RANK_TOLERANCE,
    TIME_BLOCK,
    WELL_CONDITIONED,
    NullSpace,
    RowSpace,
    energy,
    noise_metric,
)


def adjugate(gram: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(adj(G), det(G))`` of each ``m × m`` matrix of ``gram`` (shape ``(..., m, m)``), so
    that ``G⁻¹ = adj(G) / det(G)``: by cofactors for ``m ≤ 3`` (elementwise over the batch,
    no per-matrix LAPACK call); for larger ``m`` by LU, as ``det(G) G⁻¹``, which is only
    computed where ``det(G) ≠ 0`` (the identity stands for it elsewhere)."""
    m = gram.shape[-1]
    if m == 1:
        return np.ones_like(gram), gram[..., 0, 0].copy()
    if m == 2:
        adj = np.empty_like(gram)
        adj[..., 0, 0], adj[..., 1, 1] = gram[..., 1, 1], gram[..., 0, 0]
        adj[..., 0, 1], adj[..., 1, 0] = -gram[..., 0, 1], -gram[..., 1, 0]
        return adj, gram[..., 0, 0] * gram[..., 1, 1] - gram[..., 0, 1] * gram[..., 1, 0]
    if m == 3:
        g = [[gram[..., i, j] for j in range(3)] for i in range(3)]
        adj = np.empty_like(gram)
        for i in range(3):
            for j in range(3):
                r0, r1 = [k for k in range(3) if k != j]  # cofactor of (j, i)
                c0, c1 = [k for k in range(3) if k != i]
                sign = 1.0 if (i + j) % 2 == 0 else -1.0
                adj[..., i, j] = sign * (g[r0][c0] * g[r1][c1] - g[r0][c1] * g[r1][c0])
        det = g[0][0] * adj[..., 0, 0] + g[0][1] * adj[..., 1, 0] + g[0][2] * adj[..., 2, 0]
        return adj, det
    det = np.linalg.det(gram)
    safe = np.where(np.abs(det) > 0, det, 1.0)
    return np.linalg.inv(np.where((np.abs(det) > 0)[..., None, None], gram, np.eye(m))) * (
        safe[..., None, None]
    ), det


def smallest_eigenvalue_bound(gram: np.ndarray, det: np.ndarray | None = None) -> np.ndarray:
    """A lower bound of the smallest eigenvalue of each symmetric positive semi-definite
    ``m × m`` matrix of ``gram`` (shape ``(..., m, m)``): ``det / ‖G‖_F^(m-1)``, since the
    other eigenvalues are at most ``‖G‖_F``. Cheap, and tight enough to tell a
    well-conditioned matrix from one that needs an eigendecomposition. ``det`` may be given."""
    m = gram.shape[-1]
    if m == 1:
        return gram[..., 0, 0]
    det = adjugate(gram)[1] if det is None else det
    size = np.sqrt(np.sum(gram**2, axis=(-2, -1)))
    scale = size ** (m - 1)
    # A zero matrix, or one so small that the power underflows, has no positive bound.
    return np.where(scale > 0, det / np.where(scale > 0, scale, 1.0), 0.0)


def shares(
    weights: np.ndarray,
    basis: NullSpace,
    u: np.ndarray,
    jacobians: Sequence[np.ndarray],
    sigma_v: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`explained` for several tasks at once, without their row spaces: arrays ``(E, N)``
    of shape ``(len(jacobians),)``.

    With ``A = J Z`` and ``b = A u``, the energy a task removes at a sample is ``bᵀ G⁺ b`` and
    the noise's ``trace(G⁺ A S Aᵀ)``, where ``G = A Aᵀ`` (``m × m``). Where ``G`` is provably
    well conditioned (:func:`smallest_eigenvalue_bound` above :data:`WELL_CONDITIONED`², so
    every direction is kept) ``G⁺ = G⁻¹ = adj(G) / det(G)`` (:func:`adjugate`); elsewhere it
    comes from the eigendecomposition, with the rank tolerance of :func:`row_space`. Tasks of
    the same size share one batched computation."""
    gains, noises = np.zeros(len(jacobians)), np.zeros(len(jacobians))
    metric = noise_metric(basis, sigma_v)
    reduced = [basis.reduced(jac) for jac in jacobians]
    sizes: dict[int, list[int]] = {}
    for i, jac in enumerate(jacobians):
        sizes.setdefault(jac.shape[1], []).append(i)
    for start in range(0, basis.samples, TIME_BLOCK):  # blocks that stay in cache
        block = slice(start, start + TIME_BLOCK)
        for members in sizes.values():
            gain, noise = _block_shares(
                [reduced[i][block] for i in members],
                basis.rows[block],
                u[block],
                metric[block],
            )
            gains[members] += np.sum(weights[block] * gain, axis=1)
            noises[members] += np.sum(weights[block] * noise, axis=1)
    return gains, noises


def _block_shares(
    reduced: list[np.ndarray], rows: np.ndarray, u: np.ndarray, metric: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per sample of a block, the energy and the noise of :func:`shares` for tasks of the same
    size with ``J Z0`` ``reduced`` (each ``(T, m, r)``), shape ``(n, T)`` each."""
    a = np.stack(reduced)  # (n, T, m, r)
    if rows.shape[1]:
        a = a - (a @ rows.transpose(0, 2, 1)) @ rows
    gram = a @ a.transpose(0, 1, 3, 2)
    part = a @ u[:, :, None]  # (n, T, m, 1)
    seen = (a @ metric) @ a.transpose(0, 1, 3, 2)  # A S Aᵀ, (n, T, m, m)
    size = np.sqrt(np.sum(gram**2, axis=(2, 3)))
    adj, det = adjugate(gram)
    bound = smallest_eigenvalue_bound(gram, det)
    well = bound > WELL_CONDITIONED**2 * np.maximum(1.0, size)
    inverse = adj / np.where(well, det, 1.0)[..., None, None]  # G⁻¹ where well
    gain = np.einsum("ntj,ntjk,ntk->nt", part[..., 0], inverse, part[..., 0])
    noise = np.einsum("ntjk,ntkj->nt", inverse, seen)
    poor = ~well
    if np.any(poor):
        eig, vectors = np.linalg.eigh(gram[poor])
        singular = np.sqrt(np.clip(eig, 0.0, None))
        keep = singular > RANK_TOLERANCE * np.maximum(1.0, singular[:, -1:])
        inverse = np.where(keep, 1.0 / np.where(keep, eig, 1.0), 0.0)  # (p, m)
        along = vectors.transpose(0, 2, 1)
        projected = (along @ part[poor])[..., 0]
        gain[poor] = np.sum(inverse * projected**2, axis=1)
        seen_along = np.einsum("pji,pjk,pki->pi", vectors, seen[poor], vectors)
        noise[poor] = np.sum(inverse * seen_along, axis=1)
    return gain, noise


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
    rows = space.rows  # orthogonal to W: their noise power is V S Vᵀ
    noise = np.einsum("tmr,tmr->t", rows @ noise_metric(basis, sigma_v), rows)
    return energy(weights, part), float(np.sum(weights * noise))
