"""``taskrec segment``: a motion cut where its stack changes, each segment recognized; the
segments printed as a table and optionally written as JSON and as a timeline figure."""

from __future__ import annotations

import argparse
from dataclasses import replace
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

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers
    from taskrec.motion import Motion
    from taskrec.robot import Robot
    from taskrec.sequence.segments import SegmentationResult
    from taskrec.sequence.settings import SegmentationSettings


def add_parsers(sub: SubParsers) -> None:
    """The ``segment`` subcommand."""
    seg = sub.add_parser("segment", help="cut a motion where its stack changes, recognize each")
    add_recognition_inputs(seg)
    seg.add_argument("--json", help="write the segments as JSON to this file")
    seg.add_argument("--plot", help="write the timeline figure to this PNG file")
    seg.add_argument(
        "--contact-frames",
        help="comma-separated frames whose contact phases cut the motion when --contacts is "
        "not given (default: the feet; add hands that rest on the ground)",
    )
    add_overwrite_option(seg)
    add_quiet_option(seg, help="no progress indicator")
    add_settings_options(seg)
    seg.set_defaults(func=_run_segment)


def _run_segment(args: argparse.Namespace) -> int:
    """``taskrec segment``: segment, print the table, write ``--json`` and ``--plot``."""
    from taskrec.outputs import check_output
    from taskrec.recognition.candidates import load_candidates
    from taskrec.sequence.segmentation import segment
    from taskrec.sequence.segments import save_segmentation

    json_out = optional_path(args.json)
    plot_out = optional_path(args.plot)
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    if plot_out is not None:
        check_output(plot_out, (".png",), args.overwrite)
    settings = _segmentation_settings(args)
    robot, motion = motion_and_robot(args)
    candidates = load_candidates(args.candidates, robot) if args.candidates else None
    label = f"segmenting {Path(args.motion).name}"
    contacts = contacts_argument(args.contacts)
    work = partial(segment, settings=settings)
    result = with_indicator(args, label, work, robot, motion, contacts, candidates)
    _print_segmentation(result)
    if json_out is not None:
        save_segmentation(result, json_out, overwrite=args.overwrite)
        print(f"wrote {json_out}")
    if plot_out is not None:
        _plot(robot, motion, result, plot_out, f"Segmentation of {Path(args.motion).name}")
        print(f"wrote {plot_out}")
    return 0


def _print_segmentation(result: SegmentationResult) -> None:
    """The segments, their moving tasks and verdicts as a table on stdout, with each segment's
    warnings."""
    print(f"robot {result.robot}: {len(result.segments)} segment(s)")
    _print_contacts(result)
    print(f"{'start [s]':>9} {'end [s]':>8}  contacts | moving tasks (gain 1/s); holds")
    for seg in result.segments:
        moving = ", ".join(
            f"{t.name} ({t.gain:.2f})" if t.gain is not None else t.name for t in seg.result.moving
        )
        holds = ", ".join(t.name for t in seg.result.tasks if not t.moving)
        verdict = seg.result.verdict
        state = f"  [{verdict.state}, {100 * verdict.unexplained:.1f} % left]" if verdict else ""
        contacts = ",".join(seg.result.contacts) or "none"
        print(
            f"{seg.start:>9.3f} {seg.end:>8.3f}  {contacts} | {moving or '(still)'}"
            + (f"; {holds}" if holds else "")
            + state
        )
        for warning in seg.result.warnings:
            print(f"          warning: {warning.line()}")
    kept = sum(d.kept for d in result.switches)
    merged = len(result.switches) - kept
    print(f"candidate switches: {len(result.switches)}, kept {kept}, merged {merged}")


def _print_contacts(result: SegmentationResult) -> None:
    """One line on the contact timeline the segments were cut at (none when the contacts were
    given or held still): its support phases, steps and the thresholds used."""
    timeline = result.contacts
    if timeline is None:
        return
    tol = timeline.tolerance
    phases = ", ".join(f"{s.kind} {s.start:.2f}-{s.end:.2f}" for s in timeline.support)
    print(
        f"contacts changed {len(timeline.support) - 1} time(s), {len(timeline.steps)} step(s) "
        f"(near the ground within {tol.height * 1e3:.0f} mm, slower than {tol.speed:.2f} m/s): "
        f"{phases}"
    )
    for phase in timeline.phases:
        if phase.slip > 0.02:
            print(
                f"          note: {phase.frame} slips {phase.slip * 1e3:.0f} mm while it stands "
                f"({phase.start:.2f}-{phase.end:.2f} s, {phase.speed * 1e2:.1f} cm/s)"
            )


def _segmentation_settings(args: argparse.Namespace) -> SegmentationSettings | None:
    """The segmentation's settings with the recognition settings and contact frames the options
    ask for (None: the defaults, as without the options)."""
    recognition = settings_from_args(args)
    frames = contacts_argument(args.contact_frames) if args.contact_frames else None
    if recognition is None and frames is None:
        return None
    from taskrec.sequence.settings import SegmentationSettings

    settings = SegmentationSettings(contact_frames=tuple(frames) if frames is not None else None)
    return settings if recognition is None else replace(settings, recognition=recognition)


def _plot(robot: Robot, motion: Motion, result: SegmentationResult, out: Path, title: str) -> None:
    """The timeline figure of ``result`` (joint speed, speed left unexplained, break statistic,
    segments and switches) into the PNG ``out``."""
    import numpy as np

    from taskrec.apps.plots import plot_timeline
    from taskrec.sequence.segmentation import remaining_speed
    from taskrec.velocity import joint_velocities

    speed = np.linalg.norm(joint_velocities(robot, motion).v, axis=1)
    plot_timeline(
        motion.t,
        speed,
        remaining_speed(robot, motion, result),
        result.statistic,
        [(s.start, s.end, s.task_names) for s in result.segments],
        [(d.time, d.kept) for d in result.switches],
        out,
        title=title,
    )
