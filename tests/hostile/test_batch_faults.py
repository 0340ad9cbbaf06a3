"""Batch runs under faults: at most one worker per core, workers that die with a killed parent,
a malformed result in the output folder moved aside and redone, a bad shared option refused once
before any file is processed.

Processes are counted from ``/proc`` (each process's parent in ``/proc/<pid>/stat``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _motions import generate_motions

from taskrec.apps.batch import worker_count
from taskrec.apps.cli import main
from taskrec.errors import TaskrecError, TaskrecWarning
from taskrec.recognition.result import load_result
from taskrec.robot import Robot

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")

#: Seconds a killed batch's workers have to be gone.
GONE_WITHIN = 5.0


def parents() -> dict[int, int]:
    """Parent pid of every process."""
    out: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            out[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def descendants(root: int) -> set[int]:
    """The processes below ``root``."""
    table = parents()
    found: set[int] = set()
    todo = [root]
    while todo:
        parent = todo.pop()
        for pid, ppid in table.items():
            if ppid == parent and pid not in found:
                found.add(pid)
                todo.append(pid)
    return found


def command_line(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def is_worker(pid: int) -> bool:
    """A process that recognizes files (not one of the resource trackers beside them)."""
    line = command_line(pid)
    return bool(line) and "resource_tracker" not in line


def alive(pid: int) -> bool:
    """``pid`` exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def kill_all(pids: set[int]) -> None:
    for pid in pids:
        if alive(pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


@pytest.fixture(scope="module")
def motions(talos: Robot, tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("batch_motions")
    generate_motions(talos, folder, 2, duration=0.5)
    return folder


def batch(*argv: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "taskrec", "batch", *argv, "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def test_jobs_beyond_the_cores_start_at_most_one_worker_per_core(
    motions: Path, tmp_path: Path
) -> None:
    cores = os.cpu_count() or 1
    proc = batch(str(motions), "--out", str(tmp_path / "out"), "--jobs", "20")
    workers: set[int] = set()
    try:
        while proc.poll() is None:
            workers |= {pid for pid in descendants(proc.pid) if is_worker(pid)}
            time.sleep(0.05)
        _, err = proc.communicate()
    finally:
        kill_all(workers)
        proc.wait()
    assert proc.returncode == 0, err.decode()
    assert 1 <= len(workers) <= min(cores, 2) or (cores == 1 and not workers), workers
    lines = err.decode().strip().splitlines()
    if cores < 20:
        assert lines == [
            f"taskrec: warning: --jobs 20 lowered to {cores}, the number of cores "
            "(--force-jobs to start 20 workers)"
        ]
    assert len(list((tmp_path / "out").glob("*.npz.json"))) == 2


def test_worker_count_is_capped_unless_forced() -> None:
    cores = os.cpu_count() or 1
    with pytest.warns(TaskrecWarning, match="--force-jobs"):
        assert worker_count(cores + 5) == cores
    assert worker_count(cores + 5, force=True) == cores + 5
    assert worker_count(-1) == cores
    for bad in (0, -2):
        with pytest.raises(TaskrecError, match="--jobs"):
            worker_count(bad)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["kill-9", "sigterm"])
def test_workers_die_with_a_killed_parent(motions: Path, tmp_path: Path, sig: int) -> None:
    proc = batch(str(motions), "--out", str(tmp_path / "out"), "--jobs", "2", "--force-jobs")
    children: set[int] = set()
    try:
        deadline = time.monotonic() + 20
        while proc.poll() is None and time.monotonic() < deadline:
            children |= descendants(proc.pid)
            if sum(is_worker(pid) for pid in children) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the batch ended before its workers could be seen"
        assert sum(is_worker(pid) for pid in children) >= 2, children
        os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=20)
        if sig == signal.SIGTERM:  # stopped as by Ctrl-C: one line, exit code 128 + 15
            assert proc.returncode == 143
            assert err.decode().strip().splitlines() == ["taskrec: terminated"]
        end = time.monotonic() + GONE_WITHIN
        while any(alive(pid) for pid in children) and time.monotonic() < end:
            time.sleep(0.1)
        left = {pid: command_line(pid) for pid in children if alive(pid)}
        assert left == {}, f"still running {GONE_WITHIN} s after the parent was killed: {left}"
        assert list((tmp_path / "out").glob(".*.tmp")) == []  # no half-written result
    finally:
        kill_all(children)
        proc.wait()


def test_a_malformed_result_is_moved_aside_and_redone(
    motions: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = str(motions / "m0[0].npz")  # a glob: the first motion only
    out = tmp_path / "out"
    assert main(["batch", spec, "--out", str(out), "--quiet"]) == 0
    result = out / "m00.npz.json"
    valid = json.loads(result.read_text())
    capsys.readouterr()
    wrong: list[bytes] = [
        b'{"tasks": 5}',  # a task list that is a number
        b"[1, 2, 3]",  # a list, not a mapping
        json.dumps({**valid, "tasks": [{"name": 1}]}).encode(),  # a task entry of another shape
        json.dumps({**valid, "info": [1, 2]}).encode(),  # info is not a mapping
        b'{"robot": "talos", "tasks": [] \xff\xfe',  # not UTF-8, cut short
    ]
    for k, content in enumerate(wrong, start=1):
        result.write_bytes(content)
        assert main(["batch", spec, "--out", str(out), "--quiet"]) == 0
        aside = out / ("m00.npz.json.bad" if k == 1 else f"m00.npz.json.{k}.bad")
        err = capsys.readouterr().err.strip().splitlines()
        assert err == [
            f"taskrec: warning: {result} is not a recognition result: moved to {aside.name}, redone"
        ]
        assert aside.read_bytes() == content  # kept as it was, and no earlier one replaced
        assert load_result(result).robot == "talos"  # redone
    assert sorted(p.name for p in out.glob("*.bad")) == sorted(
        ["m00.npz.json.bad", *[f"m00.npz.json.{k}.bad" for k in range(2, len(wrong) + 1)]]
    )
    # A valid result is reused, not redone nor moved.
    before = result.read_bytes()
    assert main(["batch", spec, "--out", str(out)]) == 0
    assert "1 already done" in capsys.readouterr().out
    assert result.read_bytes() == before


@pytest.mark.parametrize("robot", [[], ["--robot", "talos"]], ids=["robot-of-the-files", "robot"])
@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--contacts", "left_foot,no_such_frame"], "unknown frame 'no_such_frame'"),
        (["--contacts", "left_foot,left_foot"], "listed twice"),
        (["--candidates", "{tmp}/unknown_frame.yaml"], "no_such_frame"),
        (["--candidates", "{tmp}/not_a_list.yaml"], "non-empty list"),
    ],
    ids=["unknown-contact", "repeated-contact", "candidate-frame", "candidate-shape"],
)
def test_a_bad_shared_option_is_refused_once_before_any_file(
    motions: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    option: list[str],
    message: str,
    robot: list[str],
) -> None:
    (tmp_path / "unknown_frame.yaml").write_text("- {kind: position, frames: [no_such_frame]}\n")
    (tmp_path / "not_a_list.yaml").write_text("kind: position\n")
    out = tmp_path / "out"
    argv = ["batch", str(motions), "--out", str(out), *robot]
    assert main([*argv, *[a.format(tmp=tmp_path) for a in option]]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("taskrec: error: "), err
    assert message in err[0]
    assert not out.exists()  # refused before anything was done
