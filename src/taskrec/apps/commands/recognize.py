"""``taskrec recognize``: the stack of tasks behind a whole motion file, printed as a table and
optionally written as JSON and as the HTML report (``--follow`` is :mod:`.follow`)."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_overwrite_option,
    add_quiet_option,
    add_recognition_inputs,
    contacts_argument,
    motion_and_robot,
    optional_path,
    with_indicator,
)
from taskrec.apps.commands.settings_options import add_settings_options, settings_from_args
from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers
    from taskrec.motion import Motion
    from taskrec.recognition.result import RecognitionResult, RecognizedTask
    from taskrec.recognition.settings import RecognitionSettings
    from taskrec.robot import Robot


def add_parsers(sub: SubParsers) -> None:
    """The ``recognize`` subcommand (with ``--follow``)."""
    rec = sub.add_parser("recognize", help="recognize the stack of tasks behind a motion")
    add_recognition_inputs(rec, motion_optional=True)
    rec.add_argument(
        "--follow",
        action="store_true",
        help="read samples as CSV lines (stdin, or the motion file) and print events as they "
        "happen",
    )
    rec.add_argument("--json", help="write the result as JSON to this file")
    add_overwrite_option(rec)
    rec.add_argument("--report", help="also write the HTML report to this file (.html)")
    add_quiet_option(rec)
    add_settings_options(rec)
    rec.set_defaults(func=_run_recognize)


def _run_recognize(args: argparse.Namespace) -> int:
    """``taskrec recognize``: recognize, print the stack, write ``--json`` and ``--report``."""
    if args.follow:
        from taskrec.apps.commands.follow import run_follow

        return run_follow(args)
    if args.motion is None:
        raise TaskrecError("recognize needs a motion file (or --follow to read samples from stdin)")
    from taskrec.outputs import check_output
    from taskrec.recognition.result import save_result

    json_out = optional_path(args.json)
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    if args.report:
        check_output(Path(args.report), (".html", ".htm"), args.overwrite)
    settings = settings_from_args(args)
    robot, motion = motion_and_robot(args)
    result = _recognize_with_feedback(args, robot, motion, settings)
    print_result(result)
    if json_out is not None:
        save_result(result, json_out, overwrite=args.overwrite)
        print(f"wrote {json_out}")
    if args.report:
        _write_report(args, robot, result, motion)
    _print_summary(args, result)
    return 0


def print_result(result: RecognitionResult) -> None:
    """The recognized stack as a table on stdout, then the verdict and the warnings."""
    contacts = ", ".join(result.contacts) or "none"
    print(f"robot {result.robot}; contacts: {contacts}")
    print(
        f"{'prio':>4} {'task':<40} {'kind':<18} {'gain':>7} {'score':>9} {'state':<7} "
        f"{'evidence':<8} {'conf.':>5} target"
    )
    for task in result.tasks:
        gain = f"{task.gain:.3f}" if task.gain is not None else "-"
        score = f"{task.score:.2e}" if task.score is not None else "-"
        state = "moving" if task.moving else "hold"
        confidence = f"{task.confidence:.2f}" if task.confidence is not None else "-"
        name = " | ".join([task.name, *task.alternatives])
        law = f"  ({pd})" if (pd := task.law_text()) else ""
        print(
            f"{task.priority:>4} {name:<40} {task.kind:<18} {gain:>7} {score:>9} "
            f"{state:<7} {task.evidence or '-':<8} {confidence:>5} {_format_target(task)}{law}"
        )
    for task in result.unsupported:
        score = f"{task.score:.2e}" if task.score is not None else "-"
        print(f"   - {task.name:<40} {task.kind:<18} {'':>7} {score:>9} left out: no evidence")
    shares = " -> ".join(f"{share:.2e}" for share in result.remaining_motion)
    print(f"remaining motion (share of the motion's energy): {shares}")
    stop = result.stop
    print(
        f"stopped: {stop.get('criterion')} (remaining {stop.get('value', 0):.2e}, "
        f"significance threshold {stop.get('threshold', 0):.2e})"
    )
    print(verdict_line(result))
    if not result.complete:
        print(
            "warning: part of the motion is explained by no candidate with evidence; the stack "
            "above is incomplete (give more candidates with --candidates, or accept more "
            "unexplained motion with --unexplained)"
        )
    for warning in result.warnings:
        print(f"warning: {warning.line()}")


def verdict_line(result: RecognitionResult) -> str:
    """The verdict in one line: its state, the share left unexplained against the share
    accepted, the tasks without evidence, and where in time the unexplained motion is."""
    verdict = result.verdict
    if verdict is None:
        return "verdict: " + ("complete" if result.complete else "incomplete")
    line = (
        f"verdict: {verdict.state} ({100 * verdict.unexplained:.2f} % of the motion left "
        f"unexplained; {100 * verdict.accepted:.2f} % accepted)"
    )
    if verdict.unsupported:
        line += f"; without evidence: {', '.join(verdict.unsupported)}"
    if verdict.intervals:
        line += f"; unexplained at {verdict.spans()}"
    return line


def _format_target(task: RecognizedTask) -> str:
    """A task's target in the table: the gaze point, the rotation matrix (row-major), the
    pose's translation, or the target vector; 3 decimals."""
    import numpy as np

    from taskrec.recognition.result import POSE_KINDS

    if task.kind == "gaze":
        return "point " + _numbers(task.point)
    if task.kind == "orientation":
        return "R " + _numbers(np.asarray(task.target).ravel())
    if task.kind in POSE_KINDS:
        return "p " + _numbers(task.target["translation"])
    return _numbers(task.target)


def _numbers(values: object) -> str:
    """``values`` flattened as ``[a, b, ...]`` with 3 decimals."""
    import numpy as np

    return "[" + ", ".join(f"{v:.3f}" for v in np.asarray(values, dtype=float).ravel()) + "]"


def _recognize_with_feedback(
    args: argparse.Namespace,
    robot: Robot,
    motion: Motion,
    settings: RecognitionSettings | None,
) -> RecognitionResult:
    """``recognize`` with the ``--candidates`` and ``--contacts`` asked, under an activity
    indicator (on a terminal, not ``--quiet``)."""
    from taskrec.recognition.candidates import load_candidates
    from taskrec.recognition.pipeline import recognize

    candidates = load_candidates(args.candidates, robot) if args.candidates else None
    contacts = contacts_argument(args.contacts)
    label = f"recognizing {Path(args.motion).name}"
    work = partial(recognize, settings=settings)
    return with_indicator(args, label, work, robot, motion, contacts, candidates)


def _print_summary(args: argparse.Namespace, result: RecognitionResult) -> None:
    """The one-line summary ending ``taskrec recognize`` (not with ``--quiet``)."""
    if args.quiet:
        return
    seconds = result.info.get("seconds", float("nan"))
    state = result.verdict.state if result.verdict is not None else ""
    state = state or ("complete" if result.complete else "INCOMPLETE")
    print(
        f"recognized {len(result.tasks)} task(s) ({len(result.moving)} moving) from "
        f"{result.info.get('samples', '?')} samples in {seconds:.1f} s, {state}"
    )


def _write_report(
    args: argparse.Namespace, robot: Robot, result: RecognitionResult, motion: Motion
) -> None:
    """``recognize --report``: write the HTML report of the result just recognized."""
    from taskrec.apps.report import write_report

    out = Path(args.report)
    write_report(robot, result, motion, out, args.overwrite, sources={"motion": args.motion})
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
