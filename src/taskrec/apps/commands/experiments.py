"""``taskrec paper``, ``taskrec human`` and ``taskrec imitate``: the paper's figures, the
minimum-jerk analysis of a motion-capture clip, and a clip's hand movements on a robot.

A clip is a DeepMimic clip (a name such as ``humanoid3d_punch``, or its ``.txt``/``.json`` file)
or a point capture, by its extension: C3D markers (``.c3d``), a BVH skeleton (``.bvh``), or 3-D
points in a CSV or npz file (``.csv``, ``.npz``); ``--mapping FILE.yaml`` says which points are
the hands, head, feet and pelvis (:mod:`taskrec.human.point_mapping`; built-in defaults
otherwise)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import add_overwrite_option, optional_path

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers


_CLIP_HELP = (
    "DeepMimic clip name (e.g. humanoid3d_punch) or .txt/.json path, or a point capture: "
    ".c3d, .bvh, .csv or .npz"
)


def _add_mapping_option(parser: argparse.ArgumentParser) -> None:
    """``--mapping FILE.yaml``: which capture points are the hands, head, feet and pelvis."""
    parser.add_argument(
        "--mapping",
        help="YAML file naming the capture's points of each body part (right_hand, left_hand, "
        "head, pelvis, pelvis_left, pelvis_right, feet, shoulders; lists are averaged), and "
        "units, up, max_gap; default: Plug-in Gait, SMPL and BVH names",
    )


def add_parsers(sub: SubParsers) -> None:
    """The ``paper``, ``human`` and ``imitate`` subcommands."""
    paper = sub.add_parser("paper", help="reproduce the paper's figures (section III.B, IV)")
    paper.add_argument("--out", required=True, help="folder for the PNGs and summary.json")
    paper.add_argument("--noise", type=float, default=1e-3, help="encoder noise σ [rad]")
    paper.add_argument("--seed", type=int, default=0, help="seed of the noise")
    paper.set_defaults(func=_run_paper_command)

    human = sub.add_parser(
        "human", help="segment a motion-capture clip, fit minimum jerk, recognize its tasks"
    )
    human.add_argument("clip", help=_CLIP_HELP)
    human.add_argument("--out", required=True, help="folder for fig8/fig9 PNGs and the JSON")
    _add_mapping_option(human)
    human.set_defaults(func=_run_human)

    imitate = sub.add_parser("imitate", help="execute a human clip's hand tasks on a robot")
    imitate.add_argument("clip", help=_CLIP_HELP)
    _add_mapping_option(imitate)
    imitate.add_argument("--robot", default="talos", help="robot that imitates (default talos)")
    imitate.add_argument("--out", required=True, help="robot motion file to write (.npz, .csv)")
    imitate.add_argument("--plot", help="also write the side-by-side PNG")
    imitate.add_argument(
        "--reference",
        choices=("reach", "path"),
        default="reach",
        help="hand targets: the recognized minimum-jerk reaches (default) or the scaled path",
    )
    add_overwrite_option(imitate, help="replace existing outputs")
    imitate.set_defaults(func=_run_imitate)


def _run_paper_command(args: argparse.Namespace) -> int:
    """``taskrec paper``: the experiments run into ``--out``, their outcome printed."""
    from taskrec.experiments.paper import run_paper  # matplotlib and the experiments load here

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


def _run_human(args: argparse.Namespace) -> int:
    """``taskrec human``: the clip's report written into ``--out`` and printed."""
    from taskrec.human import format_human_report, human_report

    report = human_report(args.clip, Path(args.out), mapping=optional_path(args.mapping))
    for line in format_human_report(report):
        print(line)
    return 0


def _run_imitate(args: argparse.Namespace) -> int:
    """``taskrec imitate``: the robot's motion written to ``--out`` (and ``--plot``)."""
    from taskrec.human import format_imitation_summary, imitate_clip

    summary = imitate_clip(
        args.clip,
        args.robot,
        Path(args.out),
        optional_path(args.plot),
        args.overwrite,
        reference=args.reference,
        mapping=optional_path(args.mapping),
    )
    for line in format_imitation_summary(summary):
        print(line)
    return 0
