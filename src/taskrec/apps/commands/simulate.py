"""``taskrec simulate`` and ``taskrec info``: a stack file into a motion file, and a motion
file checked and summarized."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_motion_format_options,
    add_overwrite_option,
    add_quiet_option,
    motion_and_robot,
    optional_path,
)
from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    import numpy as np

    from taskrec.apps.commands.common import SubParsers
    from taskrec.control.stackfile import Scenario
    from taskrec.motion import Motion


def add_parsers(sub: SubParsers) -> None:
    """The ``info`` and ``simulate`` subcommands."""
    info = sub.add_parser("info", help="check a motion file and summarize it")
    info.add_argument("motion", help="motion file (.npz or .csv)")
    info.add_argument("--robot", help="robot to check it against (default: the one it names)")
    add_motion_format_options(info)
    info.set_defaults(func=run_info)

    sim = sub.add_parser("simulate", help="simulate a stack file into a motion file")
    sim.add_argument("stack", help="stack file (.yaml, .yml or .json)")
    sim.add_argument("--out", required=True, help="motion file to write (.npz or .csv)")
    sim.add_argument("--plot", help="also write a PNG of the task errors")
    sim.add_argument(
        "--max-duration",
        type=float,
        help="longest simulation accepted [s] (default 600; its steps are capped at 1000 per "
        "second of it, at least the default 600 000)",
    )
    add_overwrite_option(sim)
    add_quiet_option(sim, help="no progress bar")
    sim.set_defaults(func=_run_simulate)


def run_info(args: argparse.Namespace) -> int:
    """``taskrec info``: one line on the motion file (robot, samples, duration, step, nq)."""
    _, motion = motion_and_robot(args)
    print(
        f"{args.motion}: robot {motion.robot}, {len(motion)} samples, "
        f"{motion.duration:g} s, dt {motion.dt * 1e3:g} ms, nq {motion.q.shape[1]}"
    )
    return 0


def _run_simulate(args: argparse.Namespace) -> int:
    """``taskrec simulate``: the stack file simulated into ``--out`` (and ``--plot``)."""
    from taskrec.control.stackfile import MAX_STACK_STEPS, load_stack_file

    if args.max_duration is None:
        scenario = load_stack_file(args.stack)
    else:
        if not (math.isfinite(args.max_duration) and args.max_duration > 0):
            raise TaskrecError(
                f"--max-duration must be a finite time > 0 s, not {args.max_duration:g}"
            )
        steps = max(MAX_STACK_STEPS, int(1000 * args.max_duration))
        scenario = load_stack_file(args.stack, args.max_duration, steps)
    run_scenario(scenario, Path(args.out), optional_path(args.plot), args.overwrite, args.quiet)
    return 0


def run_scenario(
    scenario: Scenario, out: Path, plot: Path | None, overwrite: bool, quiet: bool = False
) -> None:
    """Simulate ``scenario`` (encoder noise added if it has some) into the motion file ``out``,
    plot its task errors into the PNG ``plot`` (if given) and print a table of them."""
    from taskrec.control.simulate import add_encoder_noise, task_errors
    from taskrec.motion import save_motion

    _check_scenario_outputs(out, plot, overwrite)
    started = time.perf_counter()
    clean = _simulate_with_progress(scenario, quiet)
    elapsed = time.perf_counter() - started
    motion = clean
    if scenario.noise is not None:
        motion = add_encoder_noise(scenario.robot, clean, scenario.noise)
    save_motion(motion, out, robot=scenario.robot, overwrite=overwrite)
    errors = task_errors(scenario.robot, clean, scenario.stack)
    if plot is not None:
        from taskrec.apps.plots import plot_task_errors

        kinds = {t.name: t.kind for t in scenario.stack.tasks}
        plot_task_errors(clean.t, errors, kinds, plot, title=f"Task errors — {out.name}")
    _print_simulation(scenario, len(clean.t) - 1, elapsed, errors)
    print(f"wrote {out}" + (f" and {plot}" if plot is not None else ""))


def _check_scenario_outputs(out: Path, plot: Path | None, overwrite: bool) -> None:
    """Refuse bad output paths (suffix, existing file, missing folder) before any work."""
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


def _print_simulation(
    scenario: Scenario, steps: int, elapsed: float, errors: dict[str, np.ndarray]
) -> None:
    """The timing line, the table of task errors (``errors[name]`` of shape ``(T, dim)``) at
    the start and the end, and the scenario's events."""
    import numpy as np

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


def _simulate_with_progress(scenario: Scenario, quiet: bool) -> Motion:
    """``simulate`` the scenario with a progress bar of its steps (on a terminal, not quiet)."""
    from taskrec.apps.progress import Progress

    with Progress(None, "simulating", unit="step", enabled=False if quiet else None) as bar:
        return scenario.simulate(noisy=False, progress=bar.callback())
