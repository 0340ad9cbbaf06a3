"""A motion CSV read as a stream of lines: the robot, the columns, and errors naming the line."""

from __future__ import annotations

import numpy as np
import pytest

import taskrec
from taskrec.errors import MotionError
from taskrec.sequence.stream_input import csv_samples


def test_csv_samples_map_columns_and_name_bad_lines(talos):
    names = talos.configuration_names()
    q = talos.posture()
    order = list(reversed(range(len(names))))
    header = "t," + ",".join(names[i] for i in order)
    line = "0.0," + ",".join(repr(float(q[i])) for i in order)
    robot, samples = csv_samples(["# robot: talos", header, line], None, taskrec.load_robot)
    t, config = next(samples)
    assert robot.name == "talos" and t == 0.0
    np.testing.assert_array_equal(config, q)
    _, samples = csv_samples([header, "0.0,1.0"], talos, taskrec.load_robot)
    with pytest.raises(MotionError, match="line 2: 2 values"):
        next(samples)
    with pytest.raises(MotionError, match="names no robot"):
        csv_samples([header], None, taskrec.load_robot)
    with pytest.raises(MotionError, match="line 1: header does not match"):
        csv_samples(["t,a,b"], talos, taskrec.load_robot)
    with pytest.raises(MotionError, match="not 'talos'"):
        csv_samples(["# robot: ur5", header], talos, taskrec.load_robot)


def test_without_a_header_the_columns_are_in_model_order(talos):
    q = talos.posture()
    lines = ["", "# a comment", "0.0," + ",".join(map(repr, q.tolist())), "  ", "0.01,1"]
    robot, samples = csv_samples(lines, talos, taskrec.load_robot)
    t, config = next(samples)
    assert robot is talos and t == 0.0
    np.testing.assert_array_equal(config, q)
    with pytest.raises(MotionError, match=f"line 5: 2 values, expected {talos.nq + 1}"):
        next(samples)
    bad = "0.0,x" + ",0" * (talos.nq - 1)
    with pytest.raises(MotionError, match="line 3: a value is not a number"):
        next(csv_samples(["#", "", bad], talos, taskrec.load_robot)[1])
