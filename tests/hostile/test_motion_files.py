"""Hostile motion files: every one gets one line naming the file, before anything big is read."""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path

import numpy as np
import pytest

from taskrec.apps.cli import main
from taskrec.errors import MotionError
from taskrec.importers.load import load_motion
from taskrec.motion import Motion, save_motion
from taskrec.robots import load_robot


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    talos = load_robot("talos")
    q = np.tile(talos.posture(), (20, 1))
    motion = Motion(np.arange(20) * 0.01, q, "talos", talos.joint_names)
    return save_motion(motion, tmp_path_factory.mktemp("m") / "good.npz", robot=talos)


def _npz_with(good: Path, member: str, payload: bytes) -> bytes:
    """The archive ``good`` with ``member`` replaced by ``payload``."""
    out = io.BytesIO()
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(out, "w") as dst:
        for name in src.namelist():
            dst.writestr(name, payload if name == member else src.read(name))
    return out.getvalue()


def _header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    """An ``.npy`` 1.0 header announcing ``shape`` of ``descr``, with no data after it."""
    text = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}"
    text += " " * (63 - (len(text) + 10) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text.encode()


def hostile_files(good: Path, folder: Path) -> dict[str, tuple[Path, str]]:
    """Name -> (file, what its one-line error says)."""
    cases: dict[str, tuple[bytes | None, str, str]] = {
        "not_npy.npz": (_npz_with(good, "q.npy", b"not an array"), "q", "malformed header"),
        "bad_header.npz": (
            _npz_with(good, "q.npy", b"\x93NUMPY\x01\x00\x10\x00{'descr': <<<<<}\n"),
            "q",
            "malformed header",
        ),
        "huge.npz": (_npz_with(good, "q.npy", _header((10**9, 40))), "q", "announces 4e+10"),
        "objects.npz": (_npz_with(good, "q.npy", _header((2, 2), "|O")), "q", "Python objects"),
        "single.npz": (_header((3,)) + b"\0" * 24, "", "single array"),
        "truncated.npz": (good.read_bytes()[:300], "", "corrupt, truncated"),
    }
    out = {}
    for name, (content, _, message) in cases.items():
        path = folder / name
        path.write_bytes(content or b"")
        out[name] = (path, message)
    fifo = folder / "fifo.csv"
    os.mkfifo(fifo)
    out["fifo.csv"] = (fifo, "named pipe")
    zero = folder / "zero.csv"
    zero.symlink_to("/dev/zero")
    out["zero.csv"] = (zero, "character device")
    return out


def test_every_hostile_motion_file_gets_one_line(good: Path, tmp_path: Path, capsys) -> None:
    for name, (path, message) in hostile_files(good, tmp_path).items():
        assert main(["info", str(path), "--robot", "talos"]) == 2, name
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("taskrec: error:"), (name, err)
        assert str(path) in err[0] and message in err[0], (name, err[0])
        assert len(err[0]) < 300


def test_a_joint_far_beyond_its_limit_is_refused(good: Path, tmp_path: Path, capsys) -> None:
    talos = load_robot("talos")
    motion = load_motion(good)
    motion.q[5, 10] = 1e6
    bad = save_motion(motion, tmp_path / "far.npz", robot=talos)
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "beyond its limit, at sample 5" in err[0] and str(bad) in err[0]
    motion.q[5, 10] = talos.model.upperPositionLimit[10] + 0.01  # a little beyond: accepted
    assert len(load_motion(save_motion(motion, tmp_path / "near.npz", robot=talos))) == 20


def test_a_motion_of_too_many_samples_is_refused_unless_asked(good: Path, capsys) -> None:
    with pytest.raises(MotionError, match="20 samples, more than the 10 read by default"):
        load_motion(good, max_samples=10)
    assert main(["info", str(good), "--max-samples", "10"]) == 2
    assert "--max-samples" in capsys.readouterr().err
    assert main(["info", str(good), "--max-samples", "20"]) == 0


def test_a_followed_stream_of_binary_bytes_or_endless_zeros_is_refused(
    tmp_path: Path, capsys
) -> None:
    binary = tmp_path / "bin.csv"
    binary.write_bytes(bytes(range(128, 256)) * 20)
    zero = tmp_path / "zero.csv"
    zero.symlink_to("/dev/zero")
    for path, message in ((binary, "line 1 is not UTF-8 text"), (zero, "longer than")):
        assert main(["recognize", str(path), "--follow", "--robot", "talos"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(path) in err[0] and message in err[0]


def test_samples_closer_than_a_microsecond_are_refused(tmp_path: Path, capsys) -> None:
    talos = load_robot("talos")
    q = np.tile(talos.posture(), (30, 1))
    with pytest.raises(MotionError, match="samples closer than 1e-06 s"):
        Motion(np.arange(30) * 5e-303, q, "talos", talos.joint_names)
    ok = Motion(np.arange(30) * 1e-6, q, "talos", talos.joint_names)  # 1 MHz is still a recording
    assert len(ok) == 30
