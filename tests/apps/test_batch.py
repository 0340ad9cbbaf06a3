"""Batch recognition: parallel and Dask runs equal a serial one, a killed run resumes, a failing
file is reported without stopping the others, bad input is refused in one line."""

from __future__ import annotations

import csv
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from _motions import generate_motions

from taskrec.apps import batch
from taskrec.apps.batch import BatchOptions, run_batch
from taskrec.apps.batch_files import result_names
from taskrec.apps.cli import main
from taskrec.robot import Robot

COUNT = 20


def comparable(path: Path) -> dict:
    """A result's JSON without its run time."""
    content = json.loads(path.read_text())
    content["info"].pop("seconds")
    return content


def assert_same(a: object, b: object, where: str = "") -> None:
    """Same structure, strings, booleans and integers; floats equal to 1e-9 relative (worker
    processes run BLAS on one thread, which may change the last bits of a sum)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for key in a:
            assert_same(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{k}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert isinstance(b, (int, float)) and b == pytest.approx(a, rel=1e-9, abs=1e-12), where
    else:
        assert a == b and type(a) is type(b), where


def read_summary(folder: Path) -> list[dict[str, str]]:
    with open(folder / "summary.csv", newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def motions(talos: Robot, tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("motions")
    generate_motions(talos, folder, COUNT)
    return folder


@pytest.fixture(scope="module")
def serial(motions: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("serial") / "results"
    summary = run_batch(motions, out, jobs=1)
    assert summary.counts == {"reused": 0, "done": COUNT, "failed": 0}
    return out


def test_serial_run_writes_one_result_and_one_row_per_file(motions: Path, serial: Path) -> None:
    results = sorted(p.name for p in serial.glob("*.json"))
    assert results == [f"m{i:02d}.npz.json" for i in range(COUNT)]
    rows = read_summary(serial)
    assert [Path(r["file"]).name for r in rows] == [f"m{i:02d}.npz" for i in range(COUNT)]
    for row in rows:
        assert row["status"] == "ok" and row["error"] == ""
        assert row["task_names"].split(";") and "position:right_hand" in row["task_names"]
        assert int(row["samples"]) == 151 and float(row["duration_s"]) == pytest.approx(1.5)
    # A recognized gain is the simulated one (the first motion's right hand).
    first = json.loads((serial / "m00.npz.json").read_text())
    gain = np.random.default_rng(0).uniform(2, 6)
    assert first["tasks"][[t["name"] for t in first["tasks"]].index("position:right_hand")][
        "gain"
    ] == pytest.approx(gain, rel=2e-2)
    import pyarrow.parquet as pq

    table = pq.read_table(serial / "summary.parquet").to_pylist()
    assert [r["file"] for r in table] == [r["file"] for r in rows]
    assert [r["tasks"] for r in table] == [int(r["tasks"]) for r in rows]


def test_killed_parallel_run_resumes_to_the_serial_results(
    motions: Path, serial: Path, tmp_path: Path
) -> None:
    out = tmp_path / "results"
    command = [sys.executable, "-m", "taskrec", "batch", str(motions), "--out", str(out)]
    proc = subprocess.Popen(
        [*command, "--jobs", "2", "--quiet"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    try:
        while len(list(out.glob("*.json"))) < 3:
            assert proc.poll() is None, "the batch ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch and its workers, as a crash would
        proc.wait()
    at_kill = {p.name for p in out.glob("*.json")}
    assert 3 <= len(at_kill) < COUNT, "killed too late to test resuming"
    for path in out.glob("*.json"):  # whatever is there is whole
        comparable(path)
    assert main(["batch", str(motions), "--out", str(out), "--jobs", "2", "--quiet"]) == 0
    names = sorted(p.name for p in out.iterdir())
    expected = sorted([f"m{i:02d}.npz.json" for i in range(COUNT)])
    assert names == sorted([*expected, "summary.csv", "summary.parquet"])  # no leftovers
    rows = read_summary(out)
    assert sorted(Path(r["file"]).name for r in rows) == [n.removesuffix(".json") for n in expected]
    reused = {r["result"] for r in rows if r["reused"] == "True"}
    assert at_kill <= reused and len(reused) < COUNT
    for name in expected:
        assert_same(comparable(out / name), comparable(serial / name), name)
    serial_rows = {r["file"]: r for r in read_summary(serial)}
    for row in rows:
        ref = serial_rows[row["file"]]
        for key in ("status", "task_names", "tasks", "complete", "samples"):
            assert row[key] == ref[key]


def test_dask_local_cluster_equals_the_joblib_run(
    motions: Path, serial: Path, tmp_path: Path
) -> None:
    distributed = pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        processes=True,
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        summary = run_batch(motions, out, dask_address=cluster.scheduler_address)
    assert summary.counts["done"] == COUNT and not summary.failed
    for path in sorted(serial.glob("*.json")):
        assert_same(comparable(out / path.name), comparable(path), path.name)


def test_a_failing_file_is_reported_and_the_others_go_on(
    talos: Robot, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "in"
    generate_motions(talos, folder, 2, duration=1.0)
    (folder / "broken.npz").write_bytes(b"not a zip file")
    out = tmp_path / "out"
    assert main(["batch", str(folder), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "broken.npz" in err and "Traceback" not in err
    rows = {Path(r["file"]).name: r for r in read_summary(out)}
    assert set(rows) == {"broken.npz", "m00.npz", "m01.npz"}
    assert rows["broken.npz"]["status"] == "failed" and rows["broken.npz"]["error"]
    assert rows["m00.npz"]["status"] == rows["m01.npz"]["status"] == "ok"
    assert not (out / "broken.npz.json").exists()
    # Re-run: the good ones are reused, the broken one is tried (and fails) again.
    summary = run_batch(folder, out)
    assert summary.counts == {"reused": 2, "done": 0, "failed": 1}


def test_wrong_robot_fails_each_file_with_its_reason(
    talos: Robot, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "in"
    generate_motions(talos, folder, 1, duration=1.0)
    summary = run_batch(folder, tmp_path / "out", BatchOptions(robot="romeo"))
    assert summary.counts["failed"] == 1
    assert "romeo" in summary.rows[0]["error"] or "talos" in summary.rows[0]["error"]


@pytest.mark.parametrize(
    ("inputs", "message"),
    [
        ("{tmp}/empty", "no motion file"),
        ("{tmp}/empty/*.npz", "no file matches"),
        ("{tmp}/missing", "no such folder"),
        ("{tmp}/file.txt", "not a folder or a glob"),
    ],
)
def test_bad_inputs_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], inputs: str, message: str
) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "file.txt").write_text("x")
    code = main(["batch", inputs.format(tmp=tmp_path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("taskrec: error: ") and message in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_unknown_robot_is_refused_before_any_work(
    motions: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["batch", str(motions), "--out", str(tmp_path / "o"), "--robot", "robby"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("taskrec: error: unknown robot 'robby'") and not (tmp_path / "o").exists()


def test_results_inside_the_input_folder_are_not_inputs(talos: Robot, tmp_path: Path) -> None:
    generate_motions(talos, tmp_path, 2, duration=1.0)
    assert run_batch(tmp_path, tmp_path).counts == {"reused": 0, "done": 2, "failed": 0}
    again = run_batch(tmp_path, tmp_path)  # summary.csv is there now: not a motion
    assert again.counts == {"reused": 2, "done": 0, "failed": 0} and len(again.rows) == 2


def test_results_folder_that_is_a_file_is_refused(
    motions: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "taken"
    target.write_text("the user's file")
    assert main(["batch", str(motions), "--out", str(target)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert target.read_text() == "the user's file"


def test_unreachable_dask_scheduler_is_a_one_line_error(
    motions: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch
) -> None:
    pytest.importorskip("dask.distributed")
    monkeypatch.setattr(batch, "DASK_TIMEOUT", 1.0)
    code = main(
        ["batch", str(motions), "--out", str(tmp_path / "o"), "--dask", "tcp://127.0.0.1:9"]
    )
    err = capsys.readouterr().err
    assert code == 2 and "cannot reach the Dask scheduler" in err
    assert len(err.strip().splitlines()) == 1


def test_workers_get_paths_not_models(motions: Path) -> None:
    # What joblib ships to a worker per file: a path and the options, a few hundred bytes.
    payload = pickle.dumps((str(next(motions.iterdir())), BatchOptions(contacts=("left_foot",))))
    assert len(payload) < 1000
    # And a worker loads a robot once per process.
    assert batch.worker_robot("talos") is batch.worker_robot("talos")


def _recognize_and_count(path: str) -> tuple[int, int, str | None]:
    outcome = batch.recognize_file(path, BatchOptions())
    return os.getpid(), batch.worker_robot.cache_info().misses, outcome["error"]


def test_each_worker_process_loads_its_robot_once(motions: Path) -> None:
    import joblib

    paths = [str(p) for p in sorted(motions.glob("*.npz"))[:8]]
    runs = joblib.Parallel(n_jobs=2)(joblib.delayed(_recognize_and_count)(p) for p in paths)
    assert all(error is None for _, _, error in runs)
    loads = {pid: misses for pid, misses, _ in runs}
    assert set(loads.values()) == {1}  # however many files a process recognized


def test_result_names_keep_inputs_of_different_folders_apart(tmp_path: Path) -> None:
    names = result_names([tmp_path / "a" / "x.npz", tmp_path / "b" / "x.npz"])
    assert names == ["a__x.npz.json", "b__x.npz.json"]


def test_settings_reach_the_workers(motions: Path, serial: Path, tmp_path: Path) -> None:
    from taskrec.recognition.settings import RecognitionSettings

    options = BatchOptions(settings=RecognitionSettings(floor=0.5))
    assert pickle.loads(pickle.dumps(options)) == options
    summary = run_batch(str(motions / "m0[0].npz"), tmp_path / "r", options, jobs=1)
    assert summary.rows[0]["task_names"] == "position:right_hand"  # the floor stops earlier
    default_row = next(r for r in read_summary(serial) if r["file"].endswith("m00.npz"))
    assert default_row["task_names"] != "position:right_hand"


def test_batch_command_passes_the_settings_flags(motions: Path, tmp_path: Path) -> None:
    spec = str(motions / "m0[01].npz")
    out = tmp_path / "results"
    assert main(["batch", spec, "--out", str(out), "--jobs", "2", "--significance", "1e12"]) == 1
    rows = read_summary(out)
    assert len(rows) == 2 and all(r["status"] == "failed" for r in rows)
    assert all("within the encoder noise" in r["error"] for r in rows)


def test_a_worker_shows_a_taskrec_warning_as_one_line_and_hides_numpy_warnings() -> None:
    # What a local worker runs first (batch.watch_parent), then one warning of each kind.
    code = (
        "import os, warnings\n"
        "import numpy as np\n"
        "from taskrec.apps.batch import watch_parent\n"
        "from taskrec.errors import TaskrecWarning\n"
        "watch_parent(os.getppid())\n"
        "warnings.warn(TaskrecWarning('the quaternion order was swapped'))\n"
        "np.log(np.zeros(1))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stderr.splitlines() == ["taskrec: warning: the quaternion order was swapped"]
