"""Output files: checked before the work, written whole, never over what the user had."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from taskrec.errors import MotionError, TaskrecError
from taskrec.outputs import check_output, write_file


def test_check_output_refuses_suffix_existing_file_and_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(TaskrecError, match=r"must end in \.npz or \.csv"):
        check_output(tmp_path / "motion.txt", (".npz", ".csv"), overwrite=False)
    existing = tmp_path / "motion.npz"
    existing.write_bytes(b"mine")
    with pytest.raises(TaskrecError, match="exists; choose another path or pass --overwrite"):
        check_output(existing, (".npz",), overwrite=False)
    check_output(existing, (".npz",), overwrite=True)
    with pytest.raises(TaskrecError, match=r"folder .* does not exist"):
        check_output(tmp_path / "missing" / "motion.npz", (".npz",), overwrite=False)
    check_output(tmp_path / "MOTION.NPZ", (".npz",), overwrite=False)  # suffixes ignore case


def test_write_file_writes_the_content_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    path = write_file(tmp_path / "out.json", b'{"a": 1}')
    assert path.read_bytes() == b'{"a": 1}'
    assert os.listdir(tmp_path) == ["out.json"]


def test_write_file_keeps_what_was_there_unless_asked(tmp_path: Path) -> None:
    path = tmp_path / "out.json"
    path.write_bytes(b"the user's")
    with pytest.raises(MotionError, match="exists"):
        write_file(path, b"new", error=MotionError)
    assert path.read_bytes() == b"the user's"
    write_file(path, b"new", overwrite=True)
    assert path.read_bytes() == b"new"
    assert os.listdir(tmp_path) == ["out.json"]


def test_write_file_into_a_missing_folder_is_one_error(tmp_path: Path) -> None:
    with pytest.raises(TaskrecError, match="cannot write"):
        write_file(tmp_path / "missing" / "out.json", b"x")
    assert not (tmp_path / "missing").exists()
