"""Nothing but ``taskrec: ...`` lines on stderr for input errors: no NumPy floating-point warning
before the error, no message of the C++ URDF parser printed on file descriptor 2 (its first line
is the error's reason instead), and an unwritable target named, never its temporary file.

``capfd`` reads file descriptor 2 itself, so what C++ code prints there is seen too.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from _motions import generate_motions

from taskrec.apps.cli import main, run_command
from taskrec.errors import TaskrecError, TaskrecWarning
from taskrec.outputs import write_file
from taskrec.robot import Robot

#: A revolute joint without limits: urdfdom prints two lines and the parse fails.
NO_LIMITS = (
    '<robot name="r"><link name="a"/><link name="b"/>'
    '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>'
)
#: Not XML at all.
GARBAGE = "garbage<<"
#: A joint whose child link does not exist.
MISSING_LINK = (
    '<robot name="r"><link name="a"/><joint name="j" type="fixed">'
    '<parent link="a"/><child link="nowhere"/></joint></robot>'
)
#: A mass that is not a number: urdfdom complains, and the model is built anyway.
BAD_MASS = (
    '<robot name="r"><link name="a"><inertial><mass value="abc"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>'
)


@pytest.fixture(scope="module")
def motion(talos: Robot, tmp_path_factory: pytest.TempPathFactory) -> Path:
    (path,) = generate_motions(talos, tmp_path_factory.mktemp("hygiene"), 1, duration=0.5)
    return path


def stderr_lines(capfd: pytest.CaptureFixture[str]) -> list[str]:
    return capfd.readouterr().err.strip().splitlines()


@pytest.mark.parametrize(
    ("urdf", "reason"),
    [
        (NO_LIMITS, "Joint [j] is of type REVOLUTE but it does not specify limits"),
        (GARBAGE, "XML_ERROR_PARSING"),
        (MISSING_LINK, "nowhere"),
    ],
    ids=["no-limits", "not-xml", "missing-link"],
)
def test_a_bad_urdf_is_one_line_with_the_parser_s_reason(
    motion: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str], urdf: str, reason: str
) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(urdf)
    assert main(["info", "--robot", str(path), str(motion)]) == 2
    lines = stderr_lines(capfd)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"taskrec: error: cannot build a model from {path}: ")
    assert reason in lines[0]


def test_a_bad_urdf_in_a_fresh_process_prints_one_line(motion: Path, tmp_path: Path) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(NO_LIMITS)
    run = subprocess.run(
        [sys.executable, "-m", "taskrec", "info", "--robot", str(path), str(motion)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 2
    assert run.stderr.splitlines() == [
        f"taskrec: error: cannot build a model from {path}: "
        "Joint [j] is of type REVOLUTE but it does not specify limits"
    ]


def test_parser_complaints_on_a_model_that_builds_are_one_warning(
    motion: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "mass.urdf"
    path.write_text(BAD_MASS)
    assert main(["info", "--robot", str(path), str(motion)]) == 2  # the motion is Talos's
    lines = stderr_lines(capfd)
    complaint = "Inertial: mass [abc] is not a float"
    assert lines[0] == f"taskrec: warning: URDF parser on {path}: {complaint}"
    assert len(lines) == 2 and lines[1].startswith("taskrec: error: "), lines


def test_a_motion_whose_values_overflow_is_one_line(
    motion: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    content = dict(np.load(motion))
    q = content["q"].copy()
    q[:, 10] = np.linspace(0.0, 1e200, len(q))  # its velocity squared overflows
    content["q"] = q
    huge = tmp_path / "huge.npz"
    np.savez(huge, **content)
    assert main(["recognize", str(huge), "--quiet"]) == 2
    lines = stderr_lines(capfd)
    assert len(lines) == 1 and lines[0].startswith("taskrec: error: "), lines


def test_numpy_warnings_are_hidden_and_taskrec_warnings_kept(
    capfd: pytest.CaptureFixture[str],
) -> None:
    def command(_: argparse.Namespace) -> int:
        with np.errstate(all="warn"):
            np.float64(1e300) * np.float64(1e300)  # overflow: a RuntimeWarning
            np.zeros(1) / np.zeros(1)  # invalid value: a RuntimeWarning
        warnings.warn(TaskrecWarning("joint values beyond their limits"), stacklevel=1)
        raise TaskrecError("the input is bad")

    assert run_command(argparse.Namespace(func=command)) == 2
    assert stderr_lines(capfd) == [
        "taskrec: warning: joint values beyond their limits",
        "taskrec: error: the input is bad",
    ]
    # Outside the command line, NumPy's warnings are left as they are.
    with pytest.warns(RuntimeWarning):
        np.float64(1e300) * np.float64(1e300)


def test_an_unwritable_target_is_named_not_its_temporary_file(tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("x")
    target = tmp_path / "a_file" / "result.json"  # inside a file: no temporary file can be made
    with pytest.raises(TaskrecError) as caught:
        write_file(target, b"{}")
    assert str(caught.value) == f"cannot write {target}: Not a directory"
    assert list(tmp_path.iterdir()) == [tmp_path / "a_file"]


def _read_only_folder_available(folder: Path) -> bool:
    """Whether a read-only file system can be mounted at ``folder`` in a private mount
    namespace (``unshare --mount``, as root), leaving the machine's mounts alone."""
    if shutil.which("unshare") is None or shutil.which("mount") is None:
        return False
    probe = subprocess.run(
        ["unshare", "--mount", "sh", "-c", f"mount -t tmpfs -o ro,size=1m tmpfs '{folder}'"],
        capture_output=True,
    )
    return probe.returncode == 0


def test_a_read_only_folder_error_names_the_target(tmp_path: Path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    if not _read_only_folder_available(folder):
        pytest.skip("cannot mount a read-only file system here (needs unshare and root)")
    stack = tmp_path / "s.yaml"
    stack.write_text(
        "robot: talos\ndt: 0.01\nduration: 0.2\n"
        "tasks: [{kind: position, frames: [right_hand], gain: 2, offset: [0.1, 0, 0]}]\n"
    )
    out = folder / "m.npz"
    script = (
        f"mount -t tmpfs -o ro,size=1m tmpfs '{folder}' && "
        f"exec '{sys.executable}' -m taskrec simulate '{stack}' --out '{out}'"
    )
    run = subprocess.run(
        ["unshare", "--mount", "sh", "-c", script], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 2
    assert run.stderr.splitlines() == [f"taskrec: error: cannot write {out}: Read-only file system"]
