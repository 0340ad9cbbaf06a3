"""``taskrec replay`` and ``taskrec report``: a saved recognition (or segmentation) re-executed and
compared with its motion, and a recognition's HTML report."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_motion_format_options,
    add_overwrite_option,
    add_quiet_option,
    read_motion,
    result_inputs,
    robot_named,
    with_indicator,
)

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers
    from taskrec.motion import Motion
    from taskrec.recognition.replay import ReplayReport
    from taskrec.recognition.replay_run import LeftOut
    from taskrec.recognition.result import RecognitionResult
    from taskrec.robot import Robot
    from taskrec.sequence.segment_replay import SegmentationReplay
    from taskrec.sequence.segments import SegmentationResult


def add_replay_parser(sub: SubParsers) -> None:
    """The ``replay`` subcommand."""
    rep = sub.add_parser(
        "replay", help="re-execute a recognized stack (or a segmentation's stacks) and compare"
    )
    _add_result_inputs(
        rep,
        "recognition result (.json from taskrec recognize) or segmentation (.json from "
        "taskrec segment): told apart by content",
    )
    rep.add_argument("--out", required=True, help="replayed motion file to write (.npz, .csv)")
    rep.add_argument("--robot", help="robot name, URDF or BVH file (default: the result's)")
    add_overwrite_option(rep, help="replace an existing output")
    add_quiet_option(rep, help="no progress indicator")
    rep.set_defaults(func=_run_replay)


def add_report_parser(sub: SubParsers) -> None:
    """The ``report`` subcommand."""
    report = sub.add_parser(
        "report", help="write the HTML report of a recognition (stack, fits, replay)"
    )
    _add_result_inputs(report)
    report.add_argument("--out", required=True, help="HTML file to write")
    report.add_argument("--robot", help="robot name, URDF or BVH file (default: the result's)")
    add_overwrite_option(report, help="replace an existing file")
    add_quiet_option(report)
    report.set_defaults(func=_run_report)


def _add_result_inputs(
    parser: argparse.ArgumentParser,
    help: str = "recognition result (.json from taskrec recognize)",
) -> None:
    """The saved result and the ``--motion`` it was recognized from."""
    parser.add_argument("result", help=help)
    parser.add_argument("--motion", required=True, help="the motion it was recognized from")
    add_motion_format_options(parser)


def _run_replay(args: argparse.Namespace) -> int:
    """``taskrec replay``: a result's (or a segmentation's) replay written to ``--out``, its
    errors beside the never-moving baseline printed."""
    from taskrec.motion import save_motion
    from taskrec.outputs import check_output
    from taskrec.sequence.segments import SegmentationResult
    from taskrec.sequence.segments_file import load_replay_source

    out = Path(args.out)
    check_output(out, (".npz", ".csv"), args.overwrite)
    source = load_replay_source(args.result)
    robot = robot_named(args, source.robot)
    motion = read_motion(args, args.motion, robot)
    label = f"replaying {Path(args.result).name}"
    if isinstance(source, SegmentationResult):
        replayed = _replay_segmentation(args, label, robot, source, motion)
    else:
        replayed = _replay_result(args, label, robot, source, motion)
    save_motion(replayed, out, robot=robot, overwrite=args.overwrite)
    print(f"wrote {out}")
    return 0


def _replay_result(
    args: argparse.Namespace, label: str, robot: Robot, result: RecognitionResult, motion: Motion
) -> Motion:
    """Replay a recognition result, print its measures; the replayed motion."""
    from taskrec.recognition.replay import replay

    report: ReplayReport = with_indicator(args, label, replay, robot, result, motion)
    print(
        f"replayed {len(result.tasks)} task(s) over {motion.duration:g} s: joint RMS "
        f"{report.joint_rms:.2e} rad (max {report.joint_max:.2e} rad), base RMS "
        f"{report.base_rms * 1e3:.2f} mm"
    )
    print(_still_line(report.joint_rms, report.still_rms))
    _print_task_rms(report.task_rms, "")
    _print_left_out(report.left_out, "")
    return report.motion


def _replay_segmentation(
    args: argparse.Namespace,
    label: str,
    robot: Robot,
    segmentation: SegmentationResult,
    motion: Motion,
) -> Motion:
    """Replay a segmentation stack after stack, print its measures overall and per segment;
    the replayed motion."""
    from taskrec.sequence.segment_replay import replay_segmentation

    report: SegmentationReplay = with_indicator(
        args, label, replay_segmentation, robot, segmentation, motion
    )
    print(
        f"replayed {len(report.segments)} segment(s) over {motion.duration:g} s, stacks "
        f"switched at the cuts: joint RMS {report.joint_rms:.2e} rad "
        f"(max {report.joint_max:.2e} rad), base RMS {report.base_rms * 1e3:.2f} mm"
    )
    print(_still_line(report.joint_rms, report.still_rms))
    print(
        f"{'segment':>7} {'start [s]':>9} {'end [s]':>8} {'joint RMS':>10} {'never moving':>13}"
        "  [rad]; below, each task's RMS error vs observed"
    )
    for i, seg in enumerate(report.segments):
        print(
            f"{i + 1:>7} {seg.start:>9.3f} {seg.end:>8.3f} {seg.joint_rms:>10.2e} "
            f"{seg.still_rms:>13.2e}"
        )
        _print_task_rms(seg.task_rms, " " * 10, header=False)
        if seg.capped:
            print(
                f"{' ' * 10}note: gain capped (gain x dt >= 1 cannot run): {', '.join(seg.capped)}"
            )
        _print_left_out(seg.left_out, " " * 10)
    return report.motion


def _still_line(joint_rms: float, still_rms: float) -> str:
    """The never-moving baseline beside the replay's joint RMS [rad], one line."""
    ratio = f", {still_rms / joint_rms:.3g}x the replay's" if joint_rms > 0 else ""
    return f"never moving (the first configuration held): joint RMS {still_rms:.2e} rad{ratio}"


def _print_task_rms(task_rms: dict[str, float], indent: str, header: bool = True) -> None:
    """Each task's RMS error against the observed motion (``undefined``: nowhere defined)."""
    if header:
        print(f"{indent}{'task':<40} {'RMS error vs observed':>22}")
    for name, rms in task_rms.items():
        value = f"{rms:.3e}" if rms == rms else "undefined"  # NaN: nowhere defined
        print(f"{indent}{name:<40} {value:>22}")


def _print_left_out(left_out: list[LeftOut], indent: str) -> None:
    """One line per task left out of the stack where its error was undefined."""
    for item in left_out:
        print(f"{indent}note: {item.line()}")


def _run_report(args: argparse.Namespace) -> int:
    """``taskrec report``: the HTML report of a saved result written to ``--out``."""
    from taskrec.apps.report import write_report
    from taskrec.outputs import check_output

    out = Path(args.out)
    check_output(out, (".html", ".htm"), args.overwrite)
    result, robot, motion = result_inputs(args)
    sources = {"result": args.result, "motion": args.motion}
    work = partial(write_report, overwrite=args.overwrite, sources=sources)
    with_indicator(args, f"writing {out.name}", work, robot, result, motion, out)
    if not args.quiet:
        print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
    return 0
