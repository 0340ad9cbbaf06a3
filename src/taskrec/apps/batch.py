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
file in ``OUT`` under a result's name that is not a result (broken JSON, another shape) is moved
aside to ``<name>.bad`` with a warning and its input recognized again. A file that fails
(unreadable, another robot, a motion that does not move, ...) is reported in the summary with its
one-line error and does not stop the others; it is tried again on the next run.

What every file shares (the robot, ``contacts``, the candidate file) is checked once before any
file is recognized: with the robot asked for, else the one the first readable input names. Local
workers are at most one per core (:func:`worker_count`) and at most one per file; each exits
when the process that started it is gone (:func:`watch_parent`), even after a ``kill -9``.
"""

from __future__ import annotations

import os
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from taskrec.apps.batch_files import (
    clean_temporaries,
    find_inputs,
    move_aside,
    result_names,
    reuse_result,
)
from taskrec.apps.batch_summary import (
    SUMMARY_NAME,
    BatchSummary,
    result_fields,
    summary_row,
    write_summary,
)
from taskrec.errors import TaskrecError, TaskrecWarning
from taskrec.outputs import write_file

if TYPE_CHECKING:
    from taskrec.recognition.settings import RecognitionSettings

__all__ = [
    "BatchOptions",
    "recognize_file",
    "run_batch",
    "watch_parent",
    "worker_count",
    "worker_robot",
]

#: Seconds to wait for a Dask scheduler to answer.
DASK_TIMEOUT = 10.0
#: Seconds between a worker's checks that the process that started it is still there.
PARENT_CHECK_PERIOD = 0.5
#: Inputs tried, in order, for the robot the shared options are checked with (no ``robot``).
SHARED_CHECK_TRIES = 5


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
def _worker_candidates(path: str, robot_spec: str) -> Any:
    """The candidate file ``path`` checked against the robot ``robot_spec`` (a registry name or
    URDF path), loaded once per process."""
    from taskrec.recognition.candidates import load_candidates

    return load_candidates(path, worker_robot(robot_spec))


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
        robot_spec = options.robot or motion.robot
        robot = robot or worker_robot(robot_spec)
        candidates = (
            _worker_candidates(options.candidates, robot_spec) if options.candidates else None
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
    force_jobs: bool = False,
) -> BatchSummary:
    """Recognize every motion file of ``spec`` into ``out_dir`` (module doc).

    Args:
        spec: A folder or a glob pattern (:func:`find_inputs`).
        out_dir: Results folder, created if missing (its parent must exist).
        options: Robot, contacts, candidates and settings (:class:`BatchOptions`), checked once
            before any file is recognized.
        jobs: Local worker processes (-1: one per core), at most one per core unless
            ``force_jobs`` (:func:`worker_count`). Ignored with Dask.
        dask_address: Scheduler address of a Dask cluster (``tcp://host:8786``); its workers must
            read the input files at the same paths.
        overwrite: Recognize again the files whose result is already there (and replace it).
        progress: Called as ``progress(done, total)`` after each file.
        force_jobs: Start ``jobs`` workers even when that is more than the cores.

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
    cores = worker_count(jobs, force_jobs or dask_address is not None)  # Dask: not ours
    summary_csv = (out / f"{SUMMARY_NAME}.csv").resolve()
    inputs = [p for p in inputs if p.resolve() != summary_csv]  # results inside the inputs
    if not inputs:
        raise TaskrecError(f"no motion file in {spec} besides the batch's own summary")
    check_shared_options(inputs, options)
    client = _dask_client(dask_address) if dask_address is not None else None
    try:
        out.mkdir(exist_ok=True)
        clean_temporaries(out)
        rows, counts = _run(inputs, out, options, cores, client, overwrite, progress)
    finally:
        if client is not None:
            client.close()
    csv_path, parquet_path = write_summary(rows, out)
    return BatchSummary(rows, csv_path, parquet_path, _since(started), counts)


def worker_count(jobs: int, force: bool = False) -> int:
    """The local worker processes for ``--jobs jobs``: -1 is one per core (``os.cpu_count()``);
    more than the cores is lowered to the cores with a :class:`TaskrecWarning` saying so, unless
    ``force``. Raises :class:`TaskrecError` for 0 or below -1."""
    if jobs == 0 or jobs < -1:
        raise TaskrecError("--jobs must be a positive number of workers, or -1 for all cores")
    cores = os.cpu_count() or 1
    if jobs == -1:
        return cores
    if jobs > cores and not force:
        warnings.warn(
            TaskrecWarning(
                f"--jobs {jobs} lowered to {cores}, the number of cores "
                f"(--force-jobs to start {jobs} workers)"
            ),
            stacklevel=3,
        )
        return cores
    return jobs


def check_shared_options(inputs: list[Path], options: BatchOptions) -> None:
    """Refuse bad shared options once, before any file is recognized: the robot, the
    ``contacts`` (frames of that robot, each once) and the candidate file, checked with
    ``options.robot`` or else the robot the first readable input names (among the first
    :data:`SHARED_CHECK_TRIES`; none readable: each file fails with its own reason)."""
    spec = options.robot or _first_robot(inputs[:SHARED_CHECK_TRIES])
    if spec is None:
        return
    robot = worker_robot(spec)
    if options.contacts is not None:
        try:
            for name in options.contacts:
                robot.frame_name(name)
        except TaskrecError as exc:
            raise TaskrecError(f"contacts: {exc}") from None
        if len(set(options.contacts)) != len(options.contacts):
            raise TaskrecError(f"contacts: a frame is listed twice: {list(options.contacts)}")
    if options.candidates is not None:
        _worker_candidates(options.candidates, spec)


def _first_robot(paths: list[Path]) -> str | None:
    """The robot named by the first of ``paths`` that reads as a motion, or None."""
    from taskrec.importers.load import load_motion

    for path in paths:
        try:
            return str(load_motion(path).robot)
        except (TaskrecError, OSError):
            continue
    return None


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
        reused = None if overwrite else _previous_result(out / name)
        if reused is not None:
            rows[i] = summary_row(file, name, "ok", True, **reused)
        else:
            todo.append(i)
    counts = {"reused": len(inputs) - len(todo), "done": 0, "failed": 0}
    done = counts["reused"]
    if progress is not None:
        progress(done, len(inputs))
    jobs = max(1, min(jobs, len(todo)))  # no idle worker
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


def _previous_result(path: Path) -> dict[str, Any] | None:
    """Summary fields of the result a previous run left at ``path``; None when there is none,
    or when what is there is not a result: then it is moved aside with a warning."""
    if not (path.exists() or path.is_symlink()):
        return None
    fields = reuse_result(path)
    if fields is None:
        aside = move_aside(path)
        warnings.warn(
            TaskrecWarning(f"{path} is not a recognition result: moved to {aside.name}, redone"),
            stacklevel=2,
        )
    return fields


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
        with _watched_local_workers(joblib):
            yield from joblib.Parallel(n_jobs=jobs, return_as="generator_unordered")(tasks)
        return
    with joblib.parallel_config(backend="dask", client=client):
        yield from joblib.Parallel(n_jobs=-1, return_as="generator_unordered")(tasks)


def _indexed(index: int, path: str, options: BatchOptions) -> tuple[int, dict[str, Any]]:
    return index, recognize_file(path, options)


def _watched_local_workers(joblib: Any) -> Any:
    """joblib's configuration for local worker processes that watch their parent
    (:func:`watch_parent`) when the active backend is loky (the default); another backend
    chosen by the caller (``joblib.parallel_config(backend=...)``) is left as it is."""
    import contextlib

    from joblib.parallel import get_active_backend

    backend, _ = get_active_backend()
    if type(backend).__name__ != "LokyBackend":
        return contextlib.nullcontext()
    kwargs = dict(getattr(backend, "backend_kwargs", {}))  # the caller's own loky options
    kwargs.update(initializer=watch_parent, initargs=(os.getpid(),))
    return joblib.parallel_config(backend="loky", **kwargs)


def watch_parent(parent: int) -> None:
    """Initializer of a local worker process: a daemon thread ends this process (exit code 1)
    as soon as its parent is no longer ``parent`` (the batch's process died, even of SIGKILL,
    and the worker was handed to another), checking every :data:`PARENT_CHECK_PERIOD` s.
    Warnings are shown as on the command line (:mod:`taskrec.apps.warning_lines`): NumPy's
    floating-point warnings not at all, each ``TaskrecWarning`` as one ``taskrec: warning:``
    line."""
    from taskrec.apps.warning_lines import install_warning_lines

    install_warning_lines()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_PERIOD)
        os._exit(1)

    threading.Thread(target=watch, name="taskrec-watch-parent", daemon=True).start()


def _dask_client(address: str) -> Any:
    try:
        from dask.distributed import Client
    except ImportError:
        raise TaskrecError("--dask needs dask.distributed: pip install 'taskrec[batch]'") from None
    try:
        return Client(address, timeout=DASK_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise TaskrecError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
