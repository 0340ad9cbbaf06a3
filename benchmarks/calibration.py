"""Calibration of the recognized tasks' confidence (:mod:`taskrec.recognition.confidence`).

``benchmarks/recognition.py --records FILE`` writes one JSON line per recognized task: its
evidence numbers, its confidence and whether it is true. This script reads such files and

* prints the calibration: for p = 0.5, 0.8 and 0.95, how many tasks were reported with
  confidence at least p, and the share of them that are true (95 % Wilson interval), which
  should be about p or more; then the same per evidence class;
* with ``--fit`` (dev records only), fits the weights of the confidence's logistic function
  by maximum likelihood and prints them, for ``taskrec.recognition.confidence.WEIGHTS``.

``python benchmarks/calibration.py records_dev_*.jsonl [--fit]``
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.recognition.confidence import WEIGHTS, confidence, decades, numbers

#: Confidence levels whose calibration is printed.
LEVELS = (0.5, 0.8, 0.95)
#: z of a two-sided 95 % interval.
Z95 = 1.959963984540054
#: The intercepts, then the slopes, in the order of the fitted vector.
CLASSES = ("model", "law", "none", "hold")
SLOPES = ("fit", "signal", "support")


def read_records(paths: Sequence[str]) -> list[dict[str, Any]]:
    """The records of every file (one JSON object per line)."""
    records = []
    for path in paths:
        for line in Path(path).read_text(encoding="utf-8").splitlines():
            if line.strip():
                records.append(json.loads(line))
    return records


def wilson(successes: int, trials: int) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion."""
    if trials == 0:
        return float("nan"), float("nan")
    p = successes / trials
    centre = p + Z95**2 / (2 * trials)
    half = Z95 * math.sqrt(p * (1 - p) / trials + Z95**2 / (4 * trials**2))
    scale = 1 + Z95**2 / trials
    return (centre - half) / scale, (centre + half) / scale


def calibration_lines(records: Sequence[dict[str, Any]], key: str = "confidence") -> list[str]:
    """One line per level of :data:`LEVELS`: tasks at or above it, the share true, its
    interval, and whether the share reaches the level within 0.05."""
    lines = []
    for level in LEVELS:
        above = [r for r in records if r[key] is not None and r[key] >= level]
        true = sum(bool(r["true"]) for r in above)
        share = true / len(above) if above else float("nan")
        low, high = wilson(true, len(above))
        verdict = "PASS" if above and share >= level - 0.05 else "FAIL"
        lines.append(
            f"  confidence ≥ {level:.2f}: {true:5d} true of {len(above):5d} = {share:.3f} "
            f"[{low:.3f}, {high:.3f}]  {verdict}"
        )
    return lines


def markdown_table(records: Sequence[dict[str, Any]]) -> str:
    """The README table: per level, the tasks reported at or above it and the share true."""
    lines = ["| confidence ≥ | tasks | share true [95 % CI] |", "|---|---|---|"]
    for level in LEVELS:
        above = [r for r in records if r["confidence"] is not None and r["confidence"] >= level]
        true = sum(bool(r["true"]) for r in above)
        low, high = wilson(true, len(above))
        share = true / len(above) if above else float("nan")
        lines.append(f"| {level:.2f} | {len(above)} | {share:.3f} [{low:.3f}, {high:.3f}] |")
    return "\n".join(lines) + "\n"


def features(record: dict[str, Any]) -> np.ndarray:
    """The logistic function's inputs of a record: the class indicators, then the decades of
    ``fit``, ``signal`` and ``support``."""
    evidence = numbers(
        record["evidence"], record["score"], record["noise_score"] or 0.0, record["support"]
    )
    indicators = [float(evidence.evidence == c) for c in CLASSES]
    slopes = [decades(evidence.fit), decades(evidence.signal), decades(evidence.support)]
    return np.array(indicators + slopes)


def fit_weights(records: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Maximum-likelihood weights of the logistic confidence (a small ridge keeps classes that
    the records never show at 0)."""
    from scipy.optimize import minimize

    x = np.array([features(r) for r in records])
    y = np.array([float(r["true"]) for r in records])

    def loss(w: np.ndarray) -> tuple[float, np.ndarray]:
        z = x @ w
        p = 1.0 / (1.0 + np.exp(-z))
        value = np.sum(np.logaddexp(0.0, z) - y * z) + 1e-3 * w @ w
        return float(value), x.T @ (p - y) + 2e-3 * w

    start = np.array([WEIGHTS[name] for name in (*CLASSES, *SLOPES)])
    solved = minimize(loss, start, jac=True, method="L-BFGS-B")
    return {name: float(w) for name, w in zip((*CLASSES, *SLOPES), solved.x, strict=True)}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("records", nargs="+", help="JSON-lines files of recognition.py")
    parser.add_argument("--fit", action="store_true", help="fit the weights (dev records only)")
    parser.add_argument("--markdown", help="write the README table of the calibration here")
    args = parser.parse_args(argv)
    records = read_records(args.records)
    splits = {r.get("split") for r in records}
    print(f"{len(records)} recognized tasks from {len(args.records)} file(s), splits {splits}")
    print("Calibration of the reported confidence (share true among tasks at or above p):")
    print("\n".join(calibration_lines(records)))
    if args.markdown:
        Path(args.markdown).write_text(markdown_table(records), encoding="utf-8")
    for evidence in (*CLASSES,):
        chosen = [r for r in records if r["evidence"] == evidence]
        true = sum(bool(r["true"]) for r in chosen)
        print(f"  evidence {evidence:<5}: {true} true of {len(chosen)}")
    if args.fit:
        if splits != {"dev"}:
            raise SystemExit("fit the weights on dev records only")
        weights = fit_weights(records)
        print("Fitted weights:", json.dumps({k: round(v, 3) for k, v in weights.items()}))
        for r in records:
            r["refit"] = confidence(
                numbers(r["evidence"], r["score"], r["noise_score"] or 0.0, r["support"]),
                weights,
            )
        print("Calibration with them (on the same dev records):")
        print("\n".join(calibration_lines(records, "refit")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
