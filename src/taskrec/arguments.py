"""Checks of the arguments given to the public entry points (``recognize``, ``simulate``, ...).

A value of the wrong Python type is a programming error, not bad data: it raises ``TypeError``
with one line naming the argument, what it must be and what it is
(``robot must be a taskrec Robot (taskrec.load_robot), not str``), at the top of the entry point,
before anything deep inside numpy or Pinocchio fails on it. Bad data of the right type stays
the entry point's :class:`~taskrec.errors.TaskrecError`.

This module imports nothing heavy (numpy is imported where an array is checked), so that any
module may use it.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

#: The types an entry point accepts for one argument: a class or a tuple of classes.
Types = type | tuple[type, ...]


def type_name(value: Any) -> str:
    """The name of ``value``'s type, as the messages say it (``str``, ``NoneType``, ...)."""
    return type(value).__name__


def wrong_type(name: str, hint: str, value: Any) -> TypeError:
    """The ``TypeError`` of argument ``name`` that must be ``hint`` and is ``value``."""
    return TypeError(f"{name} must be {hint}, not {type_name(value)}")


def require(value: Any, types: Types, name: str, hint: str) -> None:
    """``TypeError`` (:func:`wrong_type`) unless ``value`` is an instance of ``types``; ``hint``
    says what the argument must be, for a person (``a taskrec Robot (taskrec.load_robot)``)."""
    if not isinstance(value, types):
        raise wrong_type(name, hint, value)


def require_optional(value: Any, types: Types, name: str, hint: str) -> None:
    """:func:`require`, None accepted too (the argument's default)."""
    if value is not None:
        require(value, types, name, hint + " or None")


def require_number(value: Any, name: str, hint: str = "a number") -> float:
    """``value`` as a float when it is a real number (numpy's included, booleans not), else
    ``TypeError``; whether it is finite and in range is for the caller to say."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise wrong_type(name, hint, value)
    return float(value)


def require_integer(value: Any, name: str, hint: str = "an integer") -> int:
    """``value`` as an int when it is an integer (numpy's included, booleans not), else
    ``TypeError``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise wrong_type(name, hint, value)
    return int(value)


def require_bool(value: Any, name: str) -> bool:
    """``value`` when it is a boolean, else ``TypeError``."""
    if not isinstance(value, bool):
        raise wrong_type(name, "True or False", value)
    return value


def require_path(value: Any, name: str, hint: str = "a file path (str or pathlib.Path)") -> Path:
    """``value`` as a :class:`~pathlib.Path` when it is a ``str`` or an ``os.PathLike``, else
    ``TypeError``."""
    if not isinstance(value, str | os.PathLike):
        raise wrong_type(name, hint, value)
    return Path(value)


def require_callable(value: Any, name: str, hint: str) -> Callable[..., Any]:
    """``value`` when it can be called, else ``TypeError``."""
    if not callable(value):
        raise wrong_type(name, hint, value)
    return value


def require_items(value: Any, types: Types, name: str, hint: str, item_hint: str) -> list[Any]:
    """``value`` as a list when it is a list or tuple (``hint``) of instances of ``types``
    (``item_hint``), else ``TypeError`` naming the argument or its first bad item
    (``contacts[1] must be a frame name (str), not int``). A string is not a list of them."""
    if not isinstance(value, list | tuple):
        raise wrong_type(name, hint, value)
    for index, item in enumerate(value):
        if not isinstance(item, types):
            raise wrong_type(f"{name}[{index}]", item_hint, item)
    return list(value)


def require_names(value: Any, name: str, what: str) -> list[str]:
    """``value`` as a list of strings (:func:`require_items`); ``what`` names one of them
    (``a frame name``)."""
    return require_items(value, str, name, f"a list of {what}s", f"{what} (str)")


def require_array(value: Any, name: str, hint: str = "an array of numbers") -> np.ndarray:
    """``value`` as a float array when it is an ``ndarray``, a list or a tuple of numbers,
    else ``TypeError``; its shape and values are for the caller to check."""
    import numpy as np

    if not isinstance(value, np.ndarray | list | tuple):
        raise wrong_type(name, hint, value)
    try:
        array = np.asarray(value)
    except ValueError:  # ragged nesting
        raise TypeError(f"{name} must be {hint}, not a ragged {type_name(value)}") from None
    if array.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be {hint}, not {type_name(value)} of {array.dtype}")
    return array.astype(float)
