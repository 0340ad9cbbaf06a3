"""``taskrec demo``: the paper's look-alike reaching motions on Talos, simulated and told apart
by recognition."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers

#: The stack file the demo runs: the paper's reaching motion (section III.B) on Talos.
DEMO_STACK = "paper_reach_no_task.yaml"
#: Its look-alike, with a left-hand task: the demo tells the two apart.
DEMO_LOOK_ALIKE = "paper_reach_task.yaml"


def add_parsers(sub: SubParsers) -> None:
    """The ``demo`` subcommand."""
    demo = sub.add_parser(
        "demo", help="simulate the paper's look-alike reaching motions on Talos and recognize them"
    )
    demo.add_argument(
        "--out",
        default="taskrec_demo",
        help="output folder (a new one, suffixed _2, _3... if it exists)",
    )
    demo.set_defaults(func=_run_demo)


def _run_demo(args: argparse.Namespace) -> int:
    """``taskrec demo``: both motions simulated into a fresh ``--out`` folder, recognized, and
    their results saved beside them."""
    from taskrec.apps.commands.recognize import print_result
    from taskrec.apps.commands.simulate import run_scenario
    from taskrec.control.examples import example_stack
    from taskrec.control.stackfile import load_stack_file
    from taskrec.importers.load import load_motion
    from taskrec.recognition.pipeline import recognize
    from taskrec.recognition.result import save_result

    out_dir = _fresh_directory(Path(args.out))
    out_dir.mkdir(parents=True)
    stack = example_stack(DEMO_STACK)
    print(f"demo: the paper's reaching motion on Talos ({stack.name})")
    scenario = load_stack_file(stack)
    run_scenario(scenario, out_dir / "reach.npz", out_dir / "reach_errors.png", False)
    print("\ndemo: its look-alike, the same reach with the left hand driven too")
    task_scenario = load_stack_file(example_stack(DEMO_LOOK_ALIKE))
    run_scenario(task_scenario, out_dir / "reach_task.npz", None, False)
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


def _fresh_directory(base: Path) -> Path:
    """``base``, or ``base_2``, ``base_3``... : the first that does not exist yet."""
    candidate, k = base, 1
    while candidate.exists():
        k += 1
        candidate = base.with_name(f"{base.name}_{k}")
    return candidate
