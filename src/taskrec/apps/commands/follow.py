"""``taskrec recognize --follow``: samples read from a CSV stream (stdin or a file), the stack's
events printed as they happen, the segments at the end (and in ``--json``)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING, TextIO

from taskrec.apps.commands.common import contacts_argument, optional_path
from taskrec.apps.commands.settings_options import settings_from_args
from taskrec.errors import TaskrecError

if TYPE_CHECKING:
    from taskrec.robot import Robot
    from taskrec.sequence.settings import StreamSettings
    from taskrec.sequence.stream import Recognizer


def run_follow(args: argparse.Namespace) -> int:
    """``recognize --follow``: follow the stream, then print and write its segments."""
    from taskrec.outputs import check_output, write_file
    from taskrec.robots import load_robot
    from taskrec.sequence.stream_events import segments_json

    json_out = optional_path(args.json)
    if json_out is not None:
        check_output(json_out, (".json",), args.overwrite)
    if args.report:
        raise TaskrecError("--report needs a whole motion; it does not combine with --follow")
    settings = _stream_settings(args)
    robot = load_robot(args.robot) if args.robot else None
    recognizer = _follow_stream(args, robot, settings)
    if not args.quiet:
        for seg in recognizer.segments:
            moving = ", ".join(t.name for t in seg.result.moving) or "(still)"
            print(f"segment {seg.start:.3f}-{seg.end:.3f} s: {moving}")
    if json_out is not None:
        text = json.dumps(segments_json(recognizer.robot.name, recognizer.segments), indent=2)
        write_file(json_out, text.encode("utf-8"), args.overwrite)
        print(f"wrote {json_out}")
    return 0


def _follow_stream(
    args: argparse.Namespace, robot: Robot | None, settings: StreamSettings | None
) -> Recognizer:
    """Push every sample of the stream (stdin for no motion or ``-``, else the motion file)
    into a :class:`~taskrec.sequence.stream.Recognizer`, printing its events, and flush it.

    Raises:
        TaskrecError: The stream has no samples, or too few to recognize tasks.
    """
    from taskrec.recognition.candidates import load_candidates
    from taskrec.recognition.pipeline import MIN_SAMPLES
    from taskrec.robots import load_robot
    from taskrec.sequence.stream import Recognizer
    from taskrec.sequence.stream_input import csv_samples

    name = "stdin" if args.motion in (None, "-") else args.motion
    source = sys.stdin if args.motion in (None, "-") else open(args.motion, encoding="utf-8")
    with source:
        stream_robot, samples = csv_samples(bounded_lines(source, name), robot, load_robot)
        candidates = load_candidates(args.candidates, stream_robot) if args.candidates else None
        recognizer = Recognizer(
            stream_robot, candidates, contacts_argument(args.contacts), settings=settings
        )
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
    return recognizer


def _stream_settings(args: argparse.Namespace) -> StreamSettings | None:
    """The stream's settings with the recognition settings the options ask for (None: the
    defaults, as without the options)."""
    recognition = settings_from_args(args)
    if recognition is None:
        return None
    from taskrec.sequence.settings import SegmentationSettings, StreamSettings

    return StreamSettings(segmentation=SegmentationSettings(recognition=recognition))


#: Longest line of a followed stream [characters]: a sample of a 100-joint robot is 2 kB.
MAX_LINE = 1_000_000


def bounded_lines(source: TextIO, name: str) -> Iterator[str]:
    """The lines of ``source`` (named ``name`` in errors) as they arrive, each at most
    :data:`MAX_LINE` characters: bytes that are not UTF-8 or a line that never ends (a device
    such as ``/dev/zero``) are a one-line :class:`~taskrec.errors.MotionError`."""
    from taskrec.errors import MotionError

    number = 0
    while True:
        try:
            line = source.readline(MAX_LINE + 1)
        except UnicodeDecodeError:
            raise MotionError(f"{name}: line {number + 1} is not UTF-8 text") from None
        if not line:
            return
        number += 1
        if len(line) > MAX_LINE:
            raise MotionError(f"{name}: line {number} is longer than {MAX_LINE} characters")
        yield line
