"""The motion ``.npz`` format: bytes that read back exactly, and refused arrays."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from taskrec.errors import MotionError
from taskrec.motion_npz import npz_bytes, read_npz


def test_npz_bytes_read_back_exactly(tmp_path: Path) -> None:
    t = np.array([0.0, 0.1, 0.2])
    q = np.array([[np.pi, 1 / 3], [np.e, -1e-300], [1.0, 2.0]])
    path = tmp_path / "m.npz"
    path.write_bytes(npz_bytes(t, q, "ur5", ["a", "b"]))
    t2, q2, robot, joints = read_npz(path)
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_array_equal(q2, q)
    assert (robot, joints) == ("ur5", ["a", "b"])


def test_arrays_of_the_wrong_kind_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "m.npz"
    buf = io.BytesIO()
    np.savez(buf, t=np.zeros(2), q=np.array([["x", "y"]]), robot="ur5", joint_names=["a"])
    path.write_bytes(buf.getvalue())
    with pytest.raises(MotionError, match="'q' must hold numbers"):
        read_npz(path)
    np.save(tmp_path / "single.npy", np.zeros(3))
    (tmp_path / "single.npy").rename(path)
    with pytest.raises(MotionError, match="single array"):
        read_npz(path)
