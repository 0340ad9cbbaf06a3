"""What the selection works on: the motion's velocities, their weights and noise, the null space
of the prior constraints, and the significance thresholds (the last paragraph of
:mod:`taskrec.recognition.pipeline`), with a cache of the null spaces of task sets."""

from __future__ import annotations

import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar

import numpy as np

from taskrec.control.controller import SolverSettings
from taskrec.recognition import projection as proj
from taskrec.recognition.energy_shares import shares
from taskrec.recognition.features import FeatureSeries
from taskrec.recognition.settings import RecognitionSettings
from taskrec.velocity import SMOOTHING_ORDER

if TYPE_CHECKING:
    from taskrec.recognition.law import Consistency
    from taskrec.recognition.regularizer import PostureRegularizer, RegularizerTest


class HasSeries(Protocol):
    """Anything carrying a candidate's feature series (a
    :class:`taskrec.recognition.evidence.CandidateState`)."""

    @property
    def series(self) -> FeatureSeries:
        """The candidate's feature series."""
        ...


#: The law of a controller that inverts exactly (down to its rank tolerance): no damping.
UNDAMPED = SolverSettings(damping=0.0, damping_threshold=0.0)

#: ``(E, threshold, Z)`` of a set of tasks (:meth:`Problem.remaining`).
Remaining = tuple[float, float, proj.NullSpace]
#: A cached chain: the Jacobians it was built from, its null space, and its
#: :data:`Remaining` once asked for.
_Chain = tuple[tuple[np.ndarray, ...], proj.NullSpace, Remaining | None]


_Result = TypeVar("_Result")


@dataclass(frozen=True)
class _Memo(Generic[_Result]):
    """A test's result and weak references to the two objects it was computed for: the entry
    holds only while both live (an identity may be reused once an object is gone), and keeps
    neither alive (a long motion's null spaces are large)."""

    first: weakref.ref[Any]
    second: weakref.ref[Any]
    result: _Result

    def of(self, first: object, second: object) -> bool:
        """True when the entry was computed for ``first`` and ``second`` themselves."""
        return self.first() is first and self.second() is second


def memo(
    table: dict[Any, _Memo[_Result]],
    key: Any,
    first: object,
    second: object,
    compute: Callable[[], _Result],
) -> _Result:
    """The result kept in ``table`` under ``key`` for the objects ``first`` and ``second``
    (``key`` holds their identities), else ``compute()``, kept."""
    found = table.get(key)
    if found is not None and found.of(first, second):
        return found.result
    result = compute()
    table[key] = _Memo(weakref.ref(first), weakref.ref(second), result)
    return result


