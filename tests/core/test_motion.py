"""Motion container and its .npz / .csv files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from taskrec.errors import MotionError
from taskrec.importers.load import load_motion
from taskrec.motion import Motion, save_motion
from taskrec.robot import Robot
from taskrec.robots import load_robot


@pytest.fixture(scope="module")
def talos() -> Robot:
    return load_robot("talos")


def make_motion(robot: Robot, n: int = 4, seed: int = 0) -> Motion:
    """``n`` samples: the default posture plus small random offsets on the 1-dof joints."""
    rng = np.random.default_rng(seed)
    q = np.tile(robot.posture(), (n, 1))
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        if joint.nq == 1:
            q[:, joint.idx_q] += rng.uniform(-0.1, 0.1, n)
    t = 0.01 * np.arange(n) + rng.uniform(0, 1e-3)
    return Motion(t, q, robot.name, robot.joint_names)


def assert_same(a: Motion, b: Motion) -> None:
    assert np.array_equal(a.t, b.t)
    assert np.array_equal(a.q, b.q)
    assert a.robot == b.robot
    assert a.joint_names == b.joint_names


def save_npz_raw(path: Path, motion: Motion, **override: object) -> Path:
    arrays = {
        "t": motion.t,
        "q": motion.q,
        "robot": np.array(motion.robot),
        "joint_names": np.array(motion.joint_names),
    }
    arrays.update(override)
    np.savez(path, **arrays)
    return path


def permuted(motion: Motion, robot: Robot, seed: int = 1) -> Motion:
    """The same motion with its joints (and q columns, consistently) in a shuffled order."""
    order = list(np.random.default_rng(seed).permutation(motion.joint_names))
    model = robot.model
    cols = [
        np.arange(model.joints[model.getJointId(n)].nq) + model.joints[model.getJointId(n)].idx_q
        for n in order
    ]
    return Motion(motion.t, motion.q[:, np.concatenate(cols)], motion.robot, order)


# --- the container ------------------------------------------------------------------------------


def test_properties(talos: Robot) -> None:
    m = make_motion(talos, n=5)
    assert len(m) == 5
    assert m.duration == pytest.approx(0.04)
    assert m.dt == pytest.approx(0.01)
    assert m.check_robot(talos) is m


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (lambda t, q: (t, q[:, :, None]), "q must have shape"),
        (lambda t, q: (t[:-1], q), "q must have shape"),
        (lambda t, q: (t[:0], q[:0]), "non-empty"),
        (lambda t, q: (t.astype(str), q), "must hold numbers"),
    ],
)
def test_bad_shapes(talos: Robot, change, fragment: str) -> None:
    m = make_motion(talos)
    t, q = change(m.t, m.q)
    with pytest.raises(MotionError, match=fragment):
        Motion(t, q, m.robot, m.joint_names)


def test_nan_in_q(talos: Robot) -> None:
    m = make_motion(talos)
    m.q[2, 10] = np.nan
    with pytest.raises(MotionError, match=r"NaN or infinite.*sample 2"):
        Motion(m.t, m.q, m.robot, m.joint_names)


def test_non_increasing_time(talos: Robot) -> None:
    m = make_motion(talos)
    m.t[3] = m.t[2]
    with pytest.raises(MotionError, match="not strictly increasing at sample 3"):
        Motion(m.t, m.q, m.robot, m.joint_names)


def test_unnormalized_quaternion(talos: Robot) -> None:
    m = make_motion(talos)
    m.q[1, 3:7] *= 1.01
    with pytest.raises(MotionError, match="unit norm at sample 1"):
        m.check_robot(talos)


def test_check_robot_reorders_to_model_order(talos: Robot) -> None:
    m = make_motion(talos)
    shuffled = permuted(m, talos)
    assert shuffled.joint_names != m.joint_names
    assert not np.array_equal(shuffled.q, m.q)
    assert_same(shuffled.check_robot(talos), m)


# --- files --------------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_round_trip_exact(talos: Robot, tmp_path: Path, suffix: str) -> None:
    m = make_motion(talos)
    path = save_motion(m, tmp_path / f"m{suffix}")
    assert path == tmp_path / f"m{suffix}"
    assert_same(load_motion(path), m)
    assert_same(load_motion(path, talos), m)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


def test_csv_layout(talos: Robot, tmp_path: Path) -> None:
    lines = save_motion(make_motion(talos), tmp_path / "m.csv").read_text().splitlines()
    assert lines[0] == "# robot: talos"
    assert lines[1] == "# joints: " + ",".join(talos.joint_names)
    assert lines[2] == "t," + ",".join(talos.configuration_names())
    assert len(lines) == 3 + 4


def test_csv_shuffled_columns(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_motion(m, tmp_path / "m.csv")
    lines = path.read_text().splitlines()
    table = [line.split(",") for line in lines[2:]]
    order = [0, *(1 + np.random.default_rng(3).permutation(talos.nq))]
    shuffled = [",".join(row[k] for k in order) for row in table]
    path.write_text("\n".join(lines[:2] + shuffled) + "\n")
    assert path.read_text() != "\n".join(lines) + "\n"
    assert_same(load_motion(path), m)


def test_csv_of_permuted_motion(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_motion(permuted(m, talos), tmp_path / "m.csv")
    assert_same(load_motion(path), m)


def test_npz_permuted_joints_reordered(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_motion(permuted(m, talos), tmp_path / "m.npz")
    with np.load(path) as z:
        assert list(z["joint_names"]) != m.joint_names
    assert_same(load_motion(path), m)


def test_csv_without_robot_line(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_motion(m, tmp_path / "m.csv")
    path.write_text("\n".join(path.read_text().splitlines()[2:]) + "\n")
    with pytest.raises(MotionError, match="no '# robot:' line; pass the robot"):
        load_motion(path)
    assert_same(load_motion(path, talos), m)


def test_nan_in_file(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    q = m.q.copy()
    q[1, 12] = np.nan
    path = save_npz_raw(tmp_path / "m.npz", m, q=q)
    with pytest.raises(MotionError, match=r"m\.npz: q has NaN"):
        load_motion(path)


def test_non_increasing_time_in_csv(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    lines = path.read_text().splitlines()
    lines[-1] = lines[-2]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MotionError, match="not strictly increasing"):
        load_motion(path)


def test_unnormalized_quaternion_in_file(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    q = m.q.copy()
    q[2, 6] += 0.01
    path = save_npz_raw(tmp_path / "m.npz", m, q=q)
    with pytest.raises(MotionError, match="not of unit norm at sample 2"):
        load_motion(path)


def test_wrong_width_npz(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_npz_raw(tmp_path / "m.npz", m, q=m.q[:, :-1])
    with pytest.raises(MotionError, match=rf"38 configuration columns.*needs {talos.nq}"):
        load_motion(path)


def test_missing_joint_npz(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_npz_raw(tmp_path / "m.npz", m, joint_names=np.array(m.joint_names[:-1]))
    with pytest.raises(MotionError, match=f"missing {m.joint_names[-1]}"):
        load_motion(path)


def test_missing_column_csv(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    lines = path.read_text().splitlines()
    cut = [",".join(line.split(",")[:-1]) for line in lines[2:]]  # drop the last column
    path.write_text("\n".join(lines[:1] + cut) + "\n")
    missing = talos.configuration_names()[-1]
    with pytest.raises(MotionError, match=rf"missing column.*{missing}"):
        load_motion(path)


def test_extra_column_csv(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    lines = path.read_text().splitlines()
    grown = [lines[2] + ",bogus_joint"] + [line + ",0" for line in lines[3:]]
    path.write_text("\n".join(lines[:2] + grown) + "\n")
    with pytest.raises(MotionError, match=r"unexpected column.*bogus_joint"):
        load_motion(path)


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_motion_of_another_robot(talos: Robot, tmp_path: Path, suffix: str) -> None:
    romeo = load_robot("romeo")
    path = save_motion(make_motion(romeo), tmp_path / f"m{suffix}")
    assert load_motion(path).robot == "romeo"
    with pytest.raises(MotionError, match="motion is for robot 'romeo', not 'talos'"):
        load_motion(path, talos)


def test_check_robot_other_robot(talos: Robot) -> None:
    with pytest.raises(MotionError, match="for robot 'romeo', not 'talos'"):
        make_motion(load_robot("romeo")).check_robot(talos)


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_unknown_robot_in_file(talos: Robot, tmp_path: Path, suffix: str) -> None:
    m = make_motion(talos)
    path = save_motion(m, tmp_path / f"m{suffix}")
    if suffix == ".npz":
        save_npz_raw(path, m, robot=np.array("marvin"))
    else:
        path.write_text(path.read_text().replace("# robot: talos", "# robot: marvin"))
    with pytest.raises(MotionError, match="unknown robot 'marvin'"):
        load_motion(path)


@pytest.mark.parametrize(("suffix", "fragment"), [(".npz", "cannot read"), (".csv", "empty")])
def test_empty_file(tmp_path: Path, suffix: str, fragment: str) -> None:
    path = tmp_path / f"m{suffix}"
    path.write_bytes(b"")
    with pytest.raises(MotionError, match=fragment):
        load_motion(path)


def test_truncated_npz(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.npz")
    data = path.read_bytes()
    for keep in (len(data) // 2, len(data) - 10, 30):
        path.write_bytes(data[:keep])
        with pytest.raises(MotionError, match=r"cannot read .*m\.npz"):
            load_motion(path)


def test_truncated_csv(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    text = path.read_text()
    path.write_text(text[: len(text) - len(text.splitlines()[-1]) // 2])
    with pytest.raises(MotionError, match=r"data row 4 has .* values.*truncated"):
        load_motion(path)


def test_non_numeric_csv(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    lines = path.read_text().splitlines()
    cells = lines[4].split(",")
    cells[5] = "oops"
    lines[4] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MotionError, match="data row 2 has a non-numeric value 'oops'"):
        load_motion(path)


def test_csv_without_rows(talos: Robot, tmp_path: Path) -> None:
    path = save_motion(make_motion(talos), tmp_path / "m.csv")
    path.write_text("\n".join(path.read_text().splitlines()[:3]) + "\n")
    with pytest.raises(MotionError, match="no data rows"):
        load_motion(path)


def test_object_array_refused(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    q = np.empty(m.q.shape, dtype=object)
    q[...] = m.q
    path = save_npz_raw(tmp_path / "m.npz", m, q=q)
    with pytest.raises(MotionError, match="holds Python objects"):
        load_motion(path)


def test_missing_array_in_npz(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = tmp_path / "m.npz"
    np.savez(path, t=m.t, q=m.q)
    with pytest.raises(MotionError, match=r"lacks the array.*robot, joint_names"):
        load_motion(path)


def test_wrong_dtype_in_npz(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    path = save_npz_raw(tmp_path / "m.npz", m, robot=np.array(3))
    with pytest.raises(MotionError, match="'robot' must be a single string"):
        load_motion(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MotionError, match=r"motion file not found: .*nothing\.npz"):
        load_motion(tmp_path / "nothing.npz")


def test_unknown_suffix(talos: Robot, tmp_path: Path) -> None:
    with pytest.raises(MotionError, match="unknown motion file type"):
        save_motion(make_motion(talos), tmp_path / "m.txt")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_save_refuses_to_overwrite(talos: Robot, tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"m{suffix}"
    path.write_bytes(b"precious")
    with pytest.raises(MotionError, match="exists; pass overwrite=True"):
        save_motion(make_motion(talos), path)
    assert path.read_bytes() == b"precious"
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    m = make_motion(talos, seed=5)
    save_motion(m, path, overwrite=True)
    assert_same(load_motion(path), m)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_save_into_missing_directory(talos: Robot, tmp_path: Path) -> None:
    with pytest.raises(MotionError, match="cannot write"):
        save_motion(make_motion(talos), tmp_path / "no" / "m.npz")


def test_csv_needs_a_robot_to_name_columns(talos: Robot, tmp_path: Path) -> None:
    m = make_motion(talos)
    renamed = Motion(m.t, m.q, "my_talos", m.joint_names)
    with pytest.raises(MotionError, match="pass robot="):
        save_motion(renamed, tmp_path / "m.csv")
    save_motion(renamed, tmp_path / "m.npz")  # npz needs no robot
