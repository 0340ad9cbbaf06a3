"""The HTML report of a recognition: one self-contained page, figures embedded as PNG.

Sections, in order:

1. **Recognized stack**: a table of the contacts and tasks in priority order (kind, gain [1/s],
   ``1 - R²`` score, moving or hold, target, how the gain was estimated (with a second-order
   task's ``Kp``, ``Kd`` and ``ζ``), share of the motion each task explained when it was
   selected).
2. **Task trajectories**: for each recognized task, its error along the observed motion (the
   task built with the recognized target, in the task's units) against the recognized model,
   the discrete controller's decay ``e_k = e_0 (1 - λ Δt)^k`` with the recognized gain ``λ``
   (constant for a hold), and against the replayed motion's error.
3. **Remaining motion**: the share of the motion's energy left after the contacts and each task
   (``RecognitionResult.remaining_motion``), log scale, with the significance threshold at
   which selection stops.
4. **Replay**: the recognized stack re-executed from the first sample
   (:func:`taskrec.replay.replay`): joint RMS, per-task RMS, and the joints that move most,
   observed against replayed.
5. **Parameters**: the inputs and the run's settings and estimates (``RecognitionResult.info``).

The page has no script and loads nothing from the network, so it opens offline and can be
mailed as one file.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.apps.report_figures import remaining_figure, replay_figure, task_figure
from taskrec.arguments import require_path
from taskrec.control.simulate import task_errors
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.recognition.replay import ReplayReport, replay, replay_stack
from taskrec.recognition.result import POSE_KINDS, RecognitionResult, RecognizedTask
from taskrec.robot import Robot, position_limits

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; }
th { background: #f3f3f3; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
img { max-width: 100%; } .warn { color: #a40; font-weight: bold; } .ok { color: #260; }
"""


def build_report(
    robot: Robot,
    result: RecognitionResult,
    motion: Motion,
    replayed: ReplayReport | None = None,
    sources: dict[str, str] | None = None,
) -> str:
    """The report page (module doc) as HTML text.

    Args:
        robot: The robot of ``result`` and ``motion``.
        result: The recognized stack.
        motion: The motion it was recognized from.
        replayed: Its replay; computed (:func:`taskrec.replay.replay`) when None.
        sources: Names of the input files, shown in the parameters (``{"motion": ..., ...}``).
    """
    motion = motion.check_robot(robot)
    replayed = replayed if replayed is not None else replay(robot, result, motion)
    lower, upper = position_limits(robot.model)
    stack = replay_stack(robot, result, np.clip(motion.q[0], lower, upper), motion.dt)
    count = len(replayed.motion)
    observed_motion = Motion(
        motion.t[:count], motion.q[:count], motion.robot, list(motion.joint_names)
    )
    observed = task_errors(robot, observed_motion, stack)
    executed = task_errors(robot, replayed.motion, stack)
    t = observed_motion.t - observed_motion.t[0]
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>taskrec report — {_e(sources.get('motion', '') if sources else '')}</title>",
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>Recognized stack of tasks — {_e(result.robot)}</h1>",
        _verdict(result),
        '<h2 id="stack">Recognized stack</h2>',
        _stack_table(result),
    ]
    if result.tasks:
        parts += [
            '<h2 id="tasks">Task trajectories and fitted models</h2>',
            "<p>Each task's error along the observed motion (solid), the recognized model "
            "<code>e<sub>k</sub> = e<sub>0</sub>(1 − λΔt)<sup>k</sup></code> (dashed) and the "
            "replayed motion's error (dotted), per component, in the task's units.</p>",
            _img(task_figure(result.tasks, t, observed, executed, motion.dt), "task trajectories"),
        ]
    parts += [
        '<h2 id="remaining">Remaining motion over the selections</h2>',
        _img(remaining_figure(result), "remaining motion"),
        '<h2 id="replay">Replay: observed vs re-executed</h2>',
        _replay_table(replayed),
        _img(replay_figure(robot, observed_motion, replayed.motion), "replay overlay"),
        '<h2 id="parameters">Parameters</h2>',
        _parameters_table(result, motion, sources or {}),
        "</body></html>",
    ]
    return "\n".join(parts) + "\n"


