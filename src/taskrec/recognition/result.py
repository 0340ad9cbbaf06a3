"""The result of recognition: the recognized stack, as JSON and as stack-file entries.

JSON layout (``RecognitionResult.to_json``)::

    {"robot": "talos", "contacts": ["left_foot", "right_foot"],
     "tasks": [{"name", "kind", "frames", "joints", "dims", "gain", "target", "point",
                "score", "moving", "priority", "evidence", "confidence", ...}, ...],
     "remaining_motion": [after each task, in priority order],
     "stop": {"criterion", "value", "threshold"}, "complete": true,
     "verdict": {"state", "unexplained", "accepted", "intervals", "unsupported"},
     "warnings": [{"kind", "task", "message"}, ...],
     "unsupported": [tasks without evidence, left out of the stack], "info": {...},
     "settings": {"significance", "floor", ..., "controller": {...}}}

``kind``, ``frames``, ``joints`` and ``dims`` are as in stack files; ``gain`` is the discrete
controller gain [1/s] at the motion's period (null for a hold, whose gain the motion does not
show); ``target`` is in the task's units and frame (position: world point [m]; orientation: 3×3
rotation; pose: ``{translation, rotation}``; com: the selected axes [m]; relative_position:
``p_B - p_A`` [m]; posture: angles [rad]; gaze: null, the gazed ``point`` [m] instead); ``score``
is ``1 - R²`` of the temporal model (null for a hold); ``priority`` is 1 for the highest level
below the contacts, and tasks sharing a priority can be ordered freely.

Also per task: ``rate`` (the fitted continuous decay rate x2 [1/s]); ``explained`` (share of the
motion's energy the task removes in priority order: the drop of ``remaining_motion`` at it);
``selected`` (1 for the first task the selection loop pushed, 2 for the next...); ``estimate``
(``fit``: gain and target from the temporal model; ``hierarchy``: from the priority analysis,
for a task that higher tasks keep from its exponential; ``hold``); ``evidence`` (``hold``,
``model``, ``law`` or ``none``: :mod:`taskrec.recognition.verdict`); ``confidence`` (the
probability that the task is true, :mod:`taskrec.recognition.confidence`) with the numbers it
comes from, ``noise_score`` (the ``1 - R²`` noise alone leaves) and ``support``; and
``alternatives``, the candidates that explain the same motion as well (names; the data cannot
tell which of them the controller ran, :func:`taskrec.recognition.selection.alternatives`).

Two tasks that share one level of a weighted QP, neither met exactly
(:mod:`taskrec.recognition.weighted_levels`), have the same ``priority``, the estimate and
evidence ``weighted``, and ``weight``: each one's weight relative to the level's first task
(1 for that one; null for every other task). Their gains and targets are the level's law's.

A task its evidence says is second order (:class:`taskrec.models.pd.PDModel`, estimate ``pd``)
also has ``stiffness`` ``Kp`` [1/s²] and ``damping`` ``Kd`` [1/s] of ``ë = -Kp e - Kd ė``, at
the control period like ``gain`` (null for first-order tasks); its ``rate`` is then the
natural frequency ``√Kp`` of the continuous law [rad/s] and ``damping_ratio`` its ``ζ`` (the
continuous law is ``Kp = rate²``, ``Kd = 2 ζ rate``, whatever the control period), and its
``gain`` that first-order equivalent, which is what a replay by our first-order controller runs.

``verdict`` says how far the stack can be trusted (:mod:`taskrec.recognition.verdict`;
``complete`` is true when it is ``explained``), and ``warnings`` what no robot could have run
(:mod:`taskrec.recognition.plausibility`).

A result read back (:func:`load_result`, :func:`result_from_dict`) is checked in every field
it has: types, shapes (a target in the form of its kind), finite gains, targets and points
within the bound of stack files; a bad one is a one-line :class:`~taskrec.errors.ResultError`
naming the field (``tasks[2].gain: must be a number, not 'fast'``). The file itself is read as
:mod:`taskrec.text_files` says (a regular file of at most 64 MiB, UTF-8 JSON, no duplicate keys).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from taskrec.arguments import require_path
from taskrec.errors import ResultError, SettingsError, TaskrecError
from taskrec.outputs import write_file
from taskrec.recognition.settings import (
    RecognitionSettings,
    settings_from_dict,
    settings_to_dict,
)
from taskrec.tasks.spec import MAX_VALUE, TASK_KINDS
from taskrec.text_files import (
    bool_field,
    integer_field,
    list_field,
    load_json,
    mapping_field,
    number_field,
    numbers_field,
    optional_number_field,
    quoted,
    string_field,
    strings_field,
)

#: Kinds whose target is a whole placement ``{translation, rotation}`` (``log6`` or TSID's
#: decoupled error).
POSE_KINDS = ("pose", "pose_decoupled")

#: The states of a verdict (:mod:`taskrec.recognition.verdict`).
EXPLAINED, PARTIAL, UNEXPLAINED = "explained", "partial", "unexplained"

#: Gain [1/s] a replayed hold gets: any gain keeps a zero error at zero.
HOLD_GAIN = 10.0


@dataclass
class Verdict:
    """How far a recognized stack can be trusted (:mod:`taskrec.recognition.verdict`).

    Attributes:
        state: ``explained``, ``partial`` or ``unexplained``.
        unexplained: Share of the motion's energy left beyond its noise below the tasks with
            evidence (0 to 1).
        accepted: The share the settings accept unexplained.
        intervals: Where the unexplained motion is, ``[start, end]`` [s] from the first sample.
        unsupported: Names of the tasks left out of the stack: without evidence, or without
            support (what each alone explains, given the rest, is insignificant).
    """

    state: str
    unexplained: float
    accepted: float
    intervals: list[list[float]] = field(default_factory=list)
    unsupported: list[str] = field(default_factory=list)

    def spans(self, limit: int = 6, dash: str = "-") -> str:
        """Where the unexplained motion is, for a reader: ``"0.50-1.25 s, ..."``, the first
        ``limit`` intervals and how many more."""
        shown = ", ".join(f"{a:.2f}{dash}{b:.2f} s" for a, b in self.intervals[:limit])
        more = len(self.intervals) - limit
        return shown + (f" and {more} more" if more > 0 else "")

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (the result's ``verdict``)."""
        return {
            "state": self.state,
            "unexplained": self.unexplained,
            "accepted": self.accepted,
            "intervals": [list(span) for span in self.intervals],
            "unsupported": list(self.unsupported),
        }


