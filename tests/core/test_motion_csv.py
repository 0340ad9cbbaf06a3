"""The motion CSV format line by line: comment lines, header columns, data rows, text."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import MotionError
from taskrec.motion_csv import (
    column_order,
    csv_text,
    header_cells,
    is_skipped,
    read_preamble,
    row_values,
    table_values,
)
from taskrec.robot import Robot


def test_preamble_reads_comments_up_to_the_first_other_line() -> None:
    lines = iter(["# robot: talos", "", "# JOINTS: a, b", "#note", " t, x ", "0,1"])
    preamble = read_preamble(lines)
    assert (preamble.robot, preamble.joints) == ("talos", ["a", "b"])
    assert (preamble.line, preamble.number) == ("t, x", 5)
    assert next(lines) == "0,1"  # the lines after the header are left to read
    empty = read_preamble(iter(["# robot:", "   "]))
    assert (empty.robot, empty.joints, empty.line, empty.number) == (None, None, None, 2)
    assert is_skipped("  # a comment") and is_skipped(" ") and not is_skipped("0,1")
    assert header_cells(" t , a,b ") == ["t", "a", "b"]


def test_columns_are_matched_to_the_model_by_name(talos: Robot) -> None:
    names = talos.configuration_names()
    shuffled = names[3:] + names[:3]
    order = column_order(shuffled, talos)
    assert [shuffled[i] for i in order] == names
    with pytest.raises(MotionError, match="duplicate column names"):
        column_order([*names, names[0]], talos)
    with pytest.raises(MotionError, match=f"missing column\\(s\\) {names[-1]}$"):
        column_order(names[:-1], talos)
    with pytest.raises(MotionError, match="unexpected column\\(s\\) bogus"):
        column_order([*names, "bogus"], talos)


def test_rows_are_numbers_of_the_header_width() -> None:
    np.testing.assert_array_equal(row_values("0.5, 1e-3,-2", 3), [0.5, 1e-3, -2.0])
    with pytest.raises(MotionError, match=r"^2 values, expected 3 \(t and q\)$"):
        row_values("0.5,1", 3)
    with pytest.raises(MotionError, match="not a number"):
        row_values("0.5,x,1", 3)
    np.testing.assert_array_equal(table_values(["0,1", "2,3"], 2), [[0.0, 1.0], [2.0, 3.0]])
    with pytest.raises(MotionError, match="data row 2 has 1 values, the header 2"):
        table_values(["0,1", "2"], 2)
    with pytest.raises(MotionError, match="data row 1 has a non-numeric value 'x'"):
        table_values(["x,1"], 2)


def test_text_reads_back_exactly() -> None:
    t = np.array([0.0, 0.1])
    q = np.array([[np.pi, 1 / 3], [np.e, -1e-17]])
    lines = csv_text("r", ["j"], ["a", "b"], t, q).splitlines()
    assert lines[:3] == ["# robot: r", "# joints: j", "t,a,b"]
    rows = np.array([row_values(line, 3) for line in lines[3:]])
    np.testing.assert_array_equal(rows, np.column_stack([t, q]))
    with pytest.raises(MotionError, match="comma or newline"):
        csv_text("r", ["j"], ["a,b"], t, q[:, :1])
