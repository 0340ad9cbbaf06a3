"""Batch recognition: every motion file of a folder or glob, in parallel, resumable.

Layout of the results folder ``OUT``::

    OUT/<name>.json        one recognition result per input (``RecognitionResult.to_json``)
    OUT/summary.csv        one row per input file (see :data:`SUMMARY_COLUMNS`)
    OUT/summary.parquet    the same table

``<name>`` is the input's path relative to the inputs' common folder with ``/`` replaced by
``__`` (``walk/a.npz`` -> ``walk__a.npz.json``), so inputs of different folders or suffixes never
collide. Work is done by :mod:`joblib`: worker processes on the local machine by default
(``loky``), or the workers of a Dask cluster (``joblib.parallel_config(backend="dask")``). A
worker receives a file path and the options (no robot model); it loads the robot once per process
(:func:`worker_robot`) and returns the result as JSON text, which the calling process writes
atomically (:func:`taskrec.outputs.write_file`) as soon as it arrives. So a run that is killed
leaves only whole results, and a re-run skips the inputs whose result is there (resumable). A
file that fails (unreadable, another robot, a motion that does not move, ...) is reported in the
summary with its one-line error and does not stop the others; it is tried again on the next run.
"""

from __future__ import annotations

import csv
import glob
import io
import json
import os
import re
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from taskrec.errors import TaskrecError
from taskrec.outputs import write_file

#: Motion file suffixes a folder is searched for.
MOTION_SUFFIXES = (".npz", ".csv")
#: Columns of the summary table, in order.
SUMMARY_COLUMNS = (
    "file",
    "result",
    "status",
    "reused",
    "error",
    "robot",
    "samples",
    "duration_s",
    "tasks",
    "moving_tasks",
    "task_names",
    "contacts",
    "complete",
    "remaining",
    "seconds",
)
#: Name of the summary files in the results folder (``.csv`` and ``.parquet``).
SUMMARY_NAME = "summary"
#: Seconds to wait for a Dask scheduler to answer.
DASK_TIMEOUT = 10.0
_TMP = re.compile(r"^\..+\.[0-9a-f]{8}\.tmp$")


@dataclass(frozen=True)
class BatchOptions:
    """What every file is recognized with.

    Attributes:
        robot: Robot name or URDF path; None: the one each motion file names.
        contacts: Frames held fixed; None: detected among the feet; ``()``: none.
        candidates: Candidate file (YAML or JSON); None: the robot's default library.
    """

    robot: str | None = None
    contacts: tuple[str, ...] | None = None
    candidates: str | None = None


@dataclass
class BatchSummary:
    """The outcome of :func:`run_batch`.

    Attributes:
        rows: One row per input file (keys :data:`SUMMARY_COLUMNS`), in input order.
        csv_path: The summary CSV written.
        parquet_path: The summary Parquet file written.
        seconds: Wall-clock time of the run [s].
    """

    rows: list[dict[str, Any]]
    csv_path: Path
    parquet_path: Path
    seconds: float
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows of the files that failed."""
        return [row for row in self.rows if row["status"] == "failed"]

    def line(self) -> str:
        """A one-line summary: done, reused, failed, time."""
        c = self.counts
        return (
            f"batch: {len(self.rows)} file(s): {c.get('done', 0)} recognized, "
            f"{c.get('reused', 0)} already done, {c.get('failed', 0)} failed "
            f"in {self.seconds:.1f} s; summary {self.csv_path}"
        )


def find_inputs(spec: str | Path) -> list[Path]:
    """The motion files named by ``spec``: a folder (its ``*.npz`` and ``*.csv``, not recursive)
    or a glob pattern (``**`` recurses); sorted. Raises :class:`TaskrecError` when there is none."""
    text = str(spec)
    path = Path(text)
    if path.is_dir():
        files = [p for p in path.iterdir() if p.is_file() and p.suffix.lower() in MOTION_SUFFIXES]
        if not files:
            raise TaskrecError(f"no motion file (.npz, .csv) in folder {path}")
    elif glob.has_magic(text):
        files = [Path(p) for p in glob.glob(text, recursive=True) if Path(p).is_file()]
        if not files:
            raise TaskrecError(f"no file matches {text}")
    elif path.exists():
        raise TaskrecError(f"{path} is not a folder or a glob pattern")
    else:
        raise TaskrecError(f"no such folder: {path}")
    return sorted(files)


def result_names(inputs: Sequence[Path]) -> list[str]:
    """The result file name of each input (module doc), unique for distinct inputs."""
    resolved = [p.resolve() for p in inputs]
    root = Path(os.path.commonpath([p.parent for p in resolved])) if resolved else Path()
    return ["__".join(p.relative_to(root).parts) + ".json" for p in resolved]


@cache
def worker_robot(name: str) -> Any:
    """The robot ``name`` (registry name or URDF path), loaded once per process."""
    from taskrec.robots import load_robot

    return load_robot(name)


@cache
def _worker_candidates(path: str, robot_name: str) -> Any:
    from taskrec.recognition.candidates import load_candidates

    return load_candidates(path, worker_robot(robot_name))


def recognize_file(path: str, options: BatchOptions) -> dict[str, Any]:
    """Recognize one motion file (runs in a worker).

    Returns ``{"json": result JSON text or None, "error": one-line message or None, "row":
    summary fields}``; input errors are returned, not raised."""
    from taskrec.motion import load_motion
    from taskrec.recognition.pipeline import recognize

    started = time.perf_counter()
    try:
        robot = worker_robot(options.robot) if options.robot else None
        motion = load_motion(path, robot)
        robot = robot or worker_robot(motion.robot)
        candidates = (
            _worker_candidates(options.candidates, robot.name) if options.candidates else None
        )
        contacts = None if options.contacts is None else list(options.contacts)
        result = recognize(robot, motion, contacts, candidates)
    except TaskrecError as exc:
        return {"json": None, "error": str(exc), "row": {"seconds": _since(started)}}
    except OSError as exc:
        message = f"{exc.strerror or exc}: {exc.filename or path}"
        return {"json": None, "error": message, "row": {"seconds": _since(started)}}
    row = _result_fields(result.to_dict())
    row.update(samples=len(motion), duration_s=float(motion.duration), seconds=_since(started))
    return {"json": result.to_json(), "error": None, "row": row}


def _since(started: float) -> float:
    return time.perf_counter() - started


def _result_fields(content: dict[str, Any]) -> dict[str, Any]:
    """Summary fields read from a result's JSON content."""
    tasks = content.get("tasks", [])
    remaining = content.get("remaining_motion") or [None]
    info = content.get("info", {})
    return {
        "robot": content.get("robot"),
        "samples": info.get("samples"),
        "duration_s": _duration(info),
        "tasks": len(tasks),
        "moving_tasks": sum(1 for t in tasks if t.get("moving")),
        "task_names": ";".join(str(t.get("name")) for t in tasks),
        "contacts": ";".join(content.get("contacts", [])),
        "complete": bool(content.get("complete", True)),
        "remaining": remaining[-1],
        "seconds": info.get("seconds"),
    }


