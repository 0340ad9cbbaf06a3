"""The result of recognition: the recognized stack, as JSON and as stack-file entries.

JSON layout (``RecognitionResult.to_json``)::

    {"robot": "talos", "contacts": ["left_foot", "right_foot"],
     "tasks": [{"name", "kind", "frames", "joints", "dims", "gain", "target", "point",
                "score", "moving", "priority", ...}, ...],
     "remaining_motion": [after each task, in priority order],
     "stop": {"criterion", "value", "threshold"}, "complete": true, "info": {...},
     "settings": {"significance", "floor", ..., "controller": {...}}}

``kind``, ``frames``, ``joints`` and ``dims`` are as in stack files; ``gain`` is the discrete
controller gain [1/s] at the motion's period (null for a hold, whose gain the motion does not
show); ``target`` is in the task's units and frame (position: world point [m]; orientation: 3×3
rotation; pose: ``{translation, rotation}``; com: the selected axes [m]; relative_position:
``p_B - p_A`` [m]; posture: angles [rad]; gaze: null, the gazed ``point`` [m] instead); ``score``
is ``1 - R²`` of the temporal model (null for a hold); ``priority`` is 1 for the highest level
below the contacts, and tasks sharing a priority can be ordered freely. Also per task: ``rate``
(the fitted continuous decay rate x2 [1/s]), ``explained`` (share of the motion's energy the task
removed when it was selected), ``selected`` (1 for the first task the selection loop pushed, 2
for the next...) and ``estimate`` (``fit``: gain and target from the temporal model; ``hierarchy``:
from the priority analysis, for a task that higher tasks keep from its exponential; ``hold``).
A task its evidence says is second order (:class:`taskrec.models.pd.PDModel`, estimate ``pd``)
also has ``stiffness`` ``Kp`` [1/s²] and ``damping`` ``Kd`` [1/s] of ``ë = -Kp e - Kd ė``, at
the control period like ``gain`` (null for first-order tasks); its ``rate`` is then the
natural frequency ``√Kp`` of the continuous law [rad/s] and ``damping_ratio`` its ``ζ`` (the
continuous law is ``Kp = rate²``, ``Kd = 2 ζ rate``, whatever the control period), and its
``gain`` that first-order equivalent, which is what a replay by our first-order controller runs.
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

#: Gain [1/s] a replayed hold gets: any gain keeps a zero error at zero.
HOLD_GAIN = 10.0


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
        complete: False when motion remains that no candidate explains.
        info: Run details (noise estimate, smoothing window, detected contacts, ...).
        settings: The thresholds recognition used (None when not recorded, as in results
            written before they were).
    """

    robot: str
    contacts: list[str]
    tasks: list[RecognizedTask]
    remaining_motion: list[float]
    stop: dict[str, Any]
    complete: bool = True
    info: dict[str, Any] = field(default_factory=dict)
    settings: RecognitionSettings | None = None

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
        )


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
