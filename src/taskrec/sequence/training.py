"""Estimating a transition model's parameters from training sequences: the Markov chain's start
and transition probabilities by counts (:func:`estimate_transitions`), and each state's
Gaussian emission by the mean and variance of its segments' descriptors (:func:`state_moments`).
:meth:`taskrec.sequence.transitions.TransitionModel.fit` puts them together.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from taskrec.errors import TaskrecError

#: Dirichlet pseudo-count added to every start and transition count.
DEFAULT_PRIOR = 0.01
#: Variance floor [descriptor units², m² for hand displacements] of each Gaussian coordinate:
#: a standard deviation of 1 cm.
DEFAULT_MIN_VARIANCE = 1e-4


def estimate_transitions(
    sequences: Sequence[Sequence[str]],
    states: Sequence[str] | None = None,
    prior: float = DEFAULT_PRIOR,
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Start and transition probabilities of a Markov chain from state sequences.

    ``start[i] ∝ prior + #(sequences starting in i)`` and
    ``transitions[i, j] ∝ prior + #(i immediately followed by j)``, each row normalized.

    Args:
        sequences: State sequences (each non-empty), e.g. ``[["a", "b"], ["b", "b", "a"]]``.
        states: The states, in the order of the returned arrays; the sorted set of those in
            ``sequences`` when None. A label not among them is refused.
        prior: Pseudo-count (> 0, so that no transition has probability 0).

    Returns:
        ``(states, start, transitions)`` with ``start`` of shape ``(n,)`` and ``transitions`` of
        shape ``(n, n)`` (rows: from, columns: to).
    """
    if not sequences or any(len(s) == 0 for s in sequences):
        raise TaskrecError("no state sequences to estimate transitions from (empty corpus)")
    if not (math.isfinite(prior) and prior > 0):
        raise TaskrecError(f"the transition prior must be a positive count, got {prior!r}")
    names = sorted({s for seq in sequences for s in seq}) if states is None else list(states)
    if len(set(names)) != len(names) or not names:
        raise TaskrecError("states must be distinct and at least one")
    index = {name: i for i, name in enumerate(names)}
    n = len(names)
    start = np.full(n, float(prior))
    counts = np.full((n, n), float(prior))
    for seq in sequences:
        codes = [_code(index, label) for label in seq]
        start[codes[0]] += 1.0
        for a, b in itertools.pairwise(codes):
            counts[a, b] += 1.0
    return names, start / start.sum(), counts / counts.sum(axis=1, keepdims=True)


def _code(index: dict[str, int], label: str) -> int:
    try:
        return index[label]
    except (KeyError, TypeError):
        raise TaskrecError(f"unknown state {label!r} (known: {', '.join(index)})") from None


def training_descriptors(
    descriptors: Sequence[np.ndarray], states: Sequence[Sequence[str]], min_variance: float
) -> np.ndarray:
    """The training descriptors of all sequences stacked, shape ``(sum n_k, d)``, once checked:
    one array ``(n_k, d)`` per state sequence (length ``n_k``), all of the same ``d``, and a
    positive ``min_variance``; else a one-line :class:`TaskrecError`."""
    if not descriptors or len(descriptors) != len(states):
        raise TaskrecError(
            f"need as many descriptor arrays as state sequences, at least one "
            f"(got {len(descriptors)} and {len(states)})"
        )
    arrays = [np.atleast_2d(np.asarray(x, float)) for x in descriptors]
    dims = {a.shape[1] for a in arrays}
    if len(dims) != 1:
        raise TaskrecError(f"descriptors of different sizes: {sorted(dims)}")
    for a, s in zip(arrays, states, strict=True):
        if a.shape[0] != len(s):
            raise TaskrecError(f"{a.shape[0]} descriptors for {len(s)} states in a sequence")
    if not (math.isfinite(min_variance) and min_variance > 0):
        raise TaskrecError(f"min_variance must be > 0, got {min_variance!r}")
    return np.concatenate(arrays)


def state_moments(
    x: np.ndarray, labels: np.ndarray, states: Sequence[str], min_variance: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per state (in the order of ``states``), the mean and the per-coordinate variance
    (floored at ``min_variance``) of the descriptors ``x`` (shape ``(n, d)``) labelled with it
    (``labels``: shape ``(n,)``), and its share of the descriptors: shapes ``(m, d)``,
    ``(m, d)`` and ``(m,)``."""
    d = x.shape[1]
    means = np.empty((len(states), d))
    variances = np.empty((len(states), d))
    counts = np.empty(len(states))
    for i, name in enumerate(states):
        rows = x[labels == name]
        counts[i] = len(rows)
        means[i] = rows.mean(axis=0)
        variances[i] = np.maximum(rows.var(axis=0), min_variance)
    return means, variances, counts / counts.sum()
