"""``taskrec batch``: every motion file of a folder or glob recognized, in parallel, resumable
(:mod:`taskrec.apps.batch`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_quiet_option,
    add_robot_contacts_candidates,
    contacts_argument,
)
from taskrec.apps.commands.settings_options import add_settings_options, settings_from_args
from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers


def add_parsers(sub: SubParsers) -> None:
    """The ``batch`` subcommand."""
    batch = sub.add_parser(
        "batch", help="recognize every motion file of a folder or glob, in parallel, resumable"
    )
    batch.add_argument("inputs", help="folder of .npz/.csv motions, or a glob ('data/**/*.npz')")
    batch.add_argument("--out", required=True, help="results folder: one JSON per input, summary")
    batch.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="local worker processes (default 1; -1: all cores; at most one per core)",
    )
    batch.add_argument(
        "--force-jobs", action="store_true", help="start --jobs workers even beyond the cores"
    )
    batch.add_argument("--dask", metavar="ADDRESS", help="run on a Dask cluster's scheduler")
    add_robot_contacts_candidates(batch, "robot name or URDF (default: the one each motion names)")
    batch.add_argument(
        "--overwrite", action="store_true", help="recognize again files already done"
    )
    add_quiet_option(batch)
    add_settings_options(batch)
    batch.set_defaults(func=_run_batch_command)


def _run_batch_command(args: argparse.Namespace) -> int:
    """``taskrec batch``: run the batch with a progress bar, report the files that failed
    (exit code 1 if any) and the summary line."""
    from taskrec.apps.batch import BatchOptions, run_batch
    from taskrec.apps.progress import Progress

    options = BatchOptions(
        robot=args.robot,
        contacts=None if args.contacts is None else tuple(contacts_argument(args.contacts) or ()),
        candidates=args.candidates,
        settings=settings_from_args(args),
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
            force_jobs=args.force_jobs,
        )
    for row in summary.failed:
        print(f"taskrec: failed: {row['file']}: {row['error']}", file=sys.stderr)
    if not args.quiet:
        print(summary.line())
    return 1 if summary.failed else 0
