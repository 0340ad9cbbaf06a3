"""What a recognition run writes on its candidates, saved so that a stack can be restored
rather than recognized again.

Steps 3 to 5 of :mod:`taskrec.recognition.pipeline` leave their results on the candidates'
states (:class:`~taskrec.recognition.evidence.CandidateState`): the fit in use, the share each
selected task explained and its rank, its alternatives, its law test below the prior
constraints under the problem's damping law. A second recognition of the same motion (as
second order, :mod:`taskrec.recognition.second_order`) overwrites them; when its stack is
refused, the first one's bookkeeping is put back (:func:`restore`), which gives the stack that
recognizing the motion again under the first law would give, at none of its cost.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from taskrec.control.controller import SolverSettings
from taskrec.recognition.evidence import CandidateState
from taskrec.recognition.problem import Problem

#: The fields of a candidate's state that a recognition run writes.
WRITTEN = ("fit", "first_order", "explained", "selected", "top", "alternatives", "law_at_selection")


@dataclass(frozen=True)
class Bookkeeping:
    """The problem's damping law and every written field of some candidates' states."""

    law: SolverSettings
    states: tuple[tuple[CandidateState, dict[str, Any]], ...]


def save(problem: Problem, states: Iterable[CandidateState]) -> Bookkeeping:
    """The bookkeeping of ``states`` and of their alternatives (which may be candidates made
    for the simplification only, gaze variants), each once, with the problem's law."""
    seen: dict[int, CandidateState] = {}
    for cand in states:
        for one in (cand, *cand.alternatives):
            seen.setdefault(id(one), one)
    saved = tuple((cand, _fields(cand)) for cand in seen.values())
    return Bookkeeping(problem.law, saved)


def restore(problem: Problem, kept: Bookkeeping) -> None:
    """Put ``kept`` back on its candidates and the problem (in place)."""
    problem.law = kept.law
    for cand, fields in kept.states:
        for name, value in fields.items():
            setattr(cand, name, value)


def _fields(cand: CandidateState) -> dict[str, Any]:
    """The written fields of ``cand`` (the alternatives' list copied: it is replaced, and
    sometimes extended, by later runs)."""
    fields = {name: getattr(cand, name) for name in WRITTEN}
    fields["alternatives"] = list(cand.alternatives)
    return fields
