"""Package faces that import their public names on first use (PEP 562).

A package ``__init__`` lists ``name -> defining module`` and gets from :func:`exports` the module
``__getattr__`` and ``__dir__``: ``import taskrec`` then loads nothing heavy, and
``taskrec.recognize`` imports the recognition pipeline the first time it is read.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def exports(
    package: str, names: Mapping[str, str], modules: Mapping[str, str] | None = None
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package``.

    Args:
        package: The package's name (``taskrec.mocap``), for error messages and its globals.
        names: Public name -> the module that defines it.
        modules: Public submodule alias -> the module (``"stream"`` -> ``taskrec.sequence.stream``).
    """
    submodules = dict(modules or {})
    public = sorted([*names, *submodules])

    def __getattr__(name: str) -> Any:
        if name in submodules:
            value: Any = importlib.import_module(submodules[name])
        elif name in names:
            value = getattr(importlib.import_module(names[name]), name)
        else:
            raise AttributeError(f"module '{package}' has no attribute '{name}'")
        vars(importlib.import_module(package))[name] = value  # later look-ups skip this
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(importlib.import_module(package)), *public})

    return __getattr__, __dir__