@dataclass
class ResultWarning:
    """Something no robot could have run, in a result (:mod:`taskrec.recognition.plausibility`).

    Attributes:
        kind: ``out_of_reach``, ``worse_than_constant``, ``gain_out_of_range`` or
            ``beyond_limits``.
        task: The task it is about (None: the input).
        message: One line saying what and by how much.
    """

    kind: str
    task: str | None
    message: str

    def line(self) -> str:
        """The warning as one line for the terminal."""
        return f"{self.task}: {self.message}" if self.task else self.message


@dataclass
class RecognizedTask:
    """One recognized task (see the module doc for the meaning of each field)."""

    name: str
    kind: str
    frames: list[str]
    joints: list[str]
    dims: list[int]
    gain: float | None
    target: Any
    point: list[float] | None
    score: float | None
    moving: bool
    priority: int
    rate: float | None = None
    explained: float = 0.0
    selected: int = 0
    estimate: str = "fit"
    stiffness: float | None = None
    damping: float | None = None
    damping_ratio: float | None = None
    evidence: str | None = None
    confidence: float | None = None
    noise_score: float | None = None
    support: float | None = None
    alternatives: list[str] = field(default_factory=list)
    weight: float | None = None

    def candidate_entry(self) -> dict[str, Any]:
        """The task as a candidate entry: name, kind, frames or joints, dims."""
        entry: dict[str, Any] = {"name": self.name, "kind": self.kind}
        if self.frames:
            entry["frames"] = list(self.frames)
        if self.joints:
            entry["joints"] = list(self.joints)
        if self.kind in ("position", "com", "relative_position", "relative_position_in_a", "frame"):
            entry["dims"] = list(self.dims)
        return entry

    def stack_entry(self, hold_gain: float = HOLD_GAIN) -> dict[str, Any]:
        """The task as a stack-file entry (for :func:`taskrec.stackfile.scenario_from_dict`)."""
        entry = self.candidate_entry()
        entry["gain"] = self.gain if self.gain is not None else hold_gain
        if self.kind == "gaze":
            entry["point"] = list(self.point or [])
        elif self.target is not None:
            entry["target"] = self.target
        return entry

    def pd_text(self) -> str:
        """A second-order task's law for tables: ``Kp [1/s²] Kd [1/s]`` at the control period
        and the continuous law's ``ζ`` (1 for a critically damped fit); "" for other tasks."""
        if self.stiffness is None or self.damping is None:
            return ""
        ratio = "" if self.damping_ratio is None else f" ζ {self.damping_ratio:.2f}"
        return f"Kp {self.stiffness:.4g} Kd {self.damping:.4g}{ratio}"

    def law_text(self) -> str:
        """The task's law for tables beyond its gain: a second-order task's :meth:`pd_text`, or
        a task sharing a weighted level its ``weight`` relative to the level's first task;
        "" for other tasks."""
        if self.weight is not None:
            return f"weight {self.weight:.3g} in a weighted level"
        return self.pd_text()