def write_report(
    robot: Robot,
    result: RecognitionResult,
    motion: Motion,
    path: str | Path,
    overwrite: bool = False,
    replayed: ReplayReport | None = None,
    sources: dict[str, str] | None = None,
) -> Path:
    """Write :func:`build_report`'s page to ``path`` atomically (refused if it exists, unless
    ``overwrite``); returns the path. Wrong argument types raise ``TypeError``."""
    from taskrec.arguments import require
    from taskrec.motion import Motion
    from taskrec.robot import Robot

    require(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    require(result, RecognitionResult, "result", "a RecognitionResult (taskrec.recognize)")
    require(motion, Motion, "motion", "a taskrec Motion (taskrec.load_motion)")
    target = require_path(path, "path")
    page = build_report(robot, result, motion, replayed, sources)
    return write_file(target, page.encode("utf-8"), overwrite)


# --- sections ----------------------------------------------------------------------------------


def _e(value: object) -> str:
    return html.escape(str(value), quote=True)


def _verdict(result: RecognitionResult) -> str:
    """The verdict paragraph: the stack's size, the verdict with the share left unexplained
    and where, and the warnings."""
    moving = len(result.moving)
    holds = len(result.tasks) - moving
    text = (
        f"{len(result.tasks)} task(s) ({moving} moving, {holds} hold) below "
        f"{len(result.contacts)} contact(s): {_e(', '.join(result.contacts) or 'none')}."
    )
    verdict = result.verdict
    if verdict is None:
        state = "explained" if result.complete else "partial"
        said = " The stack explains the motion down to its noise." if result.complete else ""
    else:
        state = verdict.state
        said = (
            f" Verdict: <b>{_e(state)}</b>: {verdict.unexplained:.2%} of the motion is left "
            f"unexplained ({verdict.accepted:.2%} accepted)."
        )
        if verdict.unsupported:
            said += f" Without evidence: {_e(', '.join(verdict.unsupported))}."
        if verdict.intervals:
            said += f" Unexplained motion at {verdict.spans(8, '–')}."
    css = "ok" if state == "explained" else "warn"
    warnings = "".join(f'<p class="warn">Warning: {_e(w.line())}</p>' for w in result.warnings)
    return f'<p class="{css}">{text}{said}</p>{warnings}'


def _numbers(values: object) -> str:
    return "[" + ", ".join(f"{v:.3f}" for v in np.asarray(values, dtype=float).ravel()) + "]"


def _target_text(task: RecognizedTask) -> str:
    """A recognized task's target in a short human-readable form (units of its kind)."""
    if task.kind == "gaze":
        return "point " + _numbers(task.point or [])
    if task.target is None:
        return "-"
    if task.kind == "orientation":
        return "R " + _numbers(np.asarray(task.target).ravel())
    if task.kind in POSE_KINDS:
        return "p " + _numbers(task.target["translation"])
    return _numbers(task.target)


def _stack_table(result: RecognitionResult) -> str:
    head = (
        "<tr><th>priority</th><th>task</th><th>kind</th><th>gain [1/s]</th><th>score "
        "(1 − R²)</th><th>state</th><th>target</th><th>estimate</th><th>explained</th>"
        "<th>evidence</th><th>confidence</th></tr>"
    )
    rows = [
        f"<tr><td>0</td><td>contact:{_e(c)}</td><td>pose</td><td></td><td></td>"
        "<td>fixed</td><td>initial placement</td><td>prior</td><td></td><td></td><td></td></tr>"
        for c in result.contacts
    ]
    for task in result.tasks:
        gain = "-" if task.gain is None else f"{task.gain:.3f}"
        score = "-" if task.score is None else f"{task.score:.2e}"
        confidence = "-" if task.confidence is None else f"{task.confidence:.2f}"
        name = " | ".join([task.name, *task.alternatives])
        rows.append(
            f'<tr><td class="num">{task.priority}</td><td>{_e(name)}</td>'
            f'<td>{_e(task.kind)}</td><td class="num">{gain}</td><td class="num">{score}</td>'
            f"<td>{'moving' if task.moving else 'hold'}</td><td>{_e(_target_text(task))}</td>"
            f"<td>{_e(_estimate_text(task))}</td>"
            f'<td class="num">{task.explained:.2%}</td>'
            f'<td>{_e(task.evidence or "-")}</td><td class="num">{confidence}</td></tr>'
        )
    return f'<table id="stack-table">{head}{"".join(rows)}</table>'


def _estimate_text(task: RecognizedTask) -> str:
    """How the task's gain was estimated, with a second-order task's ``Kp``, ``Kd`` and ``ζ``, or
    a weighted level's weight."""
    law = task.law_text()
    return f"{task.estimate} ({law})" if law else task.estimate


def _replay_table(replayed: ReplayReport) -> str:
    rows = [
        f'<tr><td>joint RMS [rad]</td><td class="num">{replayed.joint_rms:.3e}</td></tr>',
        f'<tr><td>joint max [rad]</td><td class="num">{replayed.joint_max:.3e}</td></tr>',
        f'<tr><td>base RMS [m]</td><td class="num">{replayed.base_rms:.3e}</td></tr>',
    ]
    rows += [
        f'<tr><td>task {_e(name)} RMS</td><td class="num">{rms:.3e}</td></tr>'
        for name, rms in replayed.task_rms.items()
    ]
    return (
        f'<table id="replay-table"><tr><th>measure</th><th>value</th></tr>{"".join(rows)}</table>'
    )


def _parameters_table(result: RecognitionResult, motion: Motion, sources: dict[str, str]) -> str:
    from taskrec import __version__

    entries: list[tuple[str, Any]] = [(f"{k} file", v) for k, v in sources.items()]
    entries += [
        ("robot", result.robot),
        ("samples", len(motion)),
        ("duration [s]", f"{motion.duration:g}"),
        ("period dt [s]", f"{motion.dt:g}"),
        ("contacts", ", ".join(result.contacts) or "none"),
        ("complete", result.complete),
        ("verdict", result.verdict.state if result.verdict is not None else "-"),
    ]
    entries += [(f"stop {k}", v) for k, v in result.stop.items()]
    entries += [(f"info {k}", v) for k, v in result.info.items()]
    entries += [
        ("taskrec version", __version__),
        ("report written", _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")),
    ]
    rows = "".join(f"<tr><td>{_e(k)}</td><td>{_e(_short(v))}</td></tr>" for k, v in entries)
    return f'<table id="parameters-table"><tr><th>parameter</th><th>value</th></tr>{rows}</table>'


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _img(png: bytes, alt: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<p><img alt="{_e(alt)}" src="data:image/png;base64,{data}"></p>'
