"""The candidate switches a stream's test dropped, and when each is tested again.

A dropped candidate may still be a switch whose test lacked data: it is tested again each time
the data after it grow by ``retest``, until ``confirm`` seconds of them follow it (see
:mod:`taskrec.sequence.stream`).
"""

from __future__ import annotations

from typing import Literal

#: What to do with a candidate switch: skip it, wait for more data, or test it.
Standing = Literal["skip", "wait", "test"]


class DroppedCandidates:
    """Dropped candidate switches (stream sample indices) and the data [s] that followed each
    when it was tested."""

    def __init__(self) -> None:
        self._after: dict[int, float] = {}

    def drop(self, split: int, after: float) -> None:
        """Record that the candidate at stream sample ``split`` was dropped with ``after``
        seconds of data after it."""
        self._after[split] = after

    def keep_after(self, split: int) -> None:
        """Forget the candidates at or before stream sample ``split`` (a kept switch)."""
        self._after = {k: v for k, v in self._after.items() if k > split}

    def keep_from(self, first: int) -> None:
        """Forget the candidates before stream sample ``first`` (dropped from the buffer)."""
        self._after = {k: v for k, v in self._after.items() if k >= first}

    def nearest(self, split: int, tolerance: int) -> float | None:
        """Data after the dropped candidate nearest ``split`` (within ``tolerance`` samples: a
        candidate's place may move by a sample as data arrive) when it was tested."""
        near = [k for k in self._after if abs(k - split) <= tolerance]
        return None if not near else self._after[min(near, key=lambda k: abs(k - split))]

    def standing(
        self, split: int, after: float, tolerance: int, confirm: float, retest: float
    ) -> Standing:
        """What to do with a candidate at stream sample ``split`` that ``after`` seconds of data
        follow: ``skip`` it when it was dropped with ``confirm`` seconds or more after it (for
        good), ``wait`` while its data have not grown by ``retest`` since it was dropped,
        else ``test`` it (``tolerance``: as for :meth:`nearest`)."""
        tested = self.nearest(split, tolerance)
        if tested is not None and tested >= confirm:
            return "skip"
        if tested is not None and after < tested * retest:
            return "wait"
        return "test"
