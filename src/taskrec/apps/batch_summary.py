"""The summary of a batch run: one row per input file, written as ``summary.csv`` and
``summary.parquet`` in the results folder (:mod:`taskrec.apps.batch`)."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from taskrec.outputs import write_file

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
    "verdict",
    "unexplained",
    "warnings",
    "remaining",
    "seconds",
)
#: Name of the summary files in the results folder (``.csv`` and ``.parquet``).
SUMMARY_NAME = "summary"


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


def result_fields(content: dict[str, Any]) -> dict[str, Any]:
    """Summary fields read from a result's JSON content."""
    tasks = content.get("tasks", [])
    remaining = content.get("remaining_motion") or [None]
    info = content.get("info", {})
    verdict = content.get("verdict") or {}
    return {
        "robot": content.get("robot"),
        "samples": info.get("samples"),
        "duration_s": _duration(info),
        "tasks": len(tasks),
        "moving_tasks": sum(1 for t in tasks if t.get("moving")),
        "task_names": ";".join(str(t.get("name")) for t in tasks),
        "contacts": ";".join(content.get("contacts", [])),
        "complete": bool(content.get("complete", True)),
        "verdict": verdict.get("state"),
        "unexplained": verdict.get("unexplained"),
        "warnings": len(content.get("warnings") or []),
        "remaining": remaining[-1],
        "seconds": info.get("seconds"),
    }


def _duration(info: dict[str, Any]) -> float | None:
    """Duration [s] of a uniformly sampled motion from a result's ``samples`` and ``dt``."""
    samples, dt = info.get("samples"), info.get("dt")
    if samples is None or dt is None:
        return None
    return float((int(samples) - 1) * float(dt))


def summary_row(
    file: Path, result: str | None, status: str, reused: bool, **fields: Any
) -> dict[str, Any]:
    """A summary row (keys :data:`SUMMARY_COLUMNS`): the input ``file``, its ``result`` file name
    (None when it failed), ``status`` (``ok`` or ``failed``), whether it was ``reused``, and the
    ``fields`` among the columns (others are left out); missing columns are None."""
    row: dict[str, Any] = dict.fromkeys(SUMMARY_COLUMNS)
    row.update(file=str(file), result=result, status=status, reused=reused)
    row.update({k: v for k, v in fields.items() if k in row})
    return row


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
        "unexplained": pa.float64(),
        "warnings": pa.int64(),
        "seconds": pa.float64(),
    }
    schema = pa.schema([(name, types.get(name, pa.string())) for name in SUMMARY_COLUMNS])
    columns = {name: [row[name] for row in rows] for name in SUMMARY_COLUMNS}
    table = pa.table(columns, schema=schema)
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()
