"""``taskrec human`` on point captures: C3D markers, a BVH skeleton, point CSV and npz files,
a mapping file, and a walking body whose reaches are cut in the pelvis's heading frame."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from _captures import Reach, capture, write_bvh, write_c3d, write_csv, write_npz

from taskrec.apps.cli import main
from taskrec.human.analysis import analyze_paths
from taskrec.human.capture import capture_paths, load_capture
from taskrec.human.point_mapping import PointMapping
from taskrec.mocap.markers import MarkerTrajectories

#: The right wrist reaches 0.35 m forward and 0.25 m up from 0.8 s to 1.6 s.
REACH = Reach("right", 0.8, 0.8, (0.35, 0.0, 0.25))


def run_human(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """``taskrec human ...`` in this process: exit code, stdout and stderr."""
    code = main(["human", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def check_finds_the_reach(report: dict, reach: Reach = REACH) -> None:
    """One right-hand movement whose fitted onset and end are the reach's, recognized as the
    task of its episode, the hand's path taken in the pelvis's heading frame."""
    assert report["frame"] == "pelvis_heading"
    (segment,) = report["segments"]
    assert segment["hand"] == "right_hand" and segment["reaching"]
    fit = segment["fits"]["jerk_stages"]
    assert fit["onset"] == pytest.approx(reach.onset, abs=0.05)
    assert fit["end"] == pytest.approx(reach.onset + reach.duration, abs=0.05)
    assert fit["r2"] > 0.99
    assert report["tasks"] == ["position:right_hand"]
    assert set(segment["model_choice"]["models"]) >= {"exponential", "pd", "flash_hogan"}


def test_human_finds_the_reach_in_a_c3d_file_of_plug_in_gait_markers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("ezc3d")
    path = write_c3d(tmp_path / "reach.c3d", *capture([REACH]))
    code, out, err = run_human(capsys, str(path), "--out", str(tmp_path / "out"))
    assert code == 0, err
    assert "task position:right_hand" in out
    report = json.loads((tmp_path / "out" / "reach_report.json").read_text())
    check_finds_the_reach(report)
    assert report["mapping"]["right_hand"] == ["RWRA", "RWRB"]
    assert report["mapping"]["pelvis"] == ["LASI", "RASI", "LPSI", "RPSI"]
    assert (tmp_path / "out" / "reach_fig9_wrist_fits.png").read_bytes()[:4] == b"\x89PNG"


def test_human_finds_the_reach_in_a_bvh_skeleton(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    reach = Reach("right", 0.6, 0.8, (0.3, 0.0, 0.2))
    path = write_bvh(tmp_path / "reach.bvh", reach, prefix="mixamorig:")
    code, _, err = run_human(capsys, str(path), "--out", str(tmp_path / "out"))
    assert code == 0, err
    report = json.loads((tmp_path / "out" / "reach_report.json").read_text())
    check_finds_the_reach(report, reach)
    assert report["mapping"]["right_hand"] == ["mixamorig:RightHand"]
    # y-up centimetres turned into z-up metres: the reach rises 0.2 m along z.
    paths = load_capture(path)
    rise = paths.hands["right_hand"][-1] - paths.hands["right_hand"][0]
    np.testing.assert_allclose(rise, [0.3, 0.0, 0.2], atol=1e-6)


@pytest.mark.parametrize("writer", [write_csv, write_npz], ids=["csv", "npz"])
def test_human_finds_the_reach_in_a_point_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], writer
) -> None:
    suffix = ".csv" if writer is write_csv else ".npz"
    path = writer(tmp_path / f"reach{suffix}", *capture([REACH]))
    code, _, err = run_human(capsys, str(path), "--out", str(tmp_path / "out"))
    assert code == 0, err
    check_finds_the_reach(json.loads((tmp_path / "out" / "reach_report.json").read_text()))


def test_a_mapping_naming_an_unknown_point_is_one_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_csv(tmp_path / "reach.csv", *capture([REACH]))
    mapping = tmp_path / "markers.yaml"
    mapping.write_text("right_hand: [RWRA, RWRX]\npelvis: [LASI, RASI]\n")
    code, out, err = run_human(
        capsys, str(path), "--mapping", str(mapping), "--out", str(tmp_path / "out")
    )
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("taskrec: error: ")
    assert str(mapping) in err and "'right_hand'" in err and "'RWRX'" in err
    assert not (tmp_path / "out").exists()


def test_a_mapping_file_picks_the_points_and_leaves_the_rest_to_the_defaults(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    t, names, positions = capture([REACH])
    renamed = ["wrist_marker" if n == "RWRA" else n for n in names]
    path = write_csv(tmp_path / "reach.csv", t, renamed, positions)
    mapping = tmp_path / "markers.yaml"
    mapping.write_text("right_hand: wrist_marker\nhead: null\n")
    code, _, err = run_human(
        capsys, str(path), "--mapping", str(mapping), "--out", str(tmp_path / "out")
    )
    assert code == 0, err
    report = json.loads((tmp_path / "out" / "reach_report.json").read_text())
    assert report["mapping"]["right_hand"] == ["wrist_marker"]
    assert "head" not in report["mapping"] and report["mapping"]["left_hand"] == ["LWRA", "LWRB"]
    check_finds_the_reach(report)


def walking_capture() -> MarkerTrajectories:
    """A body walking along x at 1 m/s whose right wrist reaches out, then back."""
    reaches = [
        Reach("right", 0.5, 0.7, (0.35, 0.0, 0.25)),
        Reach("right", 1.6, 0.7, (-0.35, 0.0, -0.25)),
    ]
    return MarkerTrajectories(*capture(reaches, walking=1.0))


def test_walking_does_not_merge_two_reaches_cut_in_the_pelvis_heading_frame() -> None:
    points = walking_capture()
    analysis = analyze_paths(capture_paths(points, name="walk"), "walk")
    right = [s for s in analysis.segments if s.hand == "right_hand"]
    assert len(right) == 2 and not any(s.truncated for s in right)
    peaks = [float(analysis.paths.t[s.peak]) for s in right]
    np.testing.assert_allclose(peaks, [0.85, 1.95], atol=0.08)  # mid-reach (noisy speed)
    assert all(analysis.is_reaching(k) for k, s in enumerate(analysis.segments) if s in right)
    # In the world the hand moves with the body at 1 m/s: its speed never falls back to rest,
    # and the two reaches are one movement that lasts the whole capture.
    world = capture_paths(points, PointMapping(roles={"pelvis": None}), "walk")
    assert world.frame == "world"
    merged = [s for s in analyze_paths(world, "walk").segments if s.hand == "right_hand"]
    assert len(merged) == 1 and merged[0].truncated


def test_imitate_runs_a_point_capture_on_talos(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_csv(tmp_path / "reach.csv", *capture([REACH], duration=2.2))
    out = tmp_path / "reach_talos.npz"
    code = main(["imitate", str(path), "--robot", "talos", "--out", str(out)])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    rms = {
        line.split()[0]: float(line.split()[2])
        for line in printed.out.splitlines()
        if " RMS " in line and line.startswith("  ")
    }
    assert rms["right_hand"] < 3.0  # cm from the scaled human path
    assert "hands right_hand" in printed.out and out.is_file()


def test_a_mapping_with_a_deepmimic_clip_and_imitation_without_shoulders_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mapping = tmp_path / "markers.yaml"
    mapping.write_text("right_shoulder: null\n")
    code, _, err = run_human(
        capsys, "humanoid3d_punch", "--mapping", str(mapping), "--out", str(tmp_path / "o")
    )
    assert code == 2 and "a mapping is for point captures" in err and err.count("\n") == 1
    path = write_csv(tmp_path / "reach.csv", *capture([REACH], duration=1.0))
    out = tmp_path / "reach_talos.npz"
    code = main(["imitate", str(path), "--mapping", str(mapping), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "needs both hands and both shoulders; map 'right_shoulder'" in err
    assert not out.exists()
