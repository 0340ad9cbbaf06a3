"""Progress bars for long work: shown on a terminal, silent when piped or asked to be quiet.

A bar is drawn by :mod:`tqdm` on standard error, only when standard error is a terminal and the
user did not pass ``--quiet``; the final one-line summary of a command is printed either way
(except with ``--quiet``) on standard output, so logs and pipes get one line per run.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from types import TracebackType
from typing import Any, TextIO


def interactive(stream: TextIO | None = None) -> bool:
    """True when ``stream`` (standard error by default) is a terminal."""
    stream = stream if stream is not None else sys.stderr
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """A progress bar of ``total`` steps, or nothing when disabled.

    Use as a context manager; :meth:`update` sets the number of steps done (absolute, so it can
    be passed as a ``progress(done, total)`` callback), :meth:`callback` gives such a callback.

    Args:
        total: Number of steps (files, samples, ...); None when unknown.
        description: Short label drawn before the bar.
        unit: Name of one step (``file``, ``step``).
        enabled: Draw the bar; None: only on a terminal (:func:`interactive`).
    """

    def __init__(
        self,
        total: int | None,
        description: str,
        unit: str = "it",
        enabled: bool | None = None,
    ) -> None:
        self.enabled = interactive() if enabled is None else enabled
        self.total = total
        self.description = description
        self.unit = unit
        self.done = 0
        self._bar: Any = None

    def __enter__(self) -> Progress:
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(
                total=self.total,
                desc=self.description,
                unit=self.unit,
                file=sys.stderr,
                leave=False,
                dynamic_ncols=True,
            )
        return self

    def update(self, done: int, total: int | None = None) -> None:
        """Set the steps done to ``done`` (of ``total``, when it changes)."""
        if total is not None and total != self.total:
            self.total = total
            if self._bar is not None:
                self._bar.total = total
                self._bar.refresh()  # tqdm redraws at most every 0.1 s on its own
        step = done - self.done
        self.done = done
        if self._bar is not None and step:
            self._bar.update(step)
            if self.total is not None and done >= self.total:
                self._bar.refresh()  # the last state is drawn even when it came fast

    def callback(self) -> Callable[[int, int], None]:
        """A ``progress(done, total)`` callback updating this bar."""
        return lambda done, total: self.update(done, total)

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def say(message: str, quiet: bool) -> None:
    """Print a summary line on standard output unless ``quiet``."""
    if not quiet:
        print(message)


class Working:
    """An activity indicator with the elapsed time, for work whose progress cannot be measured
    (recognition runs as one call): a background thread redraws it every ``interval`` seconds.

    Args:
        description: What is being done (``recognizing scale.npz``).
        enabled: Draw it; None: only on a terminal (:func:`interactive`).
        interval: Redraw period [s].
    """

    def __init__(self, description: str, enabled: bool | None = None, interval: float = 0.2):
        self.enabled = interactive() if enabled is None else enabled
        self.description = description
        self.interval = interval
        self._bar: Any = None
        self._stop: Any = None
        self._thread: Any = None

    def __enter__(self) -> Working:
        if self.enabled:
            import threading

            from tqdm import tqdm

            self._bar = tqdm(
                total=None,
                desc=self.description,
                bar_format="{desc}: {elapsed}",
                file=sys.stderr,
                leave=False,
            )
            self._stop = threading.Event()
            self._thread = threading.Thread(target=self._spin, daemon=True)
            self._thread.start()
        return self

    def _spin(self) -> None:
        while not self._stop.wait(self.interval):
            self._bar.refresh()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._stop.set()
            self._thread.join()
            self._bar.close()
            self._bar = None
