"""The command line, run as a user would: exit codes, one-line errors, nothing overwritten."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from taskrec.apps.cli import main
from taskrec.control.examples import example_stack
from taskrec.importers.load import load_motion
from taskrec.robots import load_robot


def run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "taskrec", *args], cwd=cwd, capture_output=True, text=True
    )


def test_demo_writes_a_motion_and_a_plot_and_never_overwrites(tmp_path: Path) -> None:
    assert main(["demo", "--out", str(tmp_path / "demo")]) == 0
    assert main(["demo", "--out", str(tmp_path / "demo")]) == 0
    first, second = tmp_path / "demo", tmp_path / "demo_2"
    for folder in (first, second):
        assert (folder / "reach_errors.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        motion = load_motion(folder / "reach.npz")
        assert motion.robot == "talos" and len(motion) == 801
        for name, tasks in (
            ("reach", ["position:right_hand"]),
            ("reach_task", ["position:right_hand", "position:left_hand"]),
        ):
            content = json.loads((folder / f"{name}_recognized.json").read_text())
            assert sorted(t["name"] for t in content["tasks"]) == sorted(tasks)
    np.testing.assert_array_equal(
        load_motion(first / "reach.npz").q, load_motion(second / "reach.npz").q
    )


def test_simulate_writes_csv_with_noise_from_the_stack_file(tmp_path: Path) -> None:
    stack = tmp_path / "s.yaml"
    stack.write_text(
        "robot: talos\ndt: 0.01\nduration: 0.5\ncontacts: [left_foot, right_foot]\n"
        "noise: {joints: 0.001, seed: 4}\n"
        "tasks: [{kind: position, frames: [right_hand], gain: 2, offset: [0.1, 0, 0]}]\n"
    )
    out = tmp_path / "m.csv"
    result = run("simulate", str(stack), "--out", str(out), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "ms/step" in result.stdout
    motion = load_motion(out)
    talos = load_robot("talos")
    joints = motion.q[:, 7:] - talos.posture()[7:]
    assert 0.0005 < np.std(joints[0]) < 0.002  # the first sample carries the encoder noise


def test_existing_output_is_kept_unless_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "m.npz"
    out.write_bytes(b"precious")
    stack = str(example_stack("paper_reach_no_task.yaml"))
    result = run("simulate", stack, "--out", str(out), cwd=tmp_path)
    assert result.returncode == 2
    assert "exists" in result.stderr and "Traceback" not in result.stderr
    assert out.read_bytes() == b"precious"
    assert run("simulate", stack, "--out", str(out), "--overwrite", cwd=tmp_path).returncode == 0
    assert load_motion(out).robot == "talos"


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("robot: talos\nduration: 1\ntasks: [{kind: jump, gain: 1}]\n", "unknown kind"),
        ("robot: talos\ntasks: [\n", "invalid YAML"),
        (None, "not found"),
    ],
)
def test_bad_stack_file_gives_one_line_and_exit_code_2(
    tmp_path: Path, content: str | None, fragment: str
) -> None:
    stack = tmp_path / "bad.yaml"
    if content is not None:
        stack.write_text(content)
    result = run("simulate", str(stack), "--out", str(tmp_path / "m.npz"), cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("taskrec: error:")
    assert fragment in lines[0]
    assert not (tmp_path / "m.npz").exists()


def test_unwritable_output_gives_one_line(tmp_path: Path) -> None:
    stack = str(example_stack("paper_reach_no_task.yaml"))
    result = run("simulate", stack, "--out", str(tmp_path / "no" / "dir" / "m.npz"), cwd=tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    ("plot", "fragment"), [("errors.txt", "must end in .png"), ("m.npz", "must end in .png")]
)
def test_bad_plot_paths_are_refused_before_anything_is_written(
    tmp_path: Path, plot: str, fragment: str
) -> None:
    stack = str(example_stack("paper_reach_no_task.yaml"))
    out = tmp_path / "m.npz"
    result = run("simulate", stack, "--out", str(out), "--plot", str(tmp_path / plot), cwd=tmp_path)
    assert result.returncode == 2 and fragment in result.stderr
    assert not out.exists()


def test_absurd_duration_is_refused_in_one_line(tmp_path: Path) -> None:
    stack = tmp_path / "s.yaml"
    stack.write_text("duration: 1.0e12\ntasks: [{kind: com, gain: 1}]\n")
    result = run("simulate", str(stack), "--out", str(tmp_path / "m.npz"), cwd=tmp_path)
    assert result.returncode == 2 and "more than" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_info_summarizes_a_motion_and_refuses_a_bad_one(tmp_path: Path) -> None:
    assert main(["demo", "--out", str(tmp_path / "d")]) == 0
    good = run("info", str(tmp_path / "d" / "reach.npz"), cwd=tmp_path)
    assert good.returncode == 0 and "robot talos, 801 samples" in good.stdout
    bad = tmp_path / "bad.npz"
    bad.write_bytes((tmp_path / "d" / "reach.npz").read_bytes()[:500])
    result = run("info", str(bad), cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0]
    other = run("info", str(tmp_path / "d" / "reach.npz"), "--robot", "romeo", cwd=tmp_path)
    assert other.returncode == 2 and "romeo" in other.stderr


@pytest.fixture(scope="module")
def scale_motion(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("scale")
    out = folder / "scale.npz"
    assert main(["simulate", str(example_stack("paper_scale_test.yaml")), "--out", str(out)]) == 0
    return out


def test_recognize_prints_the_stack_and_writes_json_then_replay_re_executes_it(
    scale_motion: Path, tmp_path: Path
) -> None:
    result_path = tmp_path / "r.json"
    rec = run("recognize", str(scale_motion), "--json", str(result_path), cwd=tmp_path)
    assert rec.returncode == 0, rec.stderr
    lines = rec.stdout.splitlines()
    assert lines[0] == "robot talos; contacts: left_foot"
    rows = {line.split()[1]: line.split() for line in lines[2:7]}
    assert set(rows) == {
        "gaze:head",
        "position:left_hand",
        "position:right_hand",
        "com[xy]",
        "position:right_foot",
    }
    assert rows["position:right_hand"][3] == "2.002" and rows["com[xy]"][5] == "hold"
    content = json.loads(result_path.read_text())
    assert content["robot"] == "talos" and len(content["tasks"]) == 5
    replay_path = tmp_path / "replay.npz"
    rep = run(
        "replay",
        str(result_path),
        "--motion",
        str(scale_motion),
        "--out",
        str(replay_path),
        cwd=tmp_path,
    )
    assert rep.returncode == 0, rep.stderr
    assert "joint RMS" in rep.stdout
    rms = float(rep.stdout.split("joint RMS ")[1].split()[0])
    assert rms < 1e-3
    assert len(load_motion(replay_path)) == len(load_motion(scale_motion))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--contacts", "nose"], "unknown frame 'nose'"),
        (["--contacts", "left_hand"], "contact 'left_hand' moves"),
        (["--robot", "romeo"], "motion is for robot 'talos', not 'romeo'"),
        (["--json", "out.txt"], "must end in .json"),
    ],
)
def test_recognize_refuses_bad_input_in_one_line(
    scale_motion: Path, tmp_path: Path, extra: list[str], message: str
) -> None:
    result = run("recognize", str(scale_motion), *extra, cwd=tmp_path)
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_recognize_keeps_an_existing_json_and_replay_refuses_an_empty_result(
    scale_motion: Path, tmp_path: Path
) -> None:
    existing = tmp_path / "r.json"
    existing.write_text("mine")
    result = run("recognize", str(scale_motion), "--json", str(existing), cwd=tmp_path)
    assert result.returncode == 2 and "exists" in result.stderr
    assert existing.read_text() == "mine"
    empty = tmp_path / "empty.json"
    empty.write_text("")
    rep = run("replay", str(empty), "--motion", str(scale_motion), "--out", "x.npz", cwd=tmp_path)
    assert rep.returncode == 2 and "empty" in rep.stderr
    assert not (tmp_path / "x.npz").exists()


def test_recognize_with_a_candidate_file(scale_motion: Path, tmp_path: Path) -> None:
    candidates = tmp_path / "c.yaml"
    candidates.write_text(
        "- {kind: position, frames: [left_hand]}\n- {kind: gaze, frames: [head]}\n"
    )
    result = run("recognize", str(scale_motion), "--candidates", str(candidates), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    # The right hand and the holds are not candidates: the verdict says partial, and when.
    assert "verdict: partial" in result.stdout and "unexplained at 0.00-" in result.stdout
    assert "incomplete" in result.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("- {kind: position, frames: [left_hand], target: [1, 2, 3]}\n")
    result = run("recognize", str(scale_motion), "--candidates", str(bad), cwd=tmp_path)
    assert result.returncode == 2 and "unexpected key(s) target" in result.stderr


def test_paper_refuses_a_folder_that_already_has_its_figures(tmp_path: Path) -> None:
    (tmp_path / "fig2_left_hand_paths.png").write_bytes(b"mine")
    result = run("paper", "--out", str(tmp_path), cwd=tmp_path)
    assert result.returncode == 2 and "exists" in result.stderr
    assert (tmp_path / "fig2_left_hand_paths.png").read_bytes() == b"mine"


def test_imitate_writes_a_talos_motion_and_keeps_existing_files(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    out, plot = tmp_path / "punch_talos.npz", tmp_path / "punch_talos.png"
    result = run(
        "imitate",
        "humanoid3d_punch",
        "--robot",
        "talos",
        "--out",
        str(out),
        "--plot",
        str(plot),
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr
    rms = {
        line.split()[0]: float(line.split()[2])
        for line in result.stdout.splitlines()
        if " RMS " in line and line.startswith("  ")
    }
    assert set(rms) == {"right_hand", "left_hand"} and max(rms.values()) <= 3.0  # cm
    motion = load_motion(out)
    assert motion.robot == "talos"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = run("imitate", "humanoid3d_punch", "--out", str(out), cwd=tmp_path)
    assert again.returncode == 2 and "exists" in again.stderr


def test_human_reports_the_punching_hand(tmp_path: Path) -> None:
    pytest.importorskip("pybullet")
    result = run("human", "humanoid3d_punch", "--out", str(tmp_path / "punch"), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "task position:right_hand" in result.stdout
    assert any(p.suffix == ".png" for p in (tmp_path / "punch").iterdir())


def test_recognize_uses_and_records_the_settings_file_and_flags(
    scale_motion: Path, tmp_path: Path
) -> None:
    settings = tmp_path / "s.yaml"
    settings.write_text("floor: 0.5\nmoving_snr: 6\ncontroller:\n  damping: 0.1\n")
    out = tmp_path / "r.json"
    argv = ["recognize", str(scale_motion), "--settings", str(settings), "--json", str(out)]
    rec = run(*argv, "--significance", "4", cwd=tmp_path)
    assert rec.returncode == 0, rec.stderr
    content = json.loads(out.read_text())
    assert len(content["tasks"]) < 5  # the default floor finds 5 (test above)
    recorded = content["settings"]
    assert recorded["floor"] == 0.5 and recorded["moving_snr"] == 6.0
    assert recorded["significance"] == 4.0 and recorded["controller"]["damping"] == 0.1


def test_segment_takes_the_settings_flags(scale_motion: Path, tmp_path: Path) -> None:
    bad = run("segment", str(scale_motion), "--floor", "2", cwd=tmp_path)
    assert bad.returncode == 2
    assert bad.stderr.startswith("taskrec: error: --floor: field 'floor' must be")
    out = tmp_path / "s.json"
    seg = run("segment", str(scale_motion), "--floor", "0.5", "--json", str(out), cwd=tmp_path)
    assert seg.returncode == 0, seg.stderr
    segments = json.loads(out.read_text())["segments"]
    assert segments and all(len(s["tasks"]) < 5 for s in segments)
    # Each segment's verdict is printed beside its tasks and written with them.
    states = [s["verdict"]["state"] for s in segments]
    assert all(f"[{state}, " in seg.stdout for state in states)


def test_follow_refuses_a_bad_flag_before_reading_the_stream(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["recognize", "--follow", "--decision-step", "-1"]) == 2
    assert "--decision-step: field 'decision_step'" in capsys.readouterr().err


def test_recognize_accepts_more_unexplained_motion(scale_motion: Path, tmp_path: Path) -> None:
    """``--unexplained`` is the share of motion left unexplained the user accepts: the holds
    and part of the stack go, and the verdict is explained, with the share left printed."""
    full = run("recognize", str(scale_motion), cwd=tmp_path)
    loose = run("recognize", str(scale_motion), "--unexplained", "0.6", cwd=tmp_path)
    assert full.returncode == loose.returncode == 0, loose.stderr
    assert "verdict: explained (0.00 %" in full.stdout
    assert "verdict: explained" in loose.stdout and "60.00 % accepted" in loose.stdout
    assert "within the share accepted unexplained" in loose.stdout
    assert loose.stdout.count(" hold ") < full.stdout.count(" hold ")
