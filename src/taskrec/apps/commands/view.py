"""``taskrec view``: a motion in 3-D in the browser (the viser viewer), or exported as a static
replay page."""

from __future__ import annotations

import argparse
import sys
from functools import partial
from typing import TYPE_CHECKING

from taskrec.apps.commands.common import (
    add_motion_format_options,
    add_overwrite_option,
    add_quiet_option,
    motion_and_robot,
    optional_path,
    read_motion,
    with_indicator,
)

if TYPE_CHECKING:
    from taskrec.apps.commands.common import SubParsers


def add_parsers(sub: SubParsers) -> None:
    """The ``view`` subcommand."""
    view = sub.add_parser(
        "view", help="show a motion in 3-D in the browser (viser), or export a static page"
    )
    view.add_argument("motion", help="motion file (.npz or .csv)")
    view.add_argument("--compare", help="a second motion drawn translucent (e.g. its replay)")
    view.add_argument("--result", help="recognition result whose targets are drawn as markers")
    view.add_argument(
        "--robot", help="robot name, URDF or BVH file (default: the one the motion names)"
    )
    view.add_argument("--port", type=int, default=8080, help="port to serve on (default 8080)")
    view.add_argument(
        "--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine)"
    )
    view.add_argument("--html", help="write a static replay page (.html) instead of serving")
    add_motion_format_options(view)
    add_overwrite_option(view, help="replace an existing page")
    add_quiet_option(view)
    view.set_defaults(func=_run_view)


def _run_view(args: argparse.Namespace) -> int:
    """``taskrec view``: the static page (``--html``), or the live viewer until Ctrl-C."""
    from taskrec.apps import viewer
    from taskrec.outputs import check_output
    from taskrec.recognition.result import load_result

    html_out = optional_path(args.html)
    if html_out is not None:
        check_output(html_out, (".html", ".htm"), args.overwrite)
    robot, motion = motion_and_robot(args)
    compare = read_motion(args, args.compare, robot) if args.compare else None
    markers: list[viewer.Marker] = []
    if args.result:
        markers = viewer.target_markers(robot, load_result(args.result), motion.q[0])
    if html_out is not None:
        work = partial(
            viewer.export_static_html, compare=compare, markers=markers, overwrite=args.overwrite
        )
        page = with_indicator(args, f"writing {html_out.name}", work, robot, motion, html_out)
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