@dataclass
class Problem:
    """What the selection works on: velocities, weights, noise and the prior null space.

    Attributes:
        v: Joint velocities on the decision grid [rad/s], shape ``(T, nv)``.
        weights: Integration weights of the samples [s], shape ``(T,)``.
        sigma_v: Velocity noise σ per sample and coordinate [rad/s], shape ``(T, nv)``.
        basis0: Null space of the prior constraints (contacts, joints at a limit).
        total: ``E_0 = ∫‖q̇‖² dt`` within ``basis0``'s ambient space [rad²/s].
        settings: The thresholds.
        noise_total: What noise alone gives to ``total``.
        window: Savitzky–Golay window of the velocities (1: not smoothed).
        law: The damping law the controller-law test assumes
            (:mod:`taskrec.recognition.law`): the settings' ``controller`` when given, else
            undamped until :mod:`taskrec.recognition.damping` estimates another.
        max_gain: The fastest first-order gain [1/s] a law may have, ``1/Δt`` of the motion's
            sampling period: a faster one would correct more than the whole error between two
            samples, which no controller sampled at that rate runs and no sample can show.
        regularizer: The posture of every one-dof joint, whose invariant the motion left below
            the tasks is tested against (:mod:`taskrec.recognition.regularizer`); None: not
            tested.
        evidence_only: The selection pushes only candidates with evidence (explained by their
            model or by the law), never the best-fitted one without (the paper's last resort),
            and stops when none is left (:mod:`taskrec.recognition.second_order`).
    """

    v: np.ndarray
    weights: np.ndarray
    sigma_v: np.ndarray
    basis0: proj.NullSpace
    total: float
    settings: RecognitionSettings
    noise_total: float = 0.0
    window: int = 1
    law: SolverSettings = field(default_factory=lambda: UNDAMPED)
    max_gain: float = np.inf
    regularizer: PostureRegularizer | None = None
    evidence_only: bool = False
    #: Null spaces of task chains (:meth:`remaining`), keyed by their Jacobians' identities;
    #: each entry keeps those Jacobians alive, so that an identity is never reused.
    _chains: dict[tuple[int, ...], _Chain] = field(default_factory=dict, repr=False)
    #: Feature values smoothed like the velocities (:meth:`smoothed`), keyed by the identity
    #: of the values and the window; each entry keeps the values alive.
    _smoothed: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = field(
        default_factory=dict, repr=False
    )
    #: Controller-law tests (:func:`taskrec.recognition.law.consistency`) by the identities
    #: of the series and the null space, the law, :attr:`max_gain` and :attr:`window`
    #: (:func:`memo`).
    law_tests: dict[tuple[int, int, SolverSettings, float, int], _Memo[Consistency]] = field(
        default_factory=dict, init=False, repr=False
    )
    #: Regularizer tests (:func:`taskrec.recognition.regularizer.regularizer_test`) by the
    #: identities of the regularizer and the null space, and the order tested (:func:`memo`).
    regularizer_tests: dict[tuple[int, int, bool], _Memo[RegularizerTest]] = field(
        default_factory=dict, init=False, repr=False
    )
    #: The null spaces above each task of a priority order (:meth:`levels`), keyed by the
    #: Jacobians' identities in that order; each entry keeps those Jacobians alive.
    _levels: dict[tuple[int, ...], tuple[tuple[np.ndarray, ...], list[proj.NullSpace]]] = field(
        default_factory=dict, init=False, repr=False
    )

    def smoothed(self, values: np.ndarray) -> np.ndarray:
        """``values`` ``(T, m)`` through the Savitzky–Golay filter of the velocities
        (:mod:`taskrec.velocity`, window :attr:`window`), so that a law ``J q̇ = -λ f + c``
        holds between the smoothed velocity and the equally smoothed feature (the filter is
        linear and keeps constants). Computed once per feature and window: the controller-law
        test asks for the same features below many null spaces."""
        if self.window <= 1 or len(values) < self.window:
            return values
        key = (id(values), self.window)
        found = self._smoothed.get(key)
        if found is None:
            from scipy.signal import savgol_filter

            filtered = savgol_filter(values, self.window, SMOOTHING_ORDER, axis=0, mode="interp")
            found = self._smoothed[key] = (values, np.asarray(filtered))
        return found[1]

    def threshold(self, noise: float) -> float:
        """Energy [rad²/s] a share must exceed to be significant, given the energy ``noise``
        alone would give it: ``κ · noise + ε · total``."""
        return self.settings.significance * noise + self.settings.floor * self.total

    def remaining(self, tasks: Sequence[HasSeries]) -> Remaining:
        """``(E, threshold, Z)`` once ``tasks`` are added to the prior constraints.

        The null space of a set of tasks does not depend on their order, so they are added in
        a canonical one (by name, then gaze point), and every chain built is kept with its
        prefixes: the selection and the simplification ask for overlapping sets many times."""
        tasks = sorted(tasks, key=_canonical)
        key = tuple(id(task.series.jacobians) for task in tasks)
        found = self._chains.get(key)
        if found is not None and found[2] is not None:
            return found[2]
        start = max(k for k in range(len(key) + 1) if k == 0 or key[:k] in self._chains)
        basis = self._chains[key[:start]][1] if start else self.basis0
        for k in range(start, len(tasks)):
            basis = proj.reduce(basis, proj.row_space(tasks[k].series.jacobians, basis))
            jacobians = tuple(task.series.jacobians for task in tasks[: k + 1])
            self._chains[key[: k + 1]] = (jacobians, basis, None)
        u = proj.coordinates(basis, self.v)
        noise = proj.noise_energy(self.weights, basis, self.sigma_v)
        out = (proj.energy(self.weights, u), self.threshold(noise), basis)
        if tasks:
            self._chains[key] = (self._chains[key][0], basis, out)
        return out

    def levels(self, tasks: Sequence[HasSeries]) -> list[proj.NullSpace]:
        """The null space each task of ``tasks`` (priority order) acts in, that of the prior
        constraints and the tasks before it, then the one all of them leave
        (``len(tasks) + 1`` null spaces). Kept per order, since the verdict, the law's estimate
        and the result's history ask for the same stack several times."""
        key = tuple(id(task.series.jacobians) for task in tasks)
        found = self._levels.get(key)
        if found is not None:
            return found[1]
        bases = [self.basis0]
        for task in tasks:
            basis = bases[-1]
            bases.append(proj.reduce(basis, proj.row_space(task.series.jacobians, basis)))
        self._levels[key] = (tuple(task.series.jacobians for task in tasks), bases)
        return bases

    def explains(self, cand: HasSeries, basis: proj.NullSpace) -> bool:
        """True when ``cand`` would remove a significant part of the motion left by ``basis``."""
        u = proj.coordinates(basis, self.v)
        gain, noise = shares(self.weights, basis, u, [cand.series.jacobians], self.sigma_v)
        return float(gain[0]) > self.threshold(float(noise[0]))


def _canonical(cand: HasSeries) -> tuple[str, tuple[float, ...]]:
    """A candidate's place in the canonical order of :meth:`Problem.remaining`."""
    point = cand.series.point
    name = cand.series.name
    return name, () if point is None else tuple(np.asarray(point, dtype=float).tolist())
