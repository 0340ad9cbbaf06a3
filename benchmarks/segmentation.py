"""Segmentation accuracy on random scheduled motions of Talos (issue targets printed).

Draws ``--count`` scheduled motions (:mod:`taskrec.experiments.scheduled_scenarios`: both feet
fixed, torso upright and CoM held, hands and gaze driven by 2–4 events 0.6–1.0 s apart), segments
each at σ ∈ {0, 1e-4, 1e-3} rad of joint encoder noise, and prints:

* switches: found within tolerance (±50 ms noise-free, ±100 ms with noise), spurious ones (a
  switch matching no true one) as a share of the switches reported, median timing error;
* stacks: precision and recall of each true segment's moving tasks against the segment that
  overlaps it most (tasks whose motion is ambiguous, 0.1–1 mm, count neither way);
* seconds per motion;
* the streaming recognizer (:class:`taskrec.sequence.stream.Recognizer`, ``--no-stream`` skips it)
  against batch segmentation on the same motions: the share of batch segments the stream ends with
  the same boundaries (±20 ms) and the same moving tasks, how long after each true switch the
  stream first reports a moving task of the new segment, and its cost per sample;
* the boxing corpus (:mod:`taskrec.experiments.boxing`): a transition model (HMM over recognized
  stacks) trained on 20 generated sequences labels 10 held-out ones, at σ = 0 and 1e-3
  (``--no-boxing`` skips it).

``python benchmarks/segmentation.py [--count 30] [--jobs 2] [--seed 0] [--failures]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import taskrec
from taskrec.control.simulate import EncoderNoise, add_encoder_noise
from taskrec.experiments.scheduled_scenarios import ScheduledScenario, random_scheduled, task_key
from taskrec.sequence.segmentation import segment
from taskrec.sequence.segments import SegmentationResult
from taskrec.sequence.stream import Recognizer

SIGMAS = (0.0, 1e-4, 1e-3)
TOLERANCE = {0.0: 0.05, 1e-4: 0.1, 1e-3: 0.1}


@dataclass
class Trial:
    """One motion at one noise level."""

    index: int
    sigma: float
    true_switches: list[float]
    found_switches: list[float]
    timing_errors: list[float]
    missed: int
    spurious: int
    tp: int
    fp: int
    fn: int
    seconds: float
    mismatches: list[str] = field(default_factory=list)
    stream: dict[str, Any] = field(default_factory=dict)


def recognized_key(task: Any) -> str:
    """The key of a recognized task, as :func:`taskrec.experiments.scheduled_scenarios.task_key`."""
    return task_key({"kind": task.kind, "frames": task.frames, "dims": task.dims})


def match_switches(
    true: Sequence[float], found: Sequence[float], tolerance: float
) -> tuple[list[float], int, int]:
    """Greedy nearest matching: timing errors of matched pairs, missed, spurious."""
    unused = list(found)
    errors = []
    for t in true:
        if not unused:
            break
        nearest = min(unused, key=lambda f: abs(f - t))
        if abs(nearest - t) <= tolerance:
            errors.append(nearest - t)
            unused.remove(nearest)
    return errors, len(true) - len(errors), len(unused)


def evaluate(
    drawn: ScheduledScenario, result: SegmentationResult, index: int, sigma: float, seconds: float
) -> Trial:
    """Compare a segmentation with the truth."""
    found = result.switch_times
    errors, missed, spurious = match_switches(drawn.switches, found, TOLERANCE[sigma])
    tp = fp = fn = 0
    mismatches = []
    for truth in drawn.segments:
        overlap = [
            max(0.0, min(truth.end, s.end) - max(truth.start, s.start)) for s in result.segments
        ]
        seg = result.segments[int(np.argmax(overlap))]
        found_keys = {recognized_key(t) for t in seg.result.moving}
        true_keys = set(truth.moving)
        ignored = set(truth.ambiguous)
        tp += len(true_keys & found_keys)
        fn += len(true_keys - found_keys)
        extra = found_keys - true_keys - ignored
        fp += len(extra)
        if true_keys - found_keys or extra:
            mismatches.append(
                f"[{truth.start:.2f},{truth.end:.2f}] true {sorted(true_keys)} found "
                f"{sorted(found_keys)}"
            )
    return Trial(
        index,
        sigma,
        list(drawn.switches),
        found,
        errors,
        missed,
        spurious,
        tp,
        fp,
        fn,
        seconds,
        mismatches,
    )


def compare_stream(
    robot: taskrec.Robot,
    motion: taskrec.Motion,
    drawn: ScheduledScenario,
    batch: SegmentationResult,
) -> dict[str, Any]:
    """The streaming recognizer on ``motion`` against the batch segmentation ``batch``."""
    recognizer = Recognizer(robot, contacts=["left_foot", "right_foot"])
    events = []
    started = time.perf_counter()
    for t, q in zip(motion.t, motion.q, strict=True):
        events += recognizer.push(t, q)
    events += recognizer.flush()
    seconds = time.perf_counter() - started
    agree = 0
    for seg in batch.segments:
        names = {t.name for t in seg.result.moving}
        for other in recognizer.segments:
            close = abs(other.start - seg.start) <= 0.02 and abs(other.end - seg.end) <= 0.02
            if close and {t.name for t in other.result.moving} == names:
                agree += 1
                break
    delays = []
    for truth in drawn.segments[1:]:
        moving = set(truth.moving)
        reports = [
            e.time - truth.start
            for e in events
            if e.kind in ("started", "refined")
            and e.task.moving
            and recognized_key(e.task) in moving
            and truth.start - 0.05 <= e.segment_start <= truth.start + 0.05
        ]
        delays.append(min(reports) if reports else np.inf)
    return {
        "agree": agree,
        "segments": len(batch.segments),
        "delays": delays,
        "ms_per_sample": 1e3 * seconds / len(motion),
    }


def run_one(task: tuple[int, int, bool]) -> list[Trial]:
    """Draw motion ``index`` of series ``seed`` and segment it at every noise level (and
    stream it when ``streaming``)."""
    index, seed, streaming = task
    robot = taskrec.load_robot("talos")
    drawn = random_scheduled(robot, np.random.default_rng([seed, index]))
    trials = []
    for level, sigma in enumerate(SIGMAS):
        motion = drawn.motion
        if sigma > 0:
            noise = EncoderNoise(joints=sigma, free_flyer=0.0, seed=1000 * index + level)
            motion = add_encoder_noise(robot, motion, noise)
        started = time.perf_counter()
        result = segment(robot, motion, contacts=["left_foot", "right_foot"])
        seconds = time.perf_counter() - started
        trial = evaluate(drawn, result, index, sigma, seconds)
        if streaming:
            trial.stream = compare_stream(robot, motion, drawn, result)
        trials.append(trial)
    return trials


def summarize(trials: Sequence[Trial]) -> dict[str, float]:
    """Aggregate figures of one noise level."""
    true_count = sum(len(t.true_switches) for t in trials)
    found_count = sum(len(t.found_switches) for t in trials)
    errors = [abs(e) for t in trials for e in t.timing_errors]
    tp, fp, fn = (sum(getattr(t, k) for t in trials) for k in ("tp", "fp", "fn"))
    return {
        "found": 1.0 - sum(t.missed for t in trials) / max(true_count, 1),
        "spurious": sum(t.spurious for t in trials) / max(found_count, 1),
        "spurious_count": sum(t.spurious for t in trials),
        "timing_ms": 1e3 * float(np.median(errors)) if errors else float("nan"),
        "timing_max_ms": 1e3 * max(errors) if errors else float("nan"),
        "precision": tp / max(tp + fp, 1),
        "recall": tp / max(tp + fn, 1),
        "seconds": float(np.mean([t.seconds for t in trials])),
        "switches": true_count,
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=30, help="scheduled motions (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument("--failures", action="store_true", help="print each mismatch")
    parser.add_argument("--no-boxing", action="store_true", help="skip the boxing corpus")
    parser.add_argument("--no-stream", action="store_true", help="skip the streaming comparison")
    parser.add_argument("--boxing-train", type=int, default=20)
    parser.add_argument("--boxing-test", type=int, default=10)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    tasks = [(i, args.seed, not args.no_stream) for i in range(args.count)]
    if args.jobs <= 1:
        runs = [run_one(t) for t in tasks]
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            runs = list(pool.map(run_one, tasks))
    print(f"Segmentation of {args.count} random scheduled motions (Talos, both feet fixed)\n")
    print(
        f"{'σ [rad]':>8} {'switches':>8} {'found':>7} {'spurious':>9} {'timing med/max [ms]':>20} "
        f"{'precision':>9} {'recall':>7} {'s/motion':>9}"
    )
    summaries = {}
    for level, sigma in enumerate(SIGMAS):
        s = summarize([r[level] for r in runs])
        summaries[sigma] = s
        print(
            f"{sigma:>8g} {s['switches']:>8d} {s['found']:>7.3f} {s['spurious']:>9.3f} "
            f"{s['timing_ms']:>10.1f} / {s['timing_max_ms']:<7.1f} {s['precision']:>9.3f} "
            f"{s['recall']:>7.3f} {s['seconds']:>9.2f}"
        )
    if not args.no_stream:
        print(
            f"\nStreaming against batch: {'σ [rad]':>8} {'same segments':>14} "
            f"{'report delay med/max [s]':>25} {'≤ 0.3 s':>8} {'ms/sample':>10}"
        )
        for level, sigma in enumerate(SIGMAS):
            streams = [r[level].stream for r in runs]
            agree = sum(x["agree"] for x in streams) / max(sum(x["segments"] for x in streams), 1)
            delays = np.array([d for x in streams for d in x["delays"]])
            cost = float(np.mean([x["ms_per_sample"] for x in streams]))
            print(
                f"{'':>25}{sigma:>8g} {agree:>14.3f} {np.median(delays):>12.3f} / "
                f"{np.max(delays):<10.3f} {np.mean(delays <= 0.3):>8.3f} {cost:>10.3f}"
            )
    boxing = {}
    if not args.no_boxing:
        from taskrec.experiments.boxing import boxing_accuracy

        print(f"\nBoxing corpus: train {args.boxing_train}, held out {args.boxing_test} sequences")
        print(f"{'σ [rad]':>8} {'labels (HMM)':>13} {'labels (alone)':>15} {'segments/phases':>16}")
        for sigma in (0.0, 1e-3):
            out = boxing_accuracy(args.boxing_train, args.boxing_test, sigma, args.seed)
            boxing[sigma] = out["accuracy"]
            print(
                f"{sigma:>8g} {out['accuracy']:>13.3f} {out['accuracy_no_transitions']:>15.3f} "
                f"{out['segments']:>8d}/{out['phases']:<7d}"
            )
    zero, noisy = summaries[0.0], summaries[1e-3]
    targets = [
        ("σ=0: every switch within ±50 ms", zero["found"] >= 1.0),
        ("σ=0: no spurious switch", zero["spurious_count"] == 0),
        ("σ=0: segment stacks precision ≥ 0.95", zero["precision"] >= 0.95),
        ("σ=0: segment stacks recall ≥ 0.95", zero["recall"] >= 0.95),
        ("σ=1e-3: switches within ±100 ms", noisy["found"] >= 1.0),
        ("σ=1e-3: ≤ 5 % spurious switches", noisy["spurious"] <= 0.05),
    ]
    targets += [
        (f"boxing σ={sigma:g}: held-out labels ≥ 95 % correct", accuracy >= 0.95)
        for sigma, accuracy in boxing.items()
    ]
    print("\nTargets:")
    for name, met in targets:
        print(f"  {'PASS' if met else 'FAIL'}  {name}")
    if args.failures:
        print("\nMismatches:")
        for run in runs:
            for trial in run:
                for line in trial.mismatches:
                    print(f"  #{trial.index} σ={trial.sigma:g} {line}")
                if trial.missed or trial.spurious:
                    print(
                        f"  #{trial.index} σ={trial.sigma:g} switches true "
                        f"{trial.true_switches} found {[round(f, 3) for f in trial.found_switches]}"
                    )
    print(f"\nTotal: {time.perf_counter() - started:.1f} s wall clock with {args.jobs} worker(s).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
