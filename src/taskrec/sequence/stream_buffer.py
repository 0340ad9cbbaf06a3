"""The samples a streaming recognizer keeps: the last seconds of times, configurations and
forward-difference velocities, checked one at a time as they arrive."""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from taskrec.errors import MotionError
from taskrec.motion import Motion
from taskrec.recognition.pipeline import MIN_SAMPLES
from taskrec.robot import Robot


class _Rows:
    """Rows appended at the back and dropped from the front, kept in one preallocated block
    (when full: doubled, or compacted when half of it or more was dropped): amortized O(1) per
    row, and the kept rows are a view, with no list to turn into an array."""

    def __init__(self, width: int) -> None:
        self._block = np.empty((64, width))
        self._start = 0
        self._stop = 0

    def view(self) -> np.ndarray:
        """The kept rows, shape ``(n, width)`` (a view into the block)."""
        return self._block[self._start : self._stop]

    def append(self, row: np.ndarray) -> None:
        """Add ``row`` (shape ``(width,)``) at the back."""
        if self._stop == len(self._block):
            kept = self.view()
            size = len(self._block) * (2 if 2 * len(kept) > len(self._block) else 1)
            block = np.empty((size, self._block.shape[1]))
            block[: len(kept)] = kept
            self._block, self._start, self._stop = block, 0, len(kept)
        self._block[self._stop] = row
        self._stop += 1

    def drop(self, count: int) -> None:
        """Drop the ``count`` front rows."""
        self._start += count


class SampleBuffer:
    """The last ``window`` seconds of a stream of configurations.

    Attributes:
        t: Sample times [s], increasing.
        offset: Stream index of the buffer's first sample (the samples dropped so far).
    """

    def __init__(self, robot: Robot, window: float) -> None:
        """``window``: longest stretch of samples kept [s]."""
        self.robot = robot
        self.window = window
        self.t: list[float] = []
        self._q = _Rows(robot.nq)
        self._raw = _Rows(robot.nv)
        self._joint_names = list(robot.joint_names)
        self.offset = 0
        self._step: float | None = None

    @property
    def q(self) -> np.ndarray:
        """Configurations, shape ``(n, nq)``, model order (a view: read it, do not keep it)."""
        return self._q.view()

    @property
    def raw(self) -> np.ndarray:
        """Forward-difference velocities ``(q_{k+1} ⊖ q_k) / Δt_k``, shape ``(n, nv)``; the last
        sample's repeats the one before (zero for a single sample). A view, as :attr:`q`."""
        return self._raw.view()

    def __len__(self) -> int:
        return len(self.t)

    @property
    def samples(self) -> int:
        """Number of samples pushed so far (dropped ones included)."""
        return self.offset + len(self.t)

    @property
    def step(self) -> float:
        """The stream's first sample period [s] (known from the second sample on)."""
        if self._step is None:
            raise MotionError("the sample period is known from the second sample on")
        return self._step

    def check(self, t: float, q: Sequence[float] | np.ndarray) -> tuple[float, np.ndarray]:
        """``(t, q)`` as a float and a float array when they can follow the buffer's samples:
        ``q`` of shape ``(nq,)`` with a unit quaternion, both finite, ``t`` after the last
        sample's time; else :class:`MotionError` naming the sample."""
        robot = self.robot
        try:
            t = float(t)
            q = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise MotionError(f"sample {self.samples}: t and q must be numbers") from None
        if q.shape != (robot.nq,):
            raise MotionError(
                f"sample {self.samples}: q has shape {q.shape}, robot '{robot.name}' needs "
                f"({robot.nq},)"
            )
        if not np.isfinite(t) or not np.all(np.isfinite(q)):
            raise MotionError(f"sample {self.samples}: t or q is not finite (NaN or inf)")
        if self.t and t <= self.t[-1]:
            raise MotionError(
                f"sample {self.samples}: time {t:g} s does not increase (last {self.t[-1]:g} s)"
            )
        if not pin.isNormalized(robot.model, q, 1e-6):
            raise MotionError(f"sample {self.samples}: quaternion not of unit norm (t = {t:g} s)")
        return t, q

    def append(self, t: float, q: np.ndarray) -> None:
        """Add a checked sample (:meth:`check`): time ``t`` [s], configuration ``q``."""
        if self.t:
            step = t - self.t[-1]
            self._step = step if self._step is None else self._step
            last = pin.difference(self.robot.model, self.q[-1], q) / step
            self.raw[-1] = last
        else:
            last = np.zeros(self.robot.nv)
        self.t.append(t)
        self._q.append(q)
        self._raw.append(last)

    def trim(self, keep: int) -> None:
        """Drop samples older than ``window`` seconds, keeping one before the stream sample
        ``keep`` (a segment's start) while that is in the window (so its settling time is known
        to follow a switch), and always ``2 * MIN_SAMPLES`` samples."""
        horizon = self.t[-1] - self.window
        drop = bisect.bisect_left(self.t, horizon)  # the first sample at or after it
        drop = min(drop, len(self.t) - 2 * MIN_SAMPLES)
        first = keep - self.offset
        if first >= 1 and self.t[first] >= horizon:
            drop = min(drop, first - 1)
        if drop <= 0:
            return
        del self.t[:drop]
        self._q.drop(drop)
        self._raw.drop(drop)
        self.offset += drop

    def motion(self, since: int = 0) -> tuple[Motion, np.ndarray]:
        """The buffer from its sample ``since`` on, as a motion and its forward-difference
        velocities (shape ``(T, nv)``, the last row repeating the one before, as
        :func:`taskrec.velocity.forward_differences` gives them)."""
        motion = Motion(
            np.array(self.t[since:]),
            self.q[since:].copy(),
            self.robot.name,
            list(self._joint_names),
        )
        raw = self.raw[since:].copy()
        raw[-1] = raw[-2]
        return motion, raw
