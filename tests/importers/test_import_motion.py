"""Foreign motion files: exact round trips, a wrong quaternion order swapped or refused, and
one-line errors naming the file and the field."""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from taskrec.errors import MotionError, TaskrecWarning
from taskrec.importers.load import detect_format, export_motion, import_motion, load_motion
from taskrec.motion import Motion, save_motion
from taskrec.robot import Robot
from taskrec.robots import load_robot

FOREIGN = [("mujoco", ".npz"), ("mujoco", ".csv"), ("retargeted-csv", ".csv")]


@pytest.fixture(scope="module", params=["g1", "talos"])
def robot(request: pytest.FixtureRequest) -> Robot:
    return load_robot(request.param)


def turning_motion(robot: Robot, samples: int = 40, fps: float = 30.0) -> Motion:
    """The reference posture turning about z by 0 to 3 rad, its joints swaying inside limits."""
    q = np.tile(robot.posture(), (samples, 1))
    for k, yaw in enumerate(np.linspace(0.0, 3.0, samples)):
        q[k, 3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.0, yaw)).coeffs()
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    q[:, 7:] = np.clip(q[:, 7:] + 0.05 * np.sin(np.linspace(0, 3, samples))[:, None], lo, hi)
    return Motion(np.arange(samples) / fps, q, robot.name, robot.joint_names)


@pytest.mark.parametrize(("kind", "suffix"), FOREIGN)
def test_every_format_reads_back_exactly(
    robot: Robot, kind: str, suffix: str, tmp_path: Path
) -> None:
    motion = turning_motion(robot)
    path = export_motion(motion, tmp_path / f"m{suffix}", robot, format=kind)
    assert detect_format(path) == kind or (kind, suffix) == ("mujoco", ".csv")
    read = import_motion(path, robot, format=kind)
    np.testing.assert_array_equal(read.motion.q, motion.q)
    np.testing.assert_array_equal(read.motion.t, motion.t)
    assert read.notes == () and read.quaternion == ("xyzw" if kind == "retargeted-csv" else "wxyz")


@pytest.mark.parametrize(("kind", "suffix"), FOREIGN)
def test_a_wrong_quaternion_order_is_swapped_with_a_note(
    robot: Robot, kind: str, suffix: str, tmp_path: Path
) -> None:
    motion = turning_motion(robot)
    path = export_motion(motion, tmp_path / f"m{suffix}", robot, format=kind)
    wrong = "wxyz" if kind == "retargeted-csv" else "xyzw"
    read = import_motion(path, robot, format=kind, quaternion=wrong)
    assert read.quaternion != wrong
    assert len(read.notes) == 1 and f"read as {read.quaternion}, not {wrong}" in read.notes[0]
    np.testing.assert_array_equal(read.motion.q, motion.q)


def standing_motion(robot: Robot, heading: float, samples: int = 40) -> Motion:
    """The reference posture facing ``heading`` [rad] from +x, its joints swaying."""
    q = np.tile(robot.posture(), (samples, 1))
    q[:, 3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.0, heading)).coeffs()
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    q[:, 7:] = np.clip(q[:, 7:] + 0.05 * np.sin(np.linspace(0, 3, samples))[:, None], lo, hi)
    return Motion(np.arange(samples) / 30.0, q, robot.name, robot.joint_names)


@pytest.mark.parametrize("heading", [0.1, -0.3])
def test_a_wrong_order_that_still_stands_is_swapped_for_the_more_upright_one(
    robot: Robot, heading: float, tmp_path: Path
) -> None:
    # Written x y z w, read w x y z: a half turn about an axis `heading` off the vertical, the
    # robot upright enough with its feet on the ground, but leaning by `heading`.
    motion = standing_motion(robot, heading)
    path = export_motion(motion, tmp_path / "m.csv", robot, format="retargeted-csv")
    read = import_motion(path, robot, quaternion="wxyz")
    assert read.quaternion == "xyzw" and "it stands better" in read.notes[0]
    np.testing.assert_array_equal(read.motion.q, motion.q)
    assert import_motion(path, robot).notes == ()  # the right order is kept, without a note


def test_facing_the_one_ambiguous_heading_keeps_the_stated_order(tmp_path: Path) -> None:
    # Facing +x, the other reading is the same robot facing -x: nothing tells them apart.
    robot = load_robot("g1")
    path = export_motion(
        standing_motion(robot, 0.0), tmp_path / "m.csv", robot, format="retargeted-csv"
    )
    read = import_motion(path, robot, quaternion="wxyz")
    assert read.quaternion == "wxyz" and read.notes == ()


def test_a_clip_that_never_stands_takes_the_order_with_stiller_feet(tmp_path: Path) -> None:
    from taskrec.mocap.deepmimic import load_clip
    from taskrec.mocap.humanoid import load_humanoid

    humanoid = load_humanoid()
    motion = load_clip("humanoid3d_crawl")  # on all fours: never upright
    path = export_motion(motion, tmp_path / "m.npz", humanoid, format="mujoco")
    read = import_motion(path, humanoid, quaternion="xyzw")
    assert read.quaternion == "wxyz" and any("stands in neither order" in n for n in read.notes)
    np.testing.assert_array_equal(read.motion.q, motion.q)
    assert import_motion(path, humanoid).quaternion == "wxyz"


