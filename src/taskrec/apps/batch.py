"""Batch recognition: every motion file of a folder or glob, in parallel, resumable.

Layout of the results folder ``OUT``::

    OUT/<name>.json        one recognition result per input (``RecognitionResult.to_json``)
    OUT/summary.csv        one row per input file (:mod:`taskrec.apps.batch_summary`)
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

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from taskrec.apps.batch_files import clean_temporaries, find_inputs, result_names, reuse_result
from taskrec.apps.batch_summary import (
    SUMMARY_NAME,
    BatchSummary,
    result_fields,
    summary_row,
    write_summary,
)
from taskrec.errors import TaskrecError
from taskrec.outputs import write_file

if TYPE_CHECKING:
    from taskrec.recognition.settings import RecognitionSettings

__all__ = [
    "BatchOptions",
    "recognize_file",
    "run_batch",
    "worker_robot",
]

#: Seconds to wait for a Dask scheduler to answer.
DASK_TIMEOUT = 10.0


@dataclass(frozen=True)
class BatchOptions:
    """What every file is recognized with.

    Attributes:
        robot: Robot name or URDF path; None: the one each motion file names.
        contacts: Frames held fixed; None: detected among the feet; ``()``: none.
        candidates: Candidate file (YAML or JSON); None: the robot's default library.
        settings: Recognition settings; None: the defaults
            (:class:`~taskrec.recognition.settings.RecognitionSettings`).
    """

    robot: str | None = None
    contacts: tuple[str, ...] | None = None
    candidates: str | None = None
    settings: RecognitionSettings | None = None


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
    from taskrec.importers.load import load_motion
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
        result = recognize(robot, motion, contacts, candidates, settings=options.settings)
    except TaskrecError as exc:
        return {"json": None, "error": str(exc), "row": {"seconds": _since(started)}}
    except OSError as exc:
        message = f"{exc.strerror or exc}: {exc.filename or path}"
        return {"json": None, "error": message, "row": {"seconds": _since(started)}}
    row = result_fields(result.to_dict())
    row.update(samples=len(motion), duration_s=float(motion.duration), seconds=_since(started))
    return {"json": result.to_json(), "error": None, "row": row}


def _since(started: float) -> float:
    return time.perf_counter() - started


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
        options: Robot, contacts, candidates and settings (:class:`BatchOptions`).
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
        clean_temporaries(out)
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
        reused = (
            None if overwrite else (reuse_result(out / name) if (out / name).exists() else None)
        )
        if reused is not None:
            rows[i] = summary_row(file, name, "ok", True, **reused)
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
            rows[i] = summary_row(file, name, "ok", False, **outcome["row"])
            counts["done"] += 1
        else:
            rows[i] = summary_row(
                file, None, "failed", False, error=outcome["error"], **outcome["row"]
            )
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
