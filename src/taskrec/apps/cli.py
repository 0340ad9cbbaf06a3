"""The ``taskrec`` command line.

Every error caused by the input is printed as one line ``taskrec: error: ...`` on stderr with exit
code 2; no traceback. Output files are never overwritten unless ``--overwrite`` is given.

The subcommands live in :mod:`taskrec.apps.commands`, one module per command group. This module
and those import only the standard library at import time, so ``taskrec --help`` answers at
once; each command imports NumPy, Pinocchio and the pipeline when it runs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, TextIO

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
from taskrec.errors import TaskrecError, TaskrecWarning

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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``taskrec`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("always", TaskrecWarning)
        warnings.showwarning = _show_warning
        return _run(args)


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """A :class:`~taskrec.errors.TaskrecWarning` as one line ``taskrec: warning: ...`` on
    stderr; other warnings as Python shows them."""
    if issubclass(category, TaskrecWarning):
        print(f"taskrec: warning: {message}", file=sys.stderr)
    else:
        import warnings

        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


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