def _duration(info: dict[str, Any]) -> float | None:
    """Duration [s] of a uniformly sampled motion from a result's ``samples`` and ``dt``."""
    samples, dt = info.get("samples"), info.get("dt")
    if samples is None or dt is None:
        return None
    return float((int(samples) - 1) * float(dt))


def _row(file: Path, result: str, status: str, reused: bool, **fields: Any) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(SUMMARY_COLUMNS)
    row.update(file=str(file), result=result, status=status, reused=reused)
    row.update({k: v for k, v in fields.items() if k in row})
    return row


def _reuse(path: Path) -> dict[str, Any] | None:
    """Summary fields of an existing result file, or None when it is not a readable result."""
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(content, dict) or "tasks" not in content:
        return None
    return _result_fields(content)


def _clean_temporaries(out_dir: Path) -> None:
    """Remove the temporary files a killed run of ours left (``.NAME.xxxxxxxx.tmp``)."""
    for entry in out_dir.iterdir():
        if entry.is_file() and _TMP.match(entry.name):
            entry.unlink(missing_ok=True)


def run_batch(
    spec: str | Path,
    out_dir: str | Path,
    options: BatchOptions | None = None,
    jobs: int = 1,
    dask_address: str | None = None,
    overwrite: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> BatchSummary:
    """Recognize every motion file of ``spec`` into ``out_dir`` (module doc).

    Args:
        spec: A folder or a glob pattern (:func:`find_inputs`).
        out_dir: Results folder, created if missing (its parent must exist).
        options: Robot, contacts and candidates (:class:`BatchOptions`).
        jobs: Local worker processes (joblib's ``n_jobs``; -1: one per core). Ignored with Dask.
        dask_address: Scheduler address of a Dask cluster (``tcp://host:8786``); its workers must
            read the input files at the same paths.
        overwrite: Recognize again the files whose result is already there (and replace it).
        progress: Called as ``progress(done, total)`` after each file.

    Returns:
        The summary; its CSV and Parquet files are written (replaced) in ``out_dir``.
    """
    started = time.perf_counter()
    options = options or BatchOptions()
    inputs = find_inputs(spec)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise TaskrecError(f"{out} exists and is not a folder")
    if not out.parent.is_dir():
        raise TaskrecError(f"cannot create {out}: folder {out.parent} does not exist")
    if jobs == 0:
        raise TaskrecError("--jobs must be a positive number of workers, or -1 for all cores")
    summary_csv = (out / f"{SUMMARY_NAME}.csv").resolve()
    inputs = [p for p in inputs if p.resolve() != summary_csv]  # results inside the inputs
    if not inputs:
        raise TaskrecError(f"no motion file in {spec} besides the batch's own summary")
    if options.robot is not None:  # a bad robot or candidate file is the user's, not a file's
        robot = worker_robot(options.robot)
        if options.candidates is not None:
            _worker_candidates(options.candidates, robot.name)
    client = _dask_client(dask_address) if dask_address is not None else None
    try:
        out.mkdir(exist_ok=True)
        _clean_temporaries(out)
        rows, counts = _run(inputs, out, options, jobs, client, overwrite, progress)
    finally:
        if client is not None:
            client.close()
    csv_path, parquet_path = write_summary(rows, out)
    return BatchSummary(rows, csv_path, parquet_path, _since(started), counts)


def _run(
    inputs: list[Path],
    out: Path,
    options: BatchOptions,
    jobs: int,
    client: Any,
    overwrite: bool,
    progress: Callable[[int, int], None] | None,
) -> tuple[list[dict[str, Any]], dict[str, int]]:
    """Reuse what is done, recognize the rest, write each result as it arrives."""
    names = result_names(inputs)
    rows: list[dict[str, Any] | None] = [None] * len(inputs)
    todo: list[int] = []
    for i, (file, name) in enumerate(zip(inputs, names, strict=True)):
        reused = None if overwrite else (_reuse(out / name) if (out / name).exists() else None)
        if reused is not None:
            rows[i] = _row(file, name, "ok", True, **reused)
        else:
            todo.append(i)
    counts = {"reused": len(inputs) - len(todo), "done": 0, "failed": 0}
    done = counts["reused"]
    if progress is not None:
        progress(done, len(inputs))
    for i, outcome in _execute([str(inputs[i]) for i in todo], todo, options, jobs, client):
        file, name = inputs[i], names[i]
        if outcome["error"] is None:
            write_file(out / name, outcome["json"].encode("utf-8"), overwrite=True)
            rows[i] = _row(file, name, "ok", False, **outcome["row"])
            counts["done"] += 1
        else:
            rows[i] = _row(file, None, "failed", False, error=outcome["error"], **outcome["row"])
            counts["failed"] += 1
        done += 1
        if progress is not None:
            progress(done, len(inputs))
    return [row for row in rows if row is not None], counts


def _execute(
    paths: list[str],
    indices: list[int],
    options: BatchOptions,
    jobs: int,
    client: Any,
) -> Iterator[tuple[int, dict[str, Any]]]:
    """``(index, outcome)`` of each path as it completes: in this process for one job, else
    joblib's local processes, or the workers of a Dask ``client``'s cluster."""
    if not paths:
        return
    if client is None and jobs == 1:
        for i, path in zip(indices, paths, strict=True):
            yield i, recognize_file(path, options)
        return
    import joblib

    tasks = (
        joblib.delayed(_indexed)(i, path, options) for i, path in zip(indices, paths, strict=True)
    )
    if client is None:
        yield from joblib.Parallel(n_jobs=jobs, return_as="generator_unordered")(tasks)
        return
    with joblib.parallel_config(backend="dask", client=client):
        yield from joblib.Parallel(n_jobs=-1, return_as="generator_unordered")(tasks)


def _indexed(index: int, path: str, options: BatchOptions) -> tuple[int, dict[str, Any]]:
    return index, recognize_file(path, options)


def _dask_client(address: str) -> Any:
    try:
        from dask.distributed import Client
    except ImportError:
        raise TaskrecError("--dask needs dask.distributed: pip install 'taskrec[batch]'") from None
    try:
        return Client(address, timeout=DASK_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise TaskrecError(f"cannot reach the Dask scheduler at {address}: {exc}") from None


def write_summary(rows: list[dict[str, Any]], out_dir: Path) -> tuple[Path, Path]:
    """Write ``rows`` as ``summary.csv`` and ``summary.parquet`` in ``out_dir`` (atomically,
    replacing the previous run's)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(SUMMARY_COLUMNS), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row[k] is None else row[k] for k in SUMMARY_COLUMNS})
    csv_path = write_file(out_dir / f"{SUMMARY_NAME}.csv", buffer.getvalue().encode(), True)
    parquet_path = write_file(out_dir / f"{SUMMARY_NAME}.parquet", _parquet(rows), True)
    return csv_path, parquet_path


def _parquet(rows: list[dict[str, Any]]) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    types = {
        "reused": pa.bool_(),
        "complete": pa.bool_(),
        "samples": pa.int64(),
        "tasks": pa.int64(),
        "moving_tasks": pa.int64(),
        "duration_s": pa.float64(),
        "remaining": pa.float64(),
        "seconds": pa.float64(),
    }
    schema = pa.schema([(name, types.get(name, pa.string())) for name in SUMMARY_COLUMNS])
    columns = {name: [row[name] for row in rows] for name in SUMMARY_COLUMNS}
    table = pa.table(columns, schema=schema)
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()
