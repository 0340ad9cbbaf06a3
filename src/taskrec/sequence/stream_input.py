"""The samples of a motion CSV read as a stream of lines (stdin, a file being written).

The lines are those of a motion CSV file (:mod:`taskrec.motion_csv`), read one at a time and
through the same functions as :func:`taskrec.motion.read_motion_file` reads a whole file, so that a
sample is yielded as soon as its line arrives.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np

from taskrec.errors import MotionError
from taskrec.motion_csv import column_order, header_cells, is_skipped, read_preamble, row_values
from taskrec.robot import Robot


def csv_samples(
    lines: Iterable[str], robot: Robot | None, load: Callable[[str], Robot]
) -> tuple[Robot, Iterator[tuple[float, np.ndarray]]]:
    """The robot and the samples ``(t, q)`` (``q`` in model order) of CSV lines as a motion CSV
    file has them (:func:`taskrec.motion.save_motion`): ``#`` comment lines (``# robot: NAME``
    names the robot when ``robot`` is None; ``load`` loads it), a header ``t,<configuration
    names>`` (optional when ``robot`` is given: the columns are then ``t`` and ``q`` in model
    order), then one sample per line. Errors name the line."""
    it = iter(lines)
    preamble = read_preamble(it)
    robot = _stream_robot(preamble.robot, robot, load)
    first_data = preamble.line
    order: list[int] | None = None
    if first_data is not None and header_cells(first_data)[0] == "t":
        try:
            order = column_order(header_cells(first_data)[1:], robot)
        except MotionError as exc:
            raise MotionError(
                f"line {preamble.number}: header does not match robot '{robot.name}': {exc}"
            ) from None
        first_data = None
    return robot, _samples(it, first_data, preamble.number, robot.nq + 1, order)


def _stream_robot(name: str | None, robot: Robot | None, load: Callable[[str], Robot]) -> Robot:
    """The robot of a stream: ``robot`` when given (the stream's ``# robot:`` line, ``name``,
    must agree), else the robot ``name`` loaded by ``load``."""
    if robot is None:
        if name is None:
            raise MotionError("the stream names no robot: give --robot or a '# robot: NAME' line")
        return load(name)
    if name is not None and name != robot.name:
        raise MotionError(f"the stream is for robot '{name}', not '{robot.name}'")
    return robot


def _samples(
    lines: Iterator[str], first: str | None, number: int, width: int, order: list[int] | None
) -> Iterator[tuple[float, np.ndarray]]:
    """The samples ``(t, q)`` of the data lines: ``first`` (line ``number``, when not None)
    then ``lines`` (the lines after it); ``order`` maps the columns of ``q`` to model order
    (None: already in model order)."""
    at = number
    if first is not None:
        yield _sample(first, at, width, order)
    for raw in lines:
        at += 1
        if not is_skipped(raw):
            yield _sample(raw.strip(), at, width, order)


def _sample(line: str, at: int, width: int, order: list[int] | None) -> tuple[float, np.ndarray]:
    """One data line (number ``at``) as ``(t, q)``."""
    try:
        values = row_values(line, width)
    except MotionError as exc:
        raise MotionError(f"line {at}: {exc}") from None
    q = values[1:] if order is None else values[1:][order]
    return float(values[0]), q