@dataclass
class RecognitionResult:
    """A recognized stack: contacts, then tasks in priority order.

    Attributes:
        robot: Name of the robot.
        contacts: Frames held fixed (prior constraints), as given or detected.
        tasks: Recognized tasks, highest priority first.
        remaining_motion: ``∫‖P q̇‖² dt / ∫‖q̇‖² dt`` after the contacts and each task in turn
            (``len(tasks) + 1`` values; the first is after the contacts alone).
        stop: Why selection stopped: ``criterion``, ``value`` and ``threshold`` (shares of the
            motion's energy).
        complete: True when the verdict is ``explained``.
        info: Run details (noise estimate, smoothing window, detected contacts, ...).
        settings: The thresholds recognition used (None when not recorded, as in results
            written before they were).
        verdict: How far the stack can be trusted (None in results written before verdicts).
        warnings: What no robot could have run (:mod:`taskrec.recognition.plausibility`).
        unsupported: Tasks the selection pushed that are left out of the stack, with their
            fits: without evidence (pushed by the paper's last resort, the best-fitted
            candidate), or without support (the rest of the stack explains as much).
    """

    robot: str
    contacts: list[str]
    tasks: list[RecognizedTask]
    remaining_motion: list[float]
    stop: dict[str, Any]
    complete: bool = True
    info: dict[str, Any] = field(default_factory=dict)
    settings: RecognitionSettings | None = None
    verdict: Verdict | None = None
    warnings: list[ResultWarning] = field(default_factory=list)
    unsupported: list[RecognizedTask] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready dictionary (see the module doc; ``settings`` only when recorded)."""
        out = {
            "robot": self.robot,
            "contacts": list(self.contacts),
            "tasks": [asdict(task) for task in self.tasks],
            "remaining_motion": list(self.remaining_motion),
            "stop": dict(self.stop),
            "complete": self.complete,
            "info": dict(self.info),
        }
        if self.settings is not None:
            out["settings"] = settings_to_dict(self.settings)
        if self.verdict is not None:
            out["verdict"] = self.verdict.to_dict()
        out["warnings"] = [asdict(w) for w in self.warnings]
        out["unsupported"] = [asdict(task) for task in self.unsupported]
        return out

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    def task(self, name: str) -> RecognizedTask:
        """The recognized task called ``name``."""
        for task in self.tasks:
            if task.name == name:
                return task
        raise KeyError(name)

    @property
    def moving(self) -> list[RecognizedTask]:
        """The tasks that move (not holds)."""
        return [task for task in self.tasks if task.moving]

    @property
    def found(self) -> list[RecognizedTask]:
        """Every task the selection pushed: the stack's, then those left out without evidence
        (hypotheses a segmentation tests, for one)."""
        return [*self.tasks, *self.unsupported]

    def stack_entries(self) -> list[dict[str, Any]]:
        """Tasks as stack-file entries, in priority order."""
        return [task.stack_entry() for task in self.tasks]

    @classmethod
    def from_dict(cls, content: Any) -> RecognitionResult:
        """Rebuild a result from :meth:`to_dict` output, every field checked
        (:func:`result_from_dict`); a result without ``settings`` gets None.

        Raises:
            ResultError: One line naming the first bad field (``tasks[2].gain: ...``).
        """
        return result_from_dict(content)


#: Fields every task entry of a result has (the others have defaults).
_TASK_REQUIRED = (
    "name",
    "kind",
    "frames",
    "joints",
    "dims",
    "gain",
    "target",
    "point",
    "score",
    "moving",
    "priority",
)
#: Optional numbers of a task entry (diagnostics: NaN and infinities are kept as written).
_TASK_NUMBERS = (
    "score",
    "rate",
    "stiffness",
    "damping",
    "damping_ratio",
    "weight",
    "confidence",
    "noise_score",
    "support",
)
_TASK_FIELDS = {f.name for f in fields(RecognizedTask)}
_POSE_LIKE = (*POSE_KINDS, "frame")


def result_from_dict(content: Any, where: str = "") -> RecognitionResult:
    """A :class:`RecognitionResult` from its mapping (:meth:`RecognitionResult.to_dict`), every
    field checked for its type and shape; ``where`` prefixes the field names in messages
    (``segments[0].`` for a segment of a segmentation).

    Raises:
        ResultError: One line naming the first bad field and quoting its value.
    """
    if not isinstance(content, dict) or not {"robot", "contacts", "tasks"} <= set(content):
        raise ResultError("not a recognition result (needs robot, contacts and tasks)")
    robot = string_field(content["robot"], f"{where}robot", ResultError)
    contacts = strings_field(content["contacts"], f"{where}contacts", ResultError)
    tasks = _tasks(content["tasks"], f"{where}tasks")
    remaining = list_field(
        content.get("remaining_motion", []), f"{where}remaining_motion", ResultError
    )
    shares = [
        number_field(v, f"{where}remaining_motion[{i}]", ResultError, finite=False)
        for i, v in enumerate(remaining)
    ]
    settings = content.get("settings")
    return RecognitionResult(
        robot=robot,
        contacts=contacts,
        tasks=tasks,
        remaining_motion=shares,
        stop=_stop(content.get("stop", {}), f"{where}stop"),
        complete=bool_field(content.get("complete", True), f"{where}complete", ResultError),
        info=_info(content.get("info", {}), f"{where}info"),
        settings=_recorded_settings(settings, f"{where}settings"),
        verdict=_verdict(content.get("verdict"), f"{where}verdict"),
        warnings=_warnings(content.get("warnings", []), f"{where}warnings"),
        unsupported=_tasks(content.get("unsupported", []), f"{where}unsupported"),
    )


def _recorded_settings(data: Any, field: str) -> RecognitionSettings | None:
    """The settings a result records (None when it records none)."""
    if data is None:
        return None
    try:
        return settings_from_dict(data, field)
    except SettingsError as exc:
        raise ResultError(str(exc)) from None


def _tasks(data: Any, field: str) -> list[RecognizedTask]:
    """The task entries of the list ``data`` (``tasks`` or ``unsupported``)."""
    items = list_field(data, field, ResultError)
    return [_task(entry, f"{field}[{i}]") for i, entry in enumerate(items)]


def _task(data: Any, field: str) -> RecognizedTask:
    """One task entry, every field checked (see the module doc for their meaning)."""
    entry = mapping_field(data, field, ResultError)
    unknown = sorted(set(entry) - _TASK_FIELDS)
    if unknown:
        raise ResultError(f"{field}: unknown key {quoted(unknown[0])}")
    missing = [key for key in _TASK_REQUIRED if key not in entry]
    if missing:
        raise ResultError(f"{field}.{missing[0]}: missing")
    values: dict[str, Any] = {
        key: optional_number_field(entry[key], f"{field}.{key}", ResultError, finite=False)
        for key in _TASK_NUMBERS
        if key in entry
    }
    kind = string_field(entry["kind"], f"{field}.kind", ResultError)
    if kind not in TASK_KINDS:
        raise ResultError(f"{field}.kind: unknown kind {quoted(kind)}")
    dims = [
        integer_field(d, f"{field}.dims[{i}]", ResultError, 0)
        for i, d in enumerate(list_field(entry["dims"], f"{field}.dims", ResultError))
    ]
    if any(d > 5 for d in dims):
        raise ResultError(f"{field}.dims: indices must be 0 to 5, not {quoted(dims)}")
    joints = strings_field(entry["joints"], f"{field}.joints", ResultError)
    size = len(joints) if kind == "posture" else (len(dims) or 3) if kind != "gaze" else None
    point = entry["point"]
    values |= {
        "name": string_field(entry["name"], f"{field}.name", ResultError),
        "kind": kind,
        "frames": strings_field(entry["frames"], f"{field}.frames", ResultError),
        "joints": joints,
        "dims": dims,
        "gain": optional_number_field(entry["gain"], f"{field}.gain", ResultError),
        "target": _target(entry["target"], kind, size, f"{field}.target"),
        "point": None if point is None else _numbers(point, f"{field}.point", 3),
        "moving": bool_field(entry["moving"], f"{field}.moving", ResultError),
        "priority": integer_field(entry["priority"], f"{field}.priority", ResultError, 0),
    }
    return RecognizedTask(**values, **_task_extras(entry, field))


def _task_extras(entry: dict[str, Any], field: str) -> dict[str, Any]:
    """The bookkeeping fields of a task entry that have defaults, checked when given."""
    out: dict[str, Any] = {}
    if "explained" in entry:
        out["explained"] = number_field(
            entry["explained"], f"{field}.explained", ResultError, finite=False
        )
    if "selected" in entry:
        out["selected"] = integer_field(entry["selected"], f"{field}.selected", ResultError, 0)
    if "estimate" in entry:
        out["estimate"] = string_field(entry["estimate"], f"{field}.estimate", ResultError)
    if entry.get("evidence") is not None:
        out["evidence"] = string_field(entry["evidence"], f"{field}.evidence", ResultError)
    if "alternatives" in entry:
        out["alternatives"] = strings_field(
            entry["alternatives"], f"{field}.alternatives", ResultError
        )
    return out


def _numbers(value: Any, field: str, size: int | None) -> list[float]:
    """A flat list of finite numbers (``size`` of them when given) within the bound of stack
    files (:data:`taskrec.tasks.spec.MAX_VALUE`)."""
    return numbers_field(value, field, ResultError, size, MAX_VALUE)


def _rotation(value: Any, field: str) -> list[list[float]]:
    """A 3x3 matrix: a list of 3 rows of 3 finite numbers."""
    rows = list_field(value, field, ResultError)
    if len(rows) != 3:
        raise ResultError(f"{field}: must be a 3x3 matrix (3 rows), not {quoted(value)}")
    return [_numbers(row, f"{field}[{i}]", 3) for i, row in enumerate(rows)]


def _target(value: Any, kind: str, size: int | None, field: str) -> Any:
    """A task's target in the form of its kind (module doc), or None."""
    if value is None:
        return None
    if kind in _POSE_LIKE:
        target = mapping_field(value, field, ResultError)
        if set(target) != {"translation", "rotation"}:
            raise ResultError(f"{field}: must be {{translation: [3], rotation: 3x3}}")
        return {
            "translation": _numbers(target["translation"], f"{field}.translation", 3),
            "rotation": _rotation(target["rotation"], f"{field}.rotation"),
        }
    if kind == "orientation":
        return _rotation(value, field)
    return _numbers(value, field, size)


