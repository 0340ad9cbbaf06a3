"""The ``taskrec`` command line.

Every error caused by the input is printed as one line ``taskrec: error: ...`` on stderr with exit
code 2; no traceback. Output files are never overwritten unless ``--overwrite`` is given.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.apps.plots import plot_task_errors
from taskrec.control.examples import example_stack
from taskrec.control.simulate import add_encoder_noise, task_errors
from taskrec.control.stackfile import Scenario, load_stack_file
from taskrec.errors import TaskrecError
from taskrec.motion import Motion, load_motion, save_motion
from taskrec.outputs import check_output, write_file
from taskrec.recognition.candidates import load_candidates
from taskrec.recognition.pipeline import MIN_SAMPLES, recognize
from taskrec.recognition.replay import replay
from taskrec.recognition.result import RecognitionResult, RecognizedTask, load_result, save_result
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.sequence.segmentation import SegmentationResult
from taskrec.velocity import joint_velocities

#: The stack file the demo runs: the paper's reaching motion (section III.B) on Talos.
DEMO_STACK = "paper_reach_no_task.yaml"
#: Its look-alike, with a left-hand task: the demo tells the two apart.
DEMO_LOOK_ALIKE = "paper_reach_task.yaml"


def _run_scenario(
    scenario: Scenario, out: Path, plot: Path | None, overwrite: bool, quiet: bool = False
) -> None:
    if out.suffix.lower() not in (".npz", ".csv"):
        raise TaskrecError(f"motion file {out} must end in .npz or .csv")
    if plot is not None and plot.suffix.lower() != ".png":
        raise TaskrecError(f"plot file {plot} must end in .png")
    for target in (out, plot):
        if target is None:
            continue
        if target.exists() and not overwrite:
            raise TaskrecError(f"{target} exists; choose another path or pass --overwrite")
        if not target.parent.is_dir():
            raise TaskrecError(f"cannot write {target}: folder {target.parent} does not exist")
    started = time.perf_counter()
    clean = _simulate_with_progress(scenario, quiet)
    elapsed = time.perf_counter() - started
    steps = len(clean.t) - 1
    motion = clean
    if scenario.noise is not None:
        motion = add_encoder_noise(scenario.robot, clean, scenario.noise)
    save_motion(motion, out, robot=scenario.robot, overwrite=overwrite)
    errors = task_errors(scenario.robot, clean, scenario.stack)
    if plot is not None:
        kinds = {t.name: t.kind for t in scenario.stack.tasks}
        plot_task_errors(clean.t, errors, kinds, plot, title=f"Task errors — {out.name}")
    print(
        f"simulated {scenario.robot.name}: {steps} steps of {scenario.dt * 1e3:g} ms "
        f"({scenario.duration:g} s) in {elapsed:.2f} s ({elapsed / steps * 1e3:.2f} ms/step)"
    )
    print(f"{'task':<36} {'kind':<18} {'gain':>6} {'|e(0)|':>10} {'|e(end)|':>10}")
    for task in scenario.stack.tasks:
        e = errors[task.name]
        print(
            f"{task.name:<36} {task.kind:<18} {task.gain:>6g} "
            f"{np.linalg.norm(e[0]):>10.3g} {np.linalg.norm(e[-1]):>10.3g}"
        )
    for event in scenario.events:
        print(f"event at {event.time:g} s: {event.action} {event.task}")
    print(f"wrote {out}" + (f" and {plot}" if plot is not None else ""))


def _simulate_with_progress(scenario: Scenario, quiet: bool) -> Motion:
    """``simulate`` the scenario with a progress bar of its steps (on a terminal, not quiet)."""
    from taskrec.apps.progress import Progress

    with Progress(None, "simulating", unit="step", enabled=False if quiet else None) as bar:
        return scenario.simulate(noisy=False, progress=bar.callback())


def _cmd_simulate(args: argparse.Namespace) -> int:
    scenario = load_stack_file(args.stack)
    plot = Path(args.plot) if args.plot else None
    _run_scenario(scenario, Path(args.out), plot, args.overwrite, args.quiet)
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot) if args.robot else None
    motion = load_motion(args.motion, robot)
    print(
        f"{args.motion}: robot {motion.robot}, {len(motion)} samples, "
        f"{motion.duration:g} s, dt {motion.dt * 1e3:g} ms, nq {motion.q.shape[1]}"
    )
    return 0


def _contacts_argument(text: str | None) -> list[str] | None:
    """``--contacts``: None (detect), ``none`` (no contacts) or a comma-separated frame list."""
    if text is None:
        return None
    if text.strip().lower() == "none":
        return []
    names = [name.strip() for name in text.split(",")]
    if not all(names):
        raise TaskrecError(f"--contacts: empty frame name in '{text}'")
    return names


def _format_target(task: RecognizedTask) -> str:
    if task.kind == "gaze":
        return "point " + _numbers(task.point)
    if task.kind == "orientation":
        return "R " + _numbers(np.asarray(task.target).ravel())
    if task.kind == "pose":
        return "p " + _numbers(task.target["translation"])
    return _numbers(task.target)


def _numbers(values: object) -> str:
    return "[" + ", ".join(f"{v:.3f}" for v in np.asarray(values, dtype=float).ravel()) + "]"


def print_result(result: RecognitionResult) -> None:
    """The recognized stack as a table on stdout."""
    contacts = ", ".join(result.contacts) or "none"
    print(f"robot {result.robot}; contacts: {contacts}")
    print(f"{'prio':>4} {'task':<40} {'kind':<18} {'gain':>7} {'score':>9} {'state':<7} target")
    for task in result.tasks:
        gain = f"{task.gain:.3f}" if task.gain is not None else "-"
        score = f"{task.score:.2e}" if task.score is not None else "-"
        state = "moving" if task.moving else "hold"
        print(
            f"{task.priority:>4} {task.name:<40} {task.kind:<18} {gain:>7} {score:>9} "
            f"{state:<7} {_format_target(task)}"
        )
    shares = " -> ".join(f"{share:.2e}" for share in result.remaining_motion)
    print(f"remaining motion (share of the motion's energy): {shares}")
    stop = result.stop
    print(
        f"stopped: {stop.get('criterion')} (remaining {stop.get('value', 0):.2e}, "
        f"significance threshold {stop.get('threshold', 0):.2e})"
    )
    if not result.complete:
        print(
            "warning: part of the motion is explained by no candidate; the stack above is "
            "incomplete (give more candidates with --candidates)"
        )


def _cmd_recognize(args: argparse.Namespace) -> int:
    if args.follow:
        return _cmd_follow(args)
    if args.motion is None:
        raise TaskrecError("recognize needs a motion file (or --follow to read samples from stdin)")
    json_out = Path(args.json) if args.json else None
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    _check_report_option(args)
    robot, motion = _motion_and_robot(args)
    candidates = load_candidates(args.candidates, robot) if args.candidates else None
    result = _recognize_with_feedback(args, robot, motion, candidates)
    print_result(result)
    if json_out is not None:
        save_result(result, json_out, overwrite=args.overwrite)
        print(f"wrote {json_out}")
    _write_report_option(args, robot, result, motion)
    _recognize_summary(args, result)
    return 0


def _cmd_follow(args: argparse.Namespace) -> int:
    """``recognize --follow``: samples from a CSV stream (stdin, or the motion file given),
    events printed as they happen, the segments at the end (and in ``--json``)."""
    from taskrec.sequence.stream import Recognizer, csv_samples, segments_json

    json_out = Path(args.json) if args.json else None
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    if args.report:
        raise TaskrecError("--report needs a whole motion; it does not combine with --follow")
    robot = load_robot(args.robot) if args.robot else None
    source = sys.stdin if args.motion in (None, "-") else open(args.motion, encoding="utf-8")
    with source:
        robot, samples = csv_samples(source, robot, load_robot)
        candidates = load_candidates(args.candidates, robot) if args.candidates else None
        recognizer = Recognizer(robot, candidates, _contacts_argument(args.contacts))
        for t, q in samples:
            for event in recognizer.push(t, q):
                print(event.line(), flush=True)
    if recognizer.samples == 0:
        raise TaskrecError("the stream has no samples")
    for event in recognizer.flush():
        print(event.line(), flush=True)
    if not recognizer.segments:
        raise TaskrecError(
            f"too few samples to recognize tasks: {recognizer.samples} (at least {MIN_SAMPLES})"
        )
    if not args.quiet:
        for seg in recognizer.segments:
            moving = ", ".join(t.name for t in seg.result.moving) or "(still)"
            print(f"segment {seg.start:.3f}-{seg.end:.3f} s: {moving}")
    if json_out is not None:
        text = json.dumps(segments_json(robot.name, recognizer.segments), indent=2)
        write_file(json_out, text.encode("utf-8"), args.overwrite)
        print(f"wrote {json_out}")
    return 0


def print_segmentation(result: SegmentationResult) -> None:
    """The segments and their moving tasks as a table on stdout."""
    print(f"robot {result.robot}: {len(result.segments)} segment(s)")
    print(f"{'start [s]':>9} {'end [s]':>8}  moving tasks (gain 1/s); holds")
    for seg in result.segments:
        moving = ", ".join(
            f"{t.name} ({t.gain:.2f})" if t.gain is not None else t.name for t in seg.result.moving
        )
        holds = ", ".join(t.name for t in seg.result.tasks if not t.moving)
        print(
            f"{seg.start:>9.3f} {seg.end:>8.3f}  {moving or '(still)'}"
            + (f"; {holds}" if holds else "")
        )
    kept = sum(d.kept for d in result.switches)
    merged = len(result.switches) - kept
    print(f"candidate switches: {len(result.switches)}, kept {kept}, merged {merged}")


def _cmd_segment(args: argparse.Namespace) -> int:
    from taskrec.apps.plots import plot_timeline
    from taskrec.sequence.segmentation import remaining_speed, save_segmentation, segment

    json_out = Path(args.json) if args.json else None
    plot_out = Path(args.plot) if args.plot else None
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    if plot_out is not None:
        check_output(plot_out, (".png",), args.overwrite)
    robot, motion = _motion_and_robot(args)
    candidates = load_candidates(args.candidates, robot) if args.candidates else None
    label = f"segmenting {Path(args.motion).name}"
    contacts = _contacts_argument(args.contacts)
    result = _with_indicator(args, label, segment, robot, motion, contacts, candidates)
    print_segmentation(result)
    if json_out is not None:
        save_segmentation(result, json_out, overwrite=args.overwrite)
        print(f"wrote {json_out}")
    if plot_out is not None:
        speed = np.linalg.norm(joint_velocities(robot, motion).v, axis=1)
        plot_timeline(
            motion.t,
            speed,
            remaining_speed(robot, motion, result),
            result.statistic,
            [(s.start, s.end, s.task_names) for s in result.segments],
            [(d.time, d.kept) for d in result.switches],
            plot_out,
            title=f"Segmentation of {Path(args.motion).name}",
        )
        print(f"wrote {plot_out}")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    out = Path(args.out)
    check_output(out, (".npz", ".csv"), args.overwrite)
    result, robot, motion = _result_inputs(args)
    report = _with_indicator(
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


def _cmd_paper(args: argparse.Namespace) -> int:
    from taskrec.experiments.paper import (
        run_paper,  # matplotlib and the experiments load only when asked
    )

    out_dir = Path(args.out)
    print(f"paper: reproducing section III.B and IV on Talos into {out_dir} (σ = {args.noise:g})")
    summary = run_paper(out_dir, noise=args.noise, seed=args.seed)
    pair = summary["look_alike_pair"]
    verdict = "told apart" if pair["told_apart"] else "NOT told apart"
    print(f"look-alike pair {verdict}: left-hand tasks {pair['left_hand_tasks_in_task_motion']}")
    for name, experiment in summary["experiments"].items():
        tasks = ", ".join(t["name"] for t in experiment["recognized_tasks"])
        print(f"  {name}: {tasks}")
    for figure in summary["figures"]:
        print(f"wrote {out_dir / figure}")
    print(f"wrote {out_dir / 'summary.json'} ({summary['runtime_s']:.1f} s)")
    return 0


def _cmd_imitate(args: argparse.Namespace) -> int:
    from taskrec.human.imitation import format_imitation_summary, imitate_clip

    plot = Path(args.plot) if args.plot else None
    summary = imitate_clip(
        args.clip, args.robot, Path(args.out), plot, args.overwrite, reference=args.reference
    )
    for line in format_imitation_summary(summary):
        print(line)
    return 0


def _cmd_human(args: argparse.Namespace) -> int:
    from taskrec.human.analysis import format_human_report, human_report

    report = human_report(args.clip, Path(args.out))
    for line in format_human_report(report):
        print(line)
    return 0


def _fresh_directory(base: Path) -> Path:
    """``base``, or ``base_2``, ``base_3``... : the first that does not exist yet."""
    candidate, k = base, 1
    while candidate.exists():
        k += 1
        candidate = base.with_name(f"{base.name}_{k}")
    return candidate


def _cmd_demo(args: argparse.Namespace) -> int:
    out_dir = _fresh_directory(Path(args.out))
    out_dir.mkdir(parents=True)
    stack = example_stack(DEMO_STACK)
    print(f"demo: the paper's reaching motion on Talos ({stack.name})")
    scenario = load_stack_file(stack)
    _run_scenario(scenario, out_dir / "reach.npz", out_dir / "reach_errors.png", False)
    print("\ndemo: its look-alike, the same reach with the left hand driven too")
    task_scenario = load_stack_file(example_stack(DEMO_LOOK_ALIKE))
    _run_scenario(task_scenario, out_dir / "reach_task.npz", None, False)
    for name in ("reach", "reach_task"):
        motion = load_motion(out_dir / f"{name}.npz")
        print(f"\nrecognized from {name}.npz:")
        result = recognize(scenario.robot, motion)
        print_result(result)
        save_result(result, out_dir / f"{name}_recognized.json")
    print(
        "\nthe two motions look alike (left-hand paths within 3 cm), yet only the second one "
        f"leaves motion after the right hand's null space: see {out_dir}/*_recognized.json"
    )
    return 0


def _with_indicator(args: argparse.Namespace, label: str, work: Any, *inputs: Any) -> Any:
    """``work(*inputs)`` under an activity indicator (on a terminal, not ``--quiet``)."""
    from taskrec.apps.progress import Working

    with Working(label, enabled=False if getattr(args, "quiet", False) else None):
        return work(*inputs)


def _recognize_with_feedback(
    args: argparse.Namespace, robot: object, motion: object, candidates: object
) -> RecognitionResult:
    """``recognize`` with an activity indicator (on a terminal, not ``--quiet``)."""
    contacts = _contacts_argument(args.contacts)
    label = f"recognizing {Path(args.motion).name}"
    return _with_indicator(args, label, recognize, robot, motion, contacts, candidates)


def _recognize_summary(args: argparse.Namespace, result: RecognitionResult) -> None:
    """The one-line summary ending ``taskrec recognize`` (not with ``--quiet``)."""
    if args.quiet:
        return
    seconds = result.info.get("seconds", float("nan"))
    state = "complete" if result.complete else "INCOMPLETE"
    print(
        f"recognized {len(result.tasks)} task(s) ({len(result.moving)} moving) from "
        f"{result.info.get('samples', '?')} samples in {seconds:.1f} s, {state}"
    )


def _check_report_option(args: argparse.Namespace) -> None:
    """``recognize --report``: refuse a bad report path before any work."""
    if getattr(args, "report", None):
        check_output(Path(args.report), (".html", ".htm"), args.overwrite)


def _write_report_option(
    args: argparse.Namespace, robot: object, result: RecognitionResult, motion: object
) -> None:
    """``recognize --report``: write the HTML report of the result just recognized."""
    if not getattr(args, "report", None):
        return
    from taskrec.apps.report import write_report

    out = Path(args.report)
    write_report(robot, result, motion, out, args.overwrite, sources={"motion": args.motion})
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")


def _motion_and_robot(args: argparse.Namespace) -> tuple[Robot, Motion]:
    """The robot (``--robot``, else the one the motion file names) and the motion, checked."""
    robot = load_robot(args.robot) if args.robot else None
    motion = load_motion(args.motion, robot)
    return robot or load_robot(motion.robot), motion


def _result_inputs(args: argparse.Namespace) -> tuple[RecognitionResult, Robot, Motion]:
    """A saved result, its robot (``--robot``, else the result's) and the ``--motion``."""
    result = load_result(args.result)
    robot = load_robot(args.robot or result.robot)
    return result, robot, load_motion(args.motion, robot)


def _add_recognition_inputs(parser: argparse.ArgumentParser, motion_optional: bool = False) -> None:
    """The motion, robot, contacts and candidates arguments of recognize and segment."""
    if motion_optional:
        parser.add_argument(
            "motion", nargs="?", help="motion file (.npz or .csv; with --follow: CSV, '-' stdin)"
        )
    else:
        parser.add_argument("motion", help="motion file (.npz or .csv)")
    parser.add_argument("--robot", help="robot name or URDF (default: the one the motion names)")
    parser.add_argument(
        "--contacts",
        help="comma-separated frames held fixed, or 'none' (default: detected among the feet)",
    )
    parser.add_argument("--candidates", help="candidate file (YAML or JSON list of tasks)")


def _add_quiet_option(
    parser: argparse.ArgumentParser, help: str = "no progress bar and no closing summary line"
) -> None:
    parser.add_argument("--quiet", action="store_true", help=help)


def _add_report_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--report", help="also write the HTML report to this file (.html)")


def _cmd_report(args: argparse.Namespace) -> int:
    from taskrec.apps.report import write_report

    out = Path(args.out)
    check_output(out, (".html", ".htm"), args.overwrite)
    result, robot, motion = _result_inputs(args)
    sources = {"result": args.result, "motion": args.motion}
    label = f"writing {out.name}"
    _with_indicator(
        args, label, write_report, robot, result, motion, out, args.overwrite, None, sources
    )
    if not args.quiet:
        print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
    return 0


def _add_report_parser(sub: argparse._SubParsersAction) -> None:
    report = sub.add_parser(
        "report", help="write the HTML report of a recognition (stack, fits, replay)"
    )
    report.add_argument("result", help="recognition result (.json from taskrec recognize)")
    report.add_argument("--motion", required=True, help="the motion it was recognized from")
    report.add_argument("--out", required=True, help="HTML file to write")
    report.add_argument("--robot", help="robot name or URDF (default: the result's)")
    report.add_argument("--overwrite", action="store_true", help="replace an existing file")
    _add_quiet_option(report)
    report.set_defaults(func=_cmd_report)


def _cmd_view(args: argparse.Namespace) -> int:
    from taskrec.apps import viewer

    html_out = Path(args.html) if args.html else None
    if html_out is not None:
        check_output(html_out, (".html", ".htm"), args.overwrite)
    robot, motion = _motion_and_robot(args)
    compare = load_motion(args.compare, robot) if args.compare else None
    markers = []
    if args.result:
        markers = viewer.target_markers(robot, load_result(args.result), motion.q[0])
    if html_out is not None:
        label = f"writing {html_out.name}"
        page = _with_indicator(
            args,
            label,
            viewer.export_static_html,
            robot,
            motion,
            html_out,
            compare,
            markers,
            args.overwrite,
        )
        if not args.quiet:
            print(f"wrote {page} ({page.stat().st_size / 1e6:.1f} MB), plays offline")
        return 0
    live = viewer.LiveViewer(robot, motion, compare, markers, host=args.host, port=args.port)
    print(f"viewer: {live.url} ({len(motion)} samples, {motion.duration:g} s); Ctrl-C to stop")
    sys.stdout.flush()
    try:
        live.serve_until_interrupted()
    finally:
        live.close()
    print("viewer stopped")
    return 0


def _add_view_parser(sub: argparse._SubParsersAction) -> None:
    view = sub.add_parser(
        "view", help="show a motion in 3-D in the browser (viser), or export a static page"
    )
    view.add_argument("motion", help="motion file (.npz or .csv)")
    view.add_argument("--compare", help="a second motion drawn translucent (e.g. its replay)")
    view.add_argument("--result", help="recognition result whose targets are drawn as markers")
    view.add_argument("--robot", help="robot name or URDF (default: the one the motion names)")
    view.add_argument("--port", type=int, default=8080, help="port to serve on (default 8080)")
    view.add_argument(
        "--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine)"
    )
    view.add_argument("--html", help="write a static replay page (.html) instead of serving")
    view.add_argument("--overwrite", action="store_true", help="replace an existing page")
    _add_quiet_option(view)
    view.set_defaults(func=_cmd_view)


def _cmd_batch(args: argparse.Namespace) -> int:
    from taskrec.apps.batch import BatchOptions, run_batch
    from taskrec.apps.progress import Progress

    options = BatchOptions(
        robot=args.robot,
        contacts=None if args.contacts is None else tuple(_contacts_argument(args.contacts) or ()),
        candidates=args.candidates,
    )
    if args.candidates and not Path(args.candidates).is_file():
        raise TaskrecError(f"candidate file not found: {args.candidates}")
    enabled = None if not args.quiet else False
    with Progress(None, "batch", unit="file", enabled=enabled) as bar:
        summary = run_batch(
            args.inputs,
            Path(args.out),
            options,
            jobs=args.jobs,
            dask_address=args.dask,
            overwrite=args.overwrite,
            progress=bar.callback(),
        )
    for row in summary.failed:
        print(f"taskrec: failed: {row['file']}: {row['error']}", file=sys.stderr)
    if not args.quiet:
        print(summary.line())
    return 1 if summary.failed else 0


def _add_batch_parser(sub: argparse._SubParsersAction) -> None:
    batch = sub.add_parser(
        "batch", help="recognize every motion file of a folder or glob, in parallel, resumable"
    )
    batch.add_argument("inputs", help="folder of .npz/.csv motions, or a glob ('data/**/*.npz')")
    batch.add_argument("--out", required=True, help="results folder: one JSON per input, summary")
    batch.add_argument(
        "--jobs", type=int, default=1, help="local worker processes (default 1; -1: all cores)"
    )
    batch.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster's scheduler")
    batch.add_argument("--robot", help="robot name or URDF (default: the one each motion names)")
    batch.add_argument(
        "--contacts",
        help="comma-separated frames held fixed, or 'none' (default: detected among the feet)",
    )
    batch.add_argument("--candidates", help="candidate file (YAML or JSON list of tasks)")
    batch.add_argument(
        "--overwrite", action="store_true", help="recognize again files already done"
    )
    _add_quiet_option(batch)
    batch.set_defaults(func=_cmd_batch)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``taskrec`` command."""
    parser = argparse.ArgumentParser(
        prog="taskrec",
        description="Recognize which tasks (controllers) produced a humanoid motion.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser(
        "demo", help="simulate the paper's look-alike reaching motions on Talos and recognize them"
    )
    demo.add_argument(
        "--out",
        default="taskrec_demo",
        help="output folder (a new one, suffixed _2, _3... if it exists)",
    )
    demo.set_defaults(func=_cmd_demo)

    info = sub.add_parser("info", help="check a motion file and summarize it")
    info.add_argument("motion", help="motion file (.npz or .csv)")
    info.add_argument("--robot", help="robot to check it against (default: the one it names)")
    info.set_defaults(func=_cmd_info)

    sim = sub.add_parser("simulate", help="simulate a stack file into a motion file")
    sim.add_argument("stack", help="stack file (.yaml, .yml or .json)")
    sim.add_argument("--out", required=True, help="motion file to write (.npz or .csv)")
    sim.add_argument("--plot", help="also write a PNG of the task errors")
    sim.add_argument("--overwrite", action="store_true", help="replace existing output files")
    _add_quiet_option(sim, help="no progress bar")
    sim.set_defaults(func=_cmd_simulate)

    rec = sub.add_parser("recognize", help="recognize the stack of tasks behind a motion")
    _add_recognition_inputs(rec, motion_optional=True)
    rec.add_argument(
        "--follow",
        action="store_true",
        help="read samples as CSV lines (stdin, or the motion file) and print events as they "
        "happen",
    )
    rec.add_argument("--json", help="write the result as JSON to this file")
    rec.add_argument("--overwrite", action="store_true", help="replace existing output files")
    _add_report_option(rec)
    _add_quiet_option(rec)
    rec.set_defaults(func=_cmd_recognize)

    seg = sub.add_parser("segment", help="cut a motion where its stack changes, recognize each")
    _add_recognition_inputs(seg)
    seg.add_argument("--json", help="write the segments as JSON to this file")
    seg.add_argument("--plot", help="write the timeline figure to this PNG file")
    seg.add_argument("--overwrite", action="store_true", help="replace existing output files")
    _add_quiet_option(seg, help="no progress indicator")
    seg.set_defaults(func=_cmd_segment)

    rep = sub.add_parser("replay", help="re-execute a recognized stack and compare")
    rep.add_argument("result", help="recognition result (.json from taskrec recognize)")
    rep.add_argument("--motion", required=True, help="the motion it was recognized from")
    rep.add_argument("--out", required=True, help="replayed motion file to write (.npz, .csv)")
    rep.add_argument("--robot", help="robot name or URDF (default: the result's)")
    rep.add_argument("--overwrite", action="store_true", help="replace an existing output")
    _add_quiet_option(rep, help="no progress indicator")
    rep.set_defaults(func=_cmd_replay)

    paper = sub.add_parser("paper", help="reproduce the paper's figures (section III.B, IV)")
    paper.add_argument("--out", required=True, help="folder for the PNGs and summary.json")
    paper.add_argument("--noise", type=float, default=1e-3, help="encoder noise σ [rad]")
    paper.add_argument("--seed", type=int, default=0, help="seed of the noise")
    paper.set_defaults(func=_cmd_paper)

    human = sub.add_parser(
        "human", help="segment a motion-capture clip, fit minimum jerk, recognize its tasks"
    )
    human.add_argument("clip", help="DeepMimic clip name (e.g. humanoid3d_punch) or JSON path")
    human.add_argument("--out", required=True, help="folder for fig8/fig9 PNGs and the JSON")
    human.set_defaults(func=_cmd_human)

    imitate = sub.add_parser("imitate", help="execute a human clip's hand tasks on a robot")
    imitate.add_argument("clip", help="DeepMimic clip name (e.g. humanoid3d_punch) or JSON path")
    imitate.add_argument("--robot", default="talos", help="robot that imitates (default talos)")
    imitate.add_argument("--out", required=True, help="robot motion file to write (.npz, .csv)")
    imitate.add_argument("--plot", help="also write the side-by-side PNG")
    imitate.add_argument(
        "--reference",
        choices=("reach", "path"),
        default="reach",
        help="hand targets: the recognized minimum-jerk reaches (default) or the scaled path",
    )
    imitate.add_argument("--overwrite", action="store_true", help="replace existing outputs")
    imitate.set_defaults(func=_cmd_imitate)
    _add_batch_parser(sub)
    _add_report_parser(sub)
    _add_view_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``taskrec`` console script; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except TaskrecError as exc:
        print(f"taskrec: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(
            f"taskrec: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
            file=sys.stderr,
        )
        return 2
    except (RecursionError, MemoryError) as exc:
        print(
            f"taskrec: error: input too large or too deeply nested ({type(exc).__name__})",
            file=sys.stderr,
        )
        return 2
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. head)
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("taskrec: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
