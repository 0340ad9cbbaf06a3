"""The ``taskrec`` command line.

Every error caused by the input is printed as one line ``taskrec: error: ...`` on stderr with exit
code 2; no traceback, and nothing else on stderr before it: NumPy's floating-point warnings
(overflow, invalid value, ...) are not shown, taskrec's own warnings are one line each
(``taskrec: warning: ...``), and what C++ parsers print is caught where they run
(:mod:`taskrec.robots`). Output files are never overwritten unless ``--overwrite`` is given.
SIGTERM stops a command as Ctrl-C does: its ``finally`` clauses run (temporary files removed,
servers and worker processes stopped) and it exits with code 143.

The subcommands live in :mod:`taskrec.apps.commands`, one module per command group. This module
and those import only the standard library at import time, so ``taskrec --help`` answers at
once; each command imports NumPy, Pinocchio and the pipeline when it runs.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from types import FrameType
from typing import TYPE_CHECKING

from taskrec.apps.commands import (
    batch,
    demo,
    experiments,
    recognize,
    replay,
    segment,
    simulate,
    view,
)
from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers

#: What adds each subcommand's parser, in the order ``taskrec --help`` lists them.
_SUBCOMMANDS: tuple[Callable[[SubParsers], None], ...] = (
    demo.add_parsers,  # demo
    simulate.add_parsers,  # info, simulate
    recognize.add_parsers,  # recognize (and --follow)
    segment.add_parsers,  # segment
    replay.add_replay_parser,  # replay
    experiments.add_parsers,  # paper, human, imitate
    batch.add_parsers,  # batch
    replay.add_report_parser,  # report
    view.add_parsers,  # view
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``taskrec`` command."""
    parser = argparse.ArgumentParser(
        prog="taskrec",
        description="Recognize which tasks (controllers) produced a humanoid motion.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for add in _SUBCOMMANDS:
        add(sub)
    return parser


#: Seconds a command has to unwind after SIGTERM before the signal's default action ends it.
TERMINATE_GRACE = 3.0
#: Seconds between two tries to stop a command that SIGTERM found importing a module.
IMPORT_RETRY = 0.05
#: Exit code after SIGTERM (128 + 15).
TERMINATED = 143


class _Terminated(BaseException):
    """Raised in the main thread on SIGTERM, so that the command unwinds as on Ctrl-C (a
    ``BaseException``: no ``except Exception`` swallows it)."""


class _TerminateHandler:
    """The SIGTERM handler of a command's run (module doc).

    SIGTERM raises :class:`_Terminated` and restores the default action, so that a second one
    ends the process at once. Found in the middle of an import, it is not raised there (some
    libraries catch everything while they are imported, and a half-imported module is left
    behind) but tried again every :data:`IMPORT_RETRY` s. Should the exception still be
    swallowed, the default action ends the process :data:`TERMINATE_GRACE` s later."""

    def __init__(self) -> None:
        self.received: float | None = None
        self.timers: list[threading.Timer] = []

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        """Handle SIGTERM (class doc)."""
        import time

        now = time.monotonic()
        if self.received is None:
            self.received = now
        if _importing(frame) and now - self.received < TERMINATE_GRACE:
            self._send_later(IMPORT_RETRY)  # once the import is done
            return
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        self._send_later(TERMINATE_GRACE)  # in case the exception is swallowed
        raise _Terminated

    def _send_later(self, seconds: float) -> None:
        """SIGTERM to this process in ``seconds``, unless :meth:`cancel` is called before."""
        timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGTERM))
        timer.daemon = True
        timer.start()
        self.timers.append(timer)

    def cancel(self) -> None:
        """Cancel the SIGTERMs still to be sent (the command is over)."""
        for timer in self.timers:
            timer.cancel()


def _importing(frame: FrameType | None) -> bool:
    """Whether ``frame`` or a caller of it runs Python's import machinery."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``taskrec`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    if threading.current_thread() is not threading.main_thread():
        return run_command(args)  # signal handlers can only be set in the main thread
    handler = _TerminateHandler()
    previous = signal.signal(signal.SIGTERM, handler)
    try:
        code = run_command(args)
    finally:
        handler.cancel()
        signal.signal(signal.SIGTERM, previous)
    if handler.received is not None and code != TERMINATED:  # done before SIGTERM could stop it
        print("taskrec: terminated", file=sys.stderr)
        return TERMINATED
    return code


def run_command(args: argparse.Namespace) -> int:
    """Run the parsed command ``args`` (its ``func``) with the warning filters of the command
    line (module doc): NumPy's ``RuntimeWarning`` s ignored, each
    :class:`~taskrec.errors.TaskrecWarning` shown once per occurrence as one line."""
    import warnings

    from taskrec.apps.warning_lines import install_warning_lines

    with warnings.catch_warnings():
        install_warning_lines()
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    """The subcommand of ``args``, its errors printed as one line (module doc)."""
    try:
        return int(args.func(args))
    except TaskrecError as exc:
        print(f"taskrec: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. head)
        return _quiet_broken_pipe()
    except OSError as exc:
        print(
            f"taskrec: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
            file=sys.stderr,
        )
        return 2
    except (RecursionError, MemoryError) as exc:
        print(
            f"taskrec: error: input too large or too deeply nested ({type(exc).__name__})",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print("taskrec: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print("taskrec: terminated", file=sys.stderr)
        return TERMINATED


def _quiet_broken_pipe() -> int:
    """Exit code 0 after the reader of stdout went away: stdout is pointed at ``os.devnull``
    so that the interpreter's final flush does not fail again ("Exception ignored ... Broken
    pipe"), and stderr is closed."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a real file (a test's capture)
        pass
    finally:
        os.close(devnull)
    sys.stderr.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
