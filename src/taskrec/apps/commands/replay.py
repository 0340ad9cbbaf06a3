"""``taskrec replay`` and ``taskrec report``: a saved recognition re-executed and compared with
its motion, and its HTML report."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_motion_format_options,
    add_overwrite_option,
    add_quiet_option,
    result_inputs,
    with_indicator,
)

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers


def add_replay_parser(sub: SubParsers) -> None:
    """The ``replay`` subcommand."""
    rep = sub.add_parser("replay", help="re-execute a recognized stack and compare")
    _add_result_inputs(rep)
    rep.add_argument("--out", required=True, help="replayed motion file to write (.npz, .csv)")
    rep.add_argument("--robot", help="robot name or URDF (default: the result's)")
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
    report.add_argument("--robot", help="robot name or URDF (default: the result's)")
    add_overwrite_option(report, help="replace an existing file")
    add_quiet_option(report)
    report.set_defaults(func=_run_report)


def _add_result_inputs(parser: argparse.ArgumentParser) -> None:
    """The saved result and the ``--motion`` it was recognized from."""
    parser.add_argument("result", help="recognition result (.json from taskrec recognize)")
    parser.add_argument("--motion", required=True, help="the motion it was recognized from")
    add_motion_format_options(parser)


def _run_replay(args: argparse.Namespace) -> int:
    """``taskrec replay``: the replayed motion written to ``--out``, its errors printed."""
    from taskrec.motion import save_motion
    from taskrec.outputs import check_output
    from taskrec.recognition.replay import replay

    out = Path(args.out)
    check_output(out, (".npz", ".csv"), args.overwrite)
    result, robot, motion = result_inputs(args)
    report = with_indicator(
        args, f"replaying {Path(args.result).name}", replay, robot, result, motion
    )
    save_motion(report.motion, out, robot=robot, overwrite=args.overwrite)
    print(
        f"replayed {len(result.tasks)} task(s) over {motion.duration:g} s: joint RMS "
        f"{report.joint_rms:.2e} rad (max {report.joint_max:.2e} rad), base RMS "
        f"{report.base_rms * 1e3:.2f} mm"
    )
    print(f"{'task':<40} {'RMS error vs observed':>22}")
    for name, rms in report.task_rms.items():
        print(f"{name:<40} {rms:>22.3e}")
    print(f"wrote {out}")
    return 0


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
