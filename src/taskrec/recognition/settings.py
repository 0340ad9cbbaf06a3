"""The thresholds of recognition, in one frozen dataclass (how each is used:
:mod:`taskrec.recognition`), and their file form.

A settings file is a YAML or JSON mapping with any subset of the fields of
:class:`RecognitionSettings` (missing ones keep their defaults); the controller's damping law
is a nested mapping ``controller:`` with fields of
:class:`~taskrec.control.controller.SolverSettings` (absent or null: estimated from the
motion)::

    significance: 3.0
    floor: 0.002
    unexplained: 0.01
    decision_step: 0.05
    controller:
      damping: 0.1

:func:`settings_from_dict` checks every field once, at this edge, and raises
:class:`SettingsError` with a one-line message naming the file and the field; the file itself
is read as :mod:`taskrec.text_files` says (no YAML aliases, no duplicate keys, UTF-8).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from taskrec.arguments import require_path
from taskrec.control.controller import SolverSettings
from taskrec.errors import SettingsError
from taskrec.text_files import is_number, load_data, quoted


@dataclass(frozen=True)
class RecognitionSettings:
    """Thresholds of recognition (see the module doc for how each one is used).

    Attributes:
        significance: ``κ``, multiple of the noise-only energy a share must exceed.
        floor: ``ε``, share of the motion's energy below which remaining motion is insignificant
            (what kinematics does not model exactly; it also bounds a task's share from below).
        unexplained: Share of the motion's energy (beyond its noise) the user accepts left
            unexplained: the selection stops once no more is left, and the verdict
            (:mod:`taskrec.recognition.verdict`) is ``explained`` when the tasks with evidence
            leave no more. The default is ``floor``: what kinematics does not model exactly.
        moving_snr: A feature moves when its RMS variation exceeds this many noise σ
            (plus ``resolution``).
        resolution: Smallest feature variation that counts as motion [m, rad].
        feasibility: Share of a task's own velocity its controller-law residual may reach for
            the task to count as following the law (nonlinearity of Lie-group errors).
        window: Savitzky–Golay window for the velocities (None: chosen from the noise).
        decision_step: Recognition decides on samples this far apart [s] (the velocities are
            estimated from every sample first, and a piece keeps at least 40 samples). Every
            sample obeys the control law, and an exponential of time constant 0.1 s or more
            (gains up to 10 s⁻¹) is still sampled every half time constant: on the 50
            scenarios of ``benchmarks/recognition.py`` precision and recall stay within 0.015
            of deciding on every sample, at 5 times less work (0 decides on every sample).
        controller: Damping law of the controller that produced the motion, when known; None
            (the default) estimates it from the motion (:mod:`taskrec.recognition.damping`:
            recognized undamped first, then under the damped least-squares law that best
            explains the recognized stack, when that is significantly better).
        control_period: Period [s] of the controller that produced the motion, at which the
            reported discrete gains are given (None: the motion's sampling period). A robot
            controlled at 1 kHz and logged at 200 Hz decays by ``(1 - λ·1 ms)`` per control
            step, not per sample: its gain is the same continuous rate converted to 1 ms
            (:func:`taskrec.models.exponential.gain_at_period`). The rate is always reported.
        contact_slip: Slip [m] a given contact may show on top of the drift of a fixed one
            (:mod:`taskrec.recognition.contacts`; such a contact's rotation is not bounded): a
            foot that skates, pivots or rolls while it stands is still a contact, and its motion
            is reported in the result's
            ``info["contact_motion"]``, not explained by a task. Segmentation sets it to the
            slip of each phase's detected contacts (:mod:`taskrec.sequence.contact_phases`).
    """

    significance: float = 3.0
    floor: float = 2e-3
    unexplained: float = 2e-3
    moving_snr: float = 5.0
    resolution: float = 1e-4
    feasibility: float = 1e-5
    window: int | None = None
    decision_step: float = 0.05
    controller: SolverSettings | None = None
    control_period: float | None = None
    contact_slip: float = 0.0


# Range of each float field: (lowest allowed, whether the lowest itself is allowed, highest
# allowed exclusive or None).
_FloatRange = tuple[float, bool, float | None]

_RECOGNITION_FLOATS: dict[str, _FloatRange] = {
    "significance": (0.0, False, None),
    "floor": (0.0, True, 1.0),
    "unexplained": (0.0, True, 1.0),
    "moving_snr": (0.0, True, None),
    "resolution": (0.0, True, None),
    "feasibility": (0.0, True, None),
    "decision_step": (0.0, True, None),
    "contact_slip": (0.0, True, 10.0),
}
_SOLVER_FLOATS: dict[str, _FloatRange] = {
    "rank_tolerance": (0.0, True, None),
    "damping": (0.0, True, None),
    "damping_threshold": (0.0, False, None),
}
_SOLVER_BOOLS = ("joint_limits", "velocity_limits")
#: Widest Savitzky–Golay window a settings mapping may give [samples].
_MAX_WINDOW = 1_000_001


def settings_to_dict(settings: RecognitionSettings) -> dict[str, Any]:
    """JSON-able mapping of every field of ``settings`` (``controller`` as a nested mapping);
    :func:`settings_from_dict` reads it back to equal settings."""
    return dataclasses.asdict(settings)


def settings_from_dict(data: Mapping[str, Any], source: str) -> RecognitionSettings:
    """Recognition settings from a (possibly partial) mapping, checked field by field.

    Args:
        data: Fields of :class:`RecognitionSettings`; missing ones keep their defaults, and
            ``controller`` is a (possibly partial) mapping of
            :class:`~taskrec.control.controller.SolverSettings` fields.
        source: Where the mapping comes from (a file name), named in error messages.

    Raises:
        SettingsError: Not a mapping, an unknown field, a value of the wrong type, or out of
            range (e.g. a negative floor, an even window).
    """
    if not isinstance(data, Mapping):
        raise SettingsError(
            f"{source}: recognition settings must be a mapping of fields, not {quoted(data)}"
        )
    known = set(_RECOGNITION_FLOATS) | {"window", "controller", "control_period"}
    _refuse_unknown(data, known, source, "")
    values: dict[str, Any] = {
        name: _float_field(data[name], source, name, bounds)
        for name, bounds in _RECOGNITION_FLOATS.items()
        if name in data
    }
    if "window" in data:
        values["window"] = _window_field(data["window"], source)
    if data.get("controller") is not None:
        values["controller"] = _solver_from_dict(data["controller"], source)
    if data.get("control_period") is not None:
        values["control_period"] = _float_field(
            data["control_period"], source, "control_period", (0.0, False, None)
        )
    return RecognitionSettings(**values)


def load_settings(path: str | Path) -> RecognitionSettings:
    """Recognition settings read from a YAML (``.yaml``/``.yml``) or JSON file (any other
    suffix is read as YAML, of which JSON is a subset), read as :mod:`taskrec.text_files` says;
    see :func:`settings_from_dict`. An empty YAML file gives the default settings.

    Raises:
        SettingsError: Unreadable or unparsable file, or invalid settings.
    """
    data = load_data(require_path(path, "path"), SettingsError)
    if data is None:
        data = {}
    return settings_from_dict(data, str(path))


def _solver_from_dict(data: Any, source: str) -> SolverSettings:
    """The ``controller`` mapping of a settings mapping, checked field by field."""
    if not isinstance(data, Mapping):
        raise SettingsError(f"{source}: field 'controller' must be a mapping of solver settings")
    _refuse_unknown(data, set(_SOLVER_FLOATS) | set(_SOLVER_BOOLS), source, "controller.")
    values: dict[str, Any] = {
        name: _float_field(data[name], source, f"controller.{name}", bounds)
        for name, bounds in _SOLVER_FLOATS.items()
        if name in data
    }
    for name in _SOLVER_BOOLS:
        if name in data:
            if not isinstance(data[name], bool):
                raise SettingsError(
                    f"{source}: field 'controller.{name}' must be true or false, not "
                    f"{quoted(data[name])}"
                )
            values[name] = data[name]
    return SolverSettings(**values)


def _refuse_unknown(data: Mapping[str, Any], known: set[str], source: str, prefix: str) -> None:
    """Raise :class:`SettingsError` naming the first key of ``data`` not in ``known``."""
    for key in data:
        if key not in known:
            name = quoted(f"{prefix}{key}", 60)
            raise SettingsError(
                f"{source}: unknown field {name} (known: {', '.join(sorted(known))})"
            )


def _float_field(value: Any, source: str, name: str, bounds: _FloatRange) -> float:
    """``value`` as a finite float within ``bounds``.

    Numbers are accepted as ints or floats, and as numeric strings because YAML 1.1 reads an
    exponent without a dot (``2e-3``) as a string; booleans are refused."""
    number = _as_number(value)
    if number is None:
        raise SettingsError(f"{source}: field '{name}' must be a number, not {quoted(value)}")
    low, low_allowed, high = bounds
    below = number < low or (number == low and not low_allowed)
    if not math.isfinite(number) or below or (high is not None and number >= high):
        lower = f">= {low:g}" if low_allowed else f"> {low:g}"
        upper = "" if high is None else f" and < {high:g}"
        raise SettingsError(
            f"{source}: field '{name}' must be finite, {lower}{upper}, not {quoted(number)}"
        )
    return number


def _as_number(value: Any) -> float | None:
    """``value`` as a float when it is an int, a float or a numeric string, else None."""
    if not (is_number(value) or isinstance(value, str)):
        return None
    try:
        return float(value)
    except (ValueError, OverflowError):
        return None


def _window_field(value: Any, source: str) -> int | None:
    """The Savitzky–Golay window: None (chosen from the noise) or an odd positive int of at
    most :data:`_MAX_WINDOW` samples."""
    if value is None:
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, int)
        or not 1 <= value <= _MAX_WINDOW
        or value % 2 == 0
    ):
        raise SettingsError(
            f"{source}: field 'window' must be null or an odd positive number of samples "
            f"(at most {_MAX_WINDOW}), not {quoted(value)}"
        )
    return value
