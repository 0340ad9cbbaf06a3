"""``taskrec human``'s report: the JSON, the figures' files, the terminal lines."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from taskrec.errors import TaskrecError
from taskrec.human import report as report_module
from taskrec.human.analysis import ClipAnalysis
from taskrec.human.fits import REACH_R2
from taskrec.human.report import clip_name, clip_report, format_human_report, human_report

PUNCH = "humanoid3d_punch"


def test_the_report_names_the_punching_hand(punch: ClipAnalysis) -> None:
    report = clip_report(punch)
    assert report["tasks"] == ["position:right_hand"]
    assert report["segmentation"]["settings"]["rest_share"] == 0.1
    assert [s["reaching"] for s in report["segments"]] == [
        False,
        True,
        True,
    ]  # left swing, strike, return
    assert report["reaching_segments"] == [1, 2]


def test_clip_names_are_file_stems_of_paths() -> None:
    assert clip_name(PUNCH) == PUNCH
    assert clip_name("clips/walk.txt") == "walk"
    assert clip_name("kick.txt") == "kick"


def test_human_report_writes_figures_and_json_and_never_overwrites(
    punch: ClipAnalysis, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(report_module, "analyze_clip", lambda robot, motion, clip: punch)
    out = tmp_path / "report"
    report = human_report(PUNCH, out)
    files = {key: Path(path) for key, path in report["files"].items()}
    assert all(path.is_file() and path.stat().st_size > 0 for path in files.values())
    assert files["fig8"].read_bytes()[:4] == b"\x89PNG"
    saved = json.loads(files["json"].read_text())
    assert saved["tasks"] == ["position:right_hand"]
    assert saved["reaching_r2_min"]["jerk_stages"] >= REACH_R2
    assert len(saved["segments"]) == 3 and len(saved["episodes"]) == 2
    lines = format_human_report(report)
    assert any("task position:right_hand" in line for line in lines)
    assert len(lines) == 2 + 3 + 2  # heading, columns, a line per movement and per episode
    with pytest.raises(TaskrecError, match="exists"):
        human_report(PUNCH, out)


def test_a_malformed_clip_is_one_clear_error_line(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    bad = tmp_path / "broken.txt"
    bad.write_text('{"Loop": "none", "Frames": [[0.03, 1, 2]]}')
    with pytest.raises(TaskrecError) as info:
        human_report(str(bad), tmp_path / "out")
    message = str(info.value)
    assert "\n" not in message and "broken.txt" in message
    assert not (tmp_path / "out").exists()
