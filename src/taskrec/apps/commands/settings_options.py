"""``--settings FILE`` and the recognition flags users reach for (``--unexplained``,
``--floor``, ``--significance``, ``--decision-step``, ``--damping``, ``--control-period``),
shared by recognize, segment, batch and ``recognize --follow``.

The file holds any fields of :class:`~taskrec.recognition.settings.RecognitionSettings` (YAML or
JSON, :func:`~taskrec.recognition.settings.load_settings`); each flag given overrides the file's
(or the default) value. The defaults quoted in the help are those of ``RecognitionSettings`` (a
test checks that they agree); they are not read from it here, so that ``taskrec --help`` does
not load NumPy.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from taskrec.recognition.settings import RecognitionSettings

#: Flag, destination, field of RecognitionSettings (``controller.`` for SolverSettings), help.
SETTING_FLAGS: tuple[tuple[str, str, str, str], ...] = (
    (
        "--unexplained",
        "unexplained",
        "unexplained",
        "share of the motion's energy (beyond its noise) you accept left unexplained: "
        "recognition stops once no more is left, and says 'explained' (default 0.002)",
    ),
    (
        "--floor",
        "floor",
        "floor",
        "ε: share of the motion's energy kinematics does not model exactly, below which "
        "motion is insignificant (default 0.002)",
    ),
    (
        "--significance",
        "significance",
        "significance",
        "κ: multiple of the noise-only energy a task's share must exceed (default 3)",
    ),
    (
        "--decision-step",
        "decision_step",
        "decision_step",
        "recognition decides on samples this far apart [s] (default 0.05; 0: every sample)",
    ),
    (
        "--damping",
        "damping",
        "controller.damping",
        "damping μ0 of the controller that produced the motion (default: estimated; 0: undamped)",
    ),
    (
        "--control-period",
        "control_period",
        "control_period",
        "period [s] of the controller that produced the motion, at which gains are reported "
        "(default: the sampling period)",
    ),
)


def add_settings_options(parser: argparse.ArgumentParser) -> None:
    """``--settings FILE`` and the flags of :data:`SETTING_FLAGS` (numbers, checked when the
    command runs)."""
    group = parser.add_argument_group(
        "recognition settings", "thresholds of recognition (flags override --settings)"
    )
    group.add_argument(
        "--settings",
        metavar="FILE",
        help="YAML or JSON file of recognition settings (fields of RecognitionSettings)",
    )
    for flag, dest, _, help_text in SETTING_FLAGS:
        group.add_argument(flag, dest=dest, type=_number, metavar="X", help=help_text)


def settings_from_args(args: argparse.Namespace) -> RecognitionSettings | None:
    """The recognition settings the options ask for: the ``--settings`` file's (or the
    defaults) with the flags given applied; None when neither is given (the default settings,
    exactly as without these options).

    Raises:
        SettingsError: Unreadable file, or a value of the file or a flag out of range.
    """
    given = {
        (flag, field): getattr(args, dest)
        for flag, dest, field, _ in SETTING_FLAGS
        if getattr(args, dest, None) is not None
    }
    path = getattr(args, "settings", None)
    if path is None and not given:
        return None
    import dataclasses

    from taskrec.control.controller import SolverSettings
    from taskrec.recognition.settings import (
        RecognitionSettings,
        load_settings,
        settings_from_dict,
        settings_to_dict,
    )

    base = load_settings(path) if path is not None else RecognitionSettings()
    if not given:
        return base
    data = settings_to_dict(base)
    for (flag, field), value in given.items():  # a bad flag is named as the flag
        name = field.removeprefix("controller.")
        if name != field:
            settings_from_dict({"controller": {name: value}}, flag)
            if data["controller"] is None:  # estimated by default: start from the SoT's law
                data["controller"] = dataclasses.asdict(SolverSettings())
            data["controller"][name] = value
        else:
            settings_from_dict({field: value}, flag)
            data[field] = value
    return settings_from_dict(data, "command line")


def _number(text: str) -> float:
    """A flag's value as a finite float (argparse reports a bad one)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: '{text}'") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: '{text}'")
    return value
