"""Progress feedback: a bar on a terminal, nothing when piped or with --quiet, one summary line."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
import yaml
from _motions import generate_motions

from taskrec.apps import progress
from taskrec.apps.cli import main
from taskrec.control.simulate import simulate
from taskrec.control.stackfile import load_stack_file
from taskrec.robot import Robot

STACK = {
    "robot": "talos",
    "posture": "half_sitting",
    "dt": 0.01,
    "duration": 1.0,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [{"kind": "position", "frames": ["right_hand"], "gain": 3.0, "offset": [0.1, 0, 0]}],
}


@pytest.fixture
def stack_file(tmp_path: Path) -> Path:
    path = tmp_path / "reach.yaml"
    path.write_text(yaml.safe_dump(STACK))
    return path


def test_simulate_reports_its_steps(stack_file: Path) -> None:
    sc = load_stack_file(stack_file)
    calls: list[tuple[int, int]] = []
    simulate(
        sc.robot, sc.q0, sc.stack, sc.dt, sc.duration, progress=lambda d, n: calls.append((d, n))
    )
    assert calls[-1] == (100, 100)
    assert [d for d, _ in calls] == sorted({d for d, _ in calls})  # increasing, no repeat
    assert 50 <= len(calls) <= 101


def run_on_terminal(argv: list[str], cwd: Path) -> str:
    """What ``taskrec argv`` prints on a pseudo-terminal of 100 columns."""
    import fcntl
    import pty
    import struct
    import termios

    pid, fd = pty.fork()
    if pid == 0:  # child: the terminal is its stdin, stdout and stderr
        fcntl.ioctl(1, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))
        os.chdir(cwd)
        os.execv(sys.executable, [sys.executable, "-m", "taskrec", *argv])
    chunks = []
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.waitpid(pid, 0)
    return b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.skipif(sys.platform != "linux", reason="pseudo-terminal test")
def test_bar_on_a_terminal_and_not_with_quiet(stack_file: Path, tmp_path: Path) -> None:
    shown = run_on_terminal(["simulate", str(stack_file), "--out", "a.npz"], tmp_path)
    assert "simulating:" in shown and "step" in shown and "wrote a.npz" in shown
    quiet = run_on_terminal(["simulate", str(stack_file), "--out", "b.npz", "--quiet"], tmp_path)
    assert "simulating" not in quiet and "wrote b.npz" in quiet
    rec = run_on_terminal(["recognize", "a.npz"], tmp_path)
    assert "recognizing a.npz" in rec
    assert rec.strip().splitlines()[-1].startswith("recognized 1 task(s) (1 moving) from 101")


def test_nothing_drawn_when_piped(stack_file: Path, tmp_path: Path, capsys) -> None:
    assert main(["simulate", str(stack_file), "--out", str(tmp_path / "a.npz")]) == 0
    assert main(["recognize", str(tmp_path / "a.npz")]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert captured.out.strip().splitlines()[-1].startswith("recognized 1 task(s)")
    assert main(["recognize", str(tmp_path / "a.npz"), "--quiet"]) == 0
    assert "recognized 1 task" not in capsys.readouterr().out


def test_batch_bar_counts_files_and_ends_with_one_line(
    talos: Robot, tmp_path: Path, capsys, monkeypatch
) -> None:
    generate_motions(talos, tmp_path / "in", 2, duration=1.0)
    monkeypatch.setattr(progress, "interactive", lambda stream=None: True)
    assert main(["batch", str(tmp_path / "in"), "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert "batch" in captured.err and "2/2" in captured.err
    lines = captured.out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("batch: 2 file(s): 2 recognized")
    assert main(["batch", str(tmp_path / "in"), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
