"""The stack files shipped with taskrec (``taskrec/data/stacks``): the paper's scenarios."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from taskrec.errors import TaskrecError


def example_stack(name: str) -> Path:
    """Path of a stack file shipped with taskrec (``taskrec/data/stacks``)."""
    path = Path(str(resources.files("taskrec") / "data" / "stacks" / name))
    if not path.is_file():
        raise TaskrecError(f"no shipped stack file named '{name}'")
    return path
