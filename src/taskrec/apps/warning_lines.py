"""How the command line shows warnings: each :class:`~taskrec.errors.TaskrecWarning` as one
line ``taskrec: warning: ...`` on stderr, in the command's process and in a batch's worker
processes alike; NumPy's floating-point ``RuntimeWarning`` s not at all."""

from __future__ import annotations

import sys
import warnings
from typing import TextIO

from taskrec.errors import TaskrecWarning


def show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    """A :class:`~taskrec.errors.TaskrecWarning` as one line ``taskrec: warning: ...`` on
    stderr; other warnings as Python shows them (a ``warnings.showwarning`` replacement)."""
    if issubclass(category, TaskrecWarning):
        print(f"taskrec: warning: {message}", file=sys.stderr)
    else:
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def install_warning_lines() -> None:
    """Install the command line's warning filters and format in this process (module doc):
    ``RuntimeWarning`` ignored, each ``TaskrecWarning`` shown at every occurrence, as one line.
    Use inside ``warnings.catch_warnings()`` to undo it."""
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    warnings.simplefilter("always", TaskrecWarning)  # first in the list: takes precedence
    warnings.showwarning = show_warning
