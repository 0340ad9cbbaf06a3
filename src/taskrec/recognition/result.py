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

A task its evidence says is second order (:class:`taskrec.models.pd.PDModel`, estimate ``pd``)
also has ``stiffness`` ``Kp`` [1/s²] and ``damping`` ``Kd`` [1/s] of ``ë = -Kp e - Kd ė``, at
the control period like ``gain`` (null for first-order tasks); its ``rate`` is then the
natural frequency ``√Kp`` of the continuous law [rad/s] and ``damping_ratio`` its ``ζ`` (the
continuous law is ``Kp = rate²``, ``Kd = 2 ζ rate``, whatever the control period), and its
``gain`` that first-order equivalent, which is what a replay by our first-order controller runs.

``verdict`` says how far the stack can be trusted (:mod:`taskrec.recognition.verdict`;
``complete`` is true when it is ``explained``), and ``warnings`` what no robot could have run
(:mod:`taskrec.recognition.plausibility`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from taskrec.errors import TaskrecError
from taskrec.outputs import write_file
from taskrec.recognition.settings import (
    RecognitionSettings,
    settings_from_dict,
    settings_to_dict,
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
        """Rebuild a result from :meth:`to_dict` output, or raise a clear error (a result
        without ``settings`` gets None)."""
        if not isinstance(content, dict) or not {"robot", "contacts", "tasks"} <= set(content):
            raise TaskrecError("not a recognition result (needs robot, contacts and tasks)")
        try:
            tasks = [RecognizedTask(**entry) for entry in content["tasks"]]
            unsupported = [RecognizedTask(**entry) for entry in content.get("unsupported", [])]
        except TypeError as exc:
            raise TaskrecError(f"not a recognition result: bad task entry ({exc})") from None
        return cls(
            robot=str(content["robot"]),
            contacts=[str(c) for c in content["contacts"]],
            tasks=tasks,
            remaining_motion=list(content.get("remaining_motion", [])),
            stop=dict(content.get("stop", {})),
            complete=bool(content.get("complete", True)),
            info=dict(content.get("info", {})),
            settings=_settings(content.get("settings")),
            verdict=_verdict(content.get("verdict")),
            warnings=_warnings(content.get("warnings", [])),
            unsupported=unsupported,
        )


def _warnings(data: Any) -> list[ResultWarning]:
    """The warnings of a result's list."""
    try:
        return [
            ResultWarning(
                str(w["kind"]), None if w["task"] is None else str(w["task"]), str(w["message"])
            )
            for w in data
        ]
    except (KeyError, TypeError) as exc:
        raise TaskrecError(f"not a recognition result: bad warning ({exc})") from None


def _verdict(data: Any) -> Verdict | None:
    """The verdict of a result's mapping, or None when it records none."""
    if data is None:
        return None
    try:
        return Verdict(
            state=str(data["state"]),
            unexplained=float(data["unexplained"]),
            accepted=float(data["accepted"]),
            intervals=[[float(a), float(b)] for a, b in data.get("intervals", [])],
            unsupported=[str(name) for name in data.get("unsupported", [])],
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise TaskrecError(f"not a recognition result: bad verdict ({exc})") from None


def _settings(data: Any) -> RecognitionSettings | None:
    """The recorded settings of a result's mapping, or None when it records none."""
    return None if data is None else settings_from_dict(data, "settings")


def save_result(result: RecognitionResult, path: str | Path, overwrite: bool = False) -> Path:
    """Write ``result`` as JSON, atomically; refuses to replace a file unless ``overwrite``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_file(path, result.to_json().encode("utf-8"), overwrite)


def load_result(path: str | Path) -> RecognitionResult:
    """Read a result written by :func:`save_result`."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    if not text.strip():
        raise TaskrecError(f"{path}: the result file is empty")
    try:
        content = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TaskrecError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    try:
        return RecognitionResult.from_dict(content)
    except TaskrecError as exc:
        raise TaskrecError(f"{path}: {exc}") from None