def _stop(data: Any, field: str) -> dict[str, Any]:
    """The ``stop`` mapping: ``criterion`` a string, ``value`` and ``threshold`` numbers."""
    stop = dict(mapping_field(data, field, ResultError))
    if stop.get("criterion") is not None:
        string_field(stop["criterion"], f"{field}.criterion", ResultError)
    for key in ("value", "threshold"):
        if stop.get(key) is not None:
            number_field(stop[key], f"{field}.{key}", ResultError, finite=False)
    if "regularizer" in stop:
        mapping_field(stop["regularizer"], f"{field}.regularizer", ResultError)
    return stop


def _info(data: Any, field: str) -> dict[str, Any]:
    """The ``info`` mapping (string keys); the numbers the command line prints are checked."""
    info = dict(mapping_field(data, field, ResultError))
    for key in ("seconds", "dt"):
        if info.get(key) is not None:
            number_field(info[key], f"{field}.{key}", ResultError, finite=False)
    for key in ("samples", "decision_samples"):
        if info.get(key) is not None:
            integer_field(info[key], f"{field}.{key}", ResultError, 0)
    return info


def _warnings(data: Any, field: str) -> list[ResultWarning]:
    """The warnings of a result's list: each ``kind``, ``task`` (or null) and ``message``."""
    out = []
    for i, item in enumerate(list_field(data, field, ResultError)):
        where = f"{field}[{i}]"
        entry = mapping_field(item, where, ResultError)
        for key in ("kind", "task", "message"):
            if key not in entry:
                raise ResultError(f"{where}.{key}: missing")
        task = entry["task"]
        out.append(
            ResultWarning(
                string_field(entry["kind"], f"{where}.kind", ResultError),
                None if task is None else string_field(task, f"{where}.task", ResultError),
                string_field(entry["message"], f"{where}.message", ResultError),
            )
        )
    return out


