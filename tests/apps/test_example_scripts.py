"""The examples: one script per CLI command, each run (on short motions: the environment
variable ``TASKREC_EXAMPLE_SECONDS`` caps the seconds of motion the scripts simulate), and the
main chain simulate -> recognize -> replay -> report -> view -> info runs as documented."""

from __future__ import annotations

import os
import py_compile
import subprocess
import sys
from pathlib import Path

import pytest

from taskrec.apps.cli import build_parser

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: Seconds of motion each example simulates in the tests.
QUICK_SECONDS = "1.0"


def commands() -> list[str]:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sorted(sub.choices)  # type: ignore[arg-type]  # the subparsers action's choices


def test_every_command_has_an_example_script() -> None:
    missing = [c for c in commands() if not (EXAMPLES / f"{c}.py").is_file()]
    assert missing == []
    readme = (EXAMPLES / "README.md").read_text()
    for command in commands():
        assert f"`taskrec {command}`" in readme and f"`{command}.py`" in readme


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_example_compiles_and_says_how_to_run_it(script: str, tmp_path: Path) -> None:
    path = EXAMPLES / script
    py_compile.compile(str(path), cfile=str(tmp_path / "x.pyc"), doraise=True)
    assert f"python examples/{script}" in path.read_text()


def run(script: str, *args: str, cwd: Path, quick: bool = True) -> str:
    env = dict(os.environ)
    if quick:
        env["TASKREC_EXAMPLE_SECONDS"] = QUICK_SECONDS
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_simulate_recognize_replay_report_view_info_chain(tmp_path: Path) -> None:
    out = str(tmp_path / "out")
    assert "wrote" in run("simulate.py", out, cwd=tmp_path)
    assert (tmp_path / "out" / "scale_errors.png").stat().st_size > 1000
    assert "complete: True" in run("recognize.py", out, cwd=tmp_path)
    replayed = run("replay.py", out, cwd=tmp_path)
    rms = float(replayed.split("joint RMS ")[1].split()[0])
    assert rms < 1e-3
    assert "report.html" in run("report.py", out, cwd=tmp_path)
    assert (tmp_path / "out" / "report.html").stat().st_size > 50_000
    info = run("info.py", str(tmp_path / "out" / "scale.npz"), cwd=tmp_path)
    assert "robot talos" in info and "model nq" in info
    if all(_importable(m) for m in ("viser", "meshcat", "trimesh")):
        assert "plays offline" in run("view.py", out, cwd=tmp_path)
        assert (tmp_path / "out" / "replay.html").stat().st_size > 10_000


def _importable(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def test_demo_tells_the_look_alikes_apart(tmp_path: Path) -> None:
    lines = run("demo.py", cwd=tmp_path).splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("paper_reach_no_task.yaml") and lines[0].endswith("none")
    assert "position:left_hand" in lines[1].split("left hand:")[1]


def test_segment_writes_the_segments(tmp_path: Path) -> None:
    stdout = run("segment.py", str(tmp_path), cwd=tmp_path)
    assert "wrote" in stdout and (tmp_path / "boxing_segments.json").is_file()
    assert " s  " in stdout  # at least one segment line


def test_follow_prints_events_and_segments(tmp_path: Path) -> None:
    stdout = run("follow.py", cwd=tmp_path)
    assert "ms per sample" in stdout
    assert "position:right_hand" in stdout


def test_batch_recognizes_then_reuses(tmp_path: Path) -> None:
    lines = run("batch.py", str(tmp_path), cwd=tmp_path).splitlines()
    assert "6 recognized" in lines[0] and "6 already done" in lines[1]
    assert sum(": ok, tasks" in line for line in lines) == 6


def test_paper_writes_its_figures(tmp_path: Path) -> None:
    stdout = run("paper.py", str(tmp_path), cwd=tmp_path)
    assert "told apart: True" in stdout
    assert any(p.suffix == ".png" for p in (tmp_path / "paper").iterdir())


@pytest.mark.parametrize(
    ("script", "fragment"), [("human.py", "right_hand"), ("imitate.py", "RMS")]
)
def test_mocap_examples(script: str, fragment: str, tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    assert fragment in run(script, str(tmp_path), cwd=tmp_path)
