"""The examples: one script per CLI command, and the main chain runs as documented."""

from __future__ import annotations

import py_compile
import subprocess
import sys
from pathlib import Path

import pytest

from taskrec.apps.cli import build_parser

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def commands() -> list[str]:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sorted(sub.choices)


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


def run(script: str, *args: str, cwd: Path) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_simulate_recognize_replay_report_chain(tmp_path: Path) -> None:
    out = str(tmp_path / "out")
    assert "wrote" in run("simulate.py", out, cwd=tmp_path)
    assert "complete: True" in run("recognize.py", out, cwd=tmp_path)
    replayed = run("replay.py", out, cwd=tmp_path)
    rms = float(replayed.split("joint RMS ")[1].split()[0])
    assert rms < 1e-3
    assert "report.html" in run("report.py", out, cwd=tmp_path)
    assert (tmp_path / "out" / "report.html").stat().st_size > 50_000