def test_a_robot_floating_above_the_ground_is_refused_in_either_order(tmp_path: Path) -> None:
    robot = load_robot("g1")
    motion = turning_motion(robot)
    motion.q[:, 2] += 2.0
    path = export_motion(motion, tmp_path / "m.csv", robot, format="retargeted-csv")
    with pytest.raises(MotionError, match=r"m\.csv: root quaternion: read as xyzw.*off the ground"):
        import_motion(path, robot)


def test_joint_names_are_matched_and_limits_checked(tmp_path: Path) -> None:
    robot = load_robot("g1")
    motion = turning_motion(robot)
    path = export_motion(motion, tmp_path / "m.npz", robot, format="mujoco")
    with np.load(path) as z:
        rows, names = z["qpos"].copy(), list(z["joint_names"])
    # Columns in another order, named: read back to the same motion.
    order = [*range(7), *reversed(range(7, rows.shape[1]))]
    np.savez(tmp_path / "shuffled.npz", qpos=rows[:, order], fps=30.0, joint_names=names[::-1])
    np.testing.assert_array_equal(
        import_motion(tmp_path / "shuffled.npz", robot).motion.q, motion.q
    )
    # A knee a little beyond its limit is noted; in degrees it is refused.
    knee = 7 + names.index("left_knee_joint")
    rows[5, knee] = robot.model.upperPositionLimit[knee] + 0.2
    np.savez(tmp_path / "over.npz", qpos=rows, fps=30.0)
    notes = import_motion(tmp_path / "over.npz", robot).notes
    assert len(notes) == 1 and "left_knee_joint by 0.2" in notes[0]
    rows[:, 7:] = np.degrees(rows[:, 7:])
    np.savez(tmp_path / "degrees.npz", qpos=rows, fps=30.0)
    with pytest.raises(MotionError, match=r"degrees\.npz: joint '.*' is .* beyond its limit"):
        import_motion(tmp_path / "degrees.npz", robot)
    np.savez(tmp_path / "named.npz", qpos=rows, fps=30.0, joint_names=["nope", *names[1:]])
    with pytest.raises(MotionError, match=r"named\.npz: joint names .* unknown nope"):
        import_motion(tmp_path / "named.npz", robot)


def test_bad_files_get_one_line_errors_naming_the_field(tmp_path: Path) -> None:
    robot = load_robot("g1")
    rows = np.zeros((3, robot.nq))
    text = io.StringIO()
    np.savetxt(text, rows, delimiter=",")
    (tmp_path / "norate.csv").write_text(text.getvalue())
    cases = {
        "norate.csv": "states no sample rate; pass fps",
        "narrow.csv": r"qpos has shape \(2, 3\)",
        "header.csv": "not a header-less numeric CSV",
        "rate.npz": "fps must be a rate",
        "quat.csv": "columns 3-6 are not a unit quaternion",
    }
    (tmp_path / "narrow.csv").write_text("# fps: 30\n1,2,3\n4,5,6\n")
    (tmp_path / "header.csv").write_text("# fps: 30\nx,y,z\n1,2,3\n")
    np.savez(tmp_path / "rate.npz", qpos=rows, fps=-1.0)
    (tmp_path / "quat.csv").write_text("# fps: 30\n" + text.getvalue())
    for name, message in cases.items():
        kind = "mujoco" if name.endswith(".npz") else "retargeted-csv"
        with pytest.raises(MotionError, match=message) as caught:
            import_motion(tmp_path / name, robot, format=kind)
        assert str(caught.value).startswith(str(tmp_path / name))
        assert "\n" not in str(caught.value)
    with pytest.raises(MotionError, match="does not name its robot"):
        import_motion(tmp_path / "rate.npz")
    with pytest.raises(MotionError, match="states fps 30, not 25"):
        import_motion(tmp_path / "quat.csv", robot, fps=25.0)


def test_load_motion_reads_every_format_and_warns_what_it_fixed(tmp_path: Path) -> None:
    robot = load_robot("g1")
    motion = turning_motion(robot)
    own = save_motion(motion, tmp_path / "own.csv", robot=robot)
    assert detect_format(own) == "taskrec"
    np.testing.assert_array_equal(load_motion(own).q, motion.q)
    foreign = export_motion(motion, tmp_path / "m.npz", robot, format="mujoco")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        read = load_motion(foreign, robot, quaternion="xyzw")
    np.testing.assert_array_equal(read.q, motion.q)
    assert [w.category for w in caught] == [TaskrecWarning]
    assert str(caught[0].message).startswith(f"{foreign}: root quaternion read as wxyz")
