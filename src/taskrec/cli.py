"""The ``taskrec`` command line.

Every error caused by the input is printed as one line ``taskrec: error: ...`` on stderr with exit
code 2; no traceback. Output files are never overwritten unless ``--overwrite`` is given.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.motion import load_motion, save_motion
from taskrec.plots import plot_task_errors
from taskrec.robots import load_robot
from taskrec.simulate import add_encoder_noise, simulate, task_errors
from taskrec.stackfile import Scenario, load_stack_file

#: The stack file the demo runs: the paper's reaching motion (section III.B) on Talos.
DEMO_STACK = "paper_reach_no_task.yaml"


def example_stack(name: str) -> Path:
    """Path of a stack file shipped with taskrec (``taskrec/data/stacks``)."""
    path = Path(str(resources.files("taskrec") / "data" / "stacks" / name))
    if not path.is_file():
        raise TaskrecError(f"no shipped stack file named '{name}'")
    return path


def _run_scenario(scenario: Scenario, out: Path, plot: Path | None, overwrite: bool) -> None:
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
    clean = simulate(scenario.robot, scenario.q0, scenario.stack, scenario.dt, scenario.duration)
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
    print(f"wrote {out}" + (f" and {plot}" if plot is not None else ""))


def _cmd_simulate(args: argparse.Namespace) -> int:
    scenario = load_stack_file(args.stack)
    _run_scenario(scenario, Path(args.out), Path(args.plot) if args.plot else None, args.overwrite)
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot) if args.robot else None
    motion = load_motion(args.motion, robot)
    print(
        f"{args.motion}: robot {motion.robot}, {len(motion)} samples, "
        f"{motion.duration:g} s, dt {motion.dt * 1e3:g} ms, nq {motion.q.shape[1]}"
    )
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
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``taskrec`` command."""
    parser = argparse.ArgumentParser(
        prog="taskrec",
        description="Recognize which tasks (controllers) produced a humanoid motion.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="simulate the paper's reaching motion on Talos")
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
    sim.set_defaults(func=_cmd_simulate)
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
    except KeyboardInterrupt:
        print("taskrec: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