def _verdict(data: Any, field: str) -> Verdict | None:
    """The verdict of a result's mapping, or None when it records none."""
    if data is None:
        return None
    entry = mapping_field(data, field, ResultError)
    for key in ("state", "unexplained", "accepted"):
        if key not in entry:
            raise ResultError(f"{field}.{key}: missing")
    state = string_field(entry["state"], f"{field}.state", ResultError)
    if state not in (EXPLAINED, PARTIAL, UNEXPLAINED):
        raise ResultError(
            f"{field}.state: must be {EXPLAINED}, {PARTIAL} or {UNEXPLAINED}, not {quoted(state)}"
        )
    intervals = list_field(entry.get("intervals", []), f"{field}.intervals", ResultError)
    return Verdict(
        state=state,
        unexplained=number_field(entry["unexplained"], f"{field}.unexplained", ResultError),
        accepted=number_field(entry["accepted"], f"{field}.accepted", ResultError),
        intervals=[
            numbers_field(span, f"{field}.intervals[{i}]", ResultError, 2)
            for i, span in enumerate(intervals)
        ],
        unsupported=strings_field(
            entry.get("unsupported", []), f"{field}.unsupported", ResultError
        ),
    )


def save_result(result: RecognitionResult, path: str | Path, overwrite: bool = False) -> Path:
    """Write ``result`` as JSON, atomically; refuses to replace a file unless ``overwrite``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_file(path, result.to_json().encode("utf-8"), overwrite)


def load_result(path: str | Path) -> RecognitionResult:
    """Read a result written by :func:`save_result` (JSON, read as :mod:`taskrec.text_files`
    says), every field checked (:func:`result_from_dict`).

    Raises:
        ResultError: One line starting with the file's name and naming the bad field.
    """
    path = require_path(path, "path")
    content = load_json(path, ResultError)
    try:
        return RecognitionResult.from_dict(content)
    except TaskrecError as exc:
        raise ResultError(f"{path}: {exc}") from None
