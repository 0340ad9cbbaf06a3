"""``taskrec replay`` of a segmentation file, of a result with a gaze that cannot be looked at,
and of a file that is neither."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from taskrec.apps.cli import main
from taskrec.importers.load import load_motion

STACK = """\
robot: talos
posture: half_sitting
dt: 0.01
duration: 2.0
contacts: [left_foot, right_foot]
transition: 0.0
tasks:
  - {name: right_hand, kind: position, frames: [right_hand], gain: 3.0, offset: [0.25, -0.05, 0.15]}
  - {name: balance, kind: com, dims: [0, 1], gain: 5.0}
events:
  - {at: 1.0, push: {name: left_hand, kind: position, frames: [left_hand], gain: 4.0,
                     offset: [0.2, 0.05, 0.2]}}
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A two-stack motion and its segmentation file."""
    folder = tmp_path_factory.mktemp("replay_segments")
    stack, motion, segments = folder / "s.yaml", folder / "m.npz", folder / "segments.json"
    stack.write_text(STACK)
    assert main(["simulate", str(stack), "--out", str(motion)]) == 0
    assert main(["segment", str(motion), "--contacts", "left_foot,right_foot", "--quiet",
                 "--json", str(segments)]) == 0  # fmt: skip
    return motion, segments


def _number(text: str, after: str) -> float:
    """The number printed right after ``after`` in ``text``."""
    return float(text.split(after, 1)[1].split()[0])


def test_replay_of_a_segmentation_prints_it_beside_never_moving(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    motion, segments = files
    out = tmp_path / "r.npz"
    capsys.readouterr()
    assert main(["replay", str(segments), "--motion", str(motion), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    lines = printed.splitlines()
    assert lines[0].startswith("replayed 2 segment(s) over 2 s")
    replayed = _number(lines[0], "joint RMS ")
    still = _number(lines[1], "never moving (the first configuration held): joint RMS ")
    assert replayed < 0.05 * still
    rows = [line.split() for line in lines[3:] if line.split()[0] in ("1", "2")]
    assert [row[0] for row in rows] == ["1", "2"]
    assert all(float(row[3]) < 0.1 * float(row[4]) for row in rows)  # joint RMS, never moving
    assert "position:left_hand" in printed and lines[-1] == f"wrote {out}"
    assert len(load_motion(out)) == len(load_motion(motion))
    # Never overwritten unless asked.
    before = out.read_bytes()
    assert main(["replay", str(segments), "--motion", str(motion), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err and out.read_bytes() == before
    command = ["replay", str(segments), "--motion", str(motion), "--out", str(out), "--overwrite"]
    assert main(command) == 0


def test_replay_of_a_result_with_a_gaze_behind_the_head_finishes_with_a_note(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    motion, segments = files
    first = json.loads(segments.read_text())["segments"][0]
    gaze = dict(first["tasks"][-1])
    gaze.update(name="gaze:head", kind="gaze", frames=["head"], dims=[], gain=1.0, target=None)
    gaze.update(point=[-5.0, 0.0, 1.0], priority=99)  # behind Talos's head, which faces +x
    result = {"robot": "talos", "contacts": first["contacts"], "tasks": [*first["tasks"], gaze]}
    path = tmp_path / "result.json"
    path.write_text(json.dumps(result))
    out = tmp_path / "r.csv"
    capsys.readouterr()
    assert main(["replay", str(path), "--motion", str(motion), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "note: gaze:head left out for 2.00 s (0.00-2.00 s): the gazed point is behind" in printed
    assert "never moving" in printed and out.exists()


def test_replay_refuses_a_file_that_is_neither_in_one_line(
    files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    motion, _ = files
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"robot": "talos", "samples": 3}))
    out = tmp_path / "r.npz"
    capsys.readouterr()
    assert main(["replay", str(other), "--motion", str(motion), "--out", str(out)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"taskrec: error: {other}: neither a recognition result")
    assert "\n" not in error and not out.exists()
