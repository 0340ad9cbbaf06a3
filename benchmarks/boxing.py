"""Labelling held-out boxing sequences with the transition model over recognized stacks.

Run: ``python benchmarks/boxing.py`` (``--train N``, ``--test M``, ``--sigma S [S ...]``,
``--seed K``, ``--punches P``, ``--dt DT``, ``--quick`` for a 4 + 2 smoke run,
``--save-model PATH`` to write the last trained model as JSON, ``--failures`` to list
mislabelled segments, ``--outlier W`` for the weight of the broad emission component, 0 for one
Gaussian per state). Per encoder noise σ [rad], N + M sequences of P punches are drawn
(:func:`taskrec.experiments.boxing.boxing_corpus`), simulated, segmented
(:func:`taskrec.sequence.segmentation.segment`), each segment described from its recognized
stack, the model trained on the first N (:class:`taskrec.sequence.transitions.TransitionModel`)
and the last M labelled (:func:`taskrec.experiments.boxing.boxing_accuracy`). Printed per σ,
with transitions (Viterbi) and without (each segment alone):

* **labels**: share of held-out segments whose label (jab, cross, hook, uppercut, guard) is that
  of the true phase they overlap most;
* **states**: the same for stack instances (a return to the guard must also name the punch it
  returns from);
* **time**: share of the held-out time labelled right (this also charges the segmentation's
  switch delays and misses);
* segments found / true phases, and the wall time.

Target (issue 5): labels of held-out sequences >= 95 % correct. The default run (20 + 10
sequences of 4 punches, σ = 0 and 1e-3 rad, dt = 10 ms) takes about 3 minutes on one core.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from taskrec.experiments.boxing import BoxingSettings, boxing_accuracy
from taskrec.outputs import write_file
from taskrec.sequence.transitions import DEFAULT_OUTLIER

TARGET = 0.95


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", type=int, default=20, help="training sequences")
    parser.add_argument("--test", type=int, default=10, help="held-out sequences")
    parser.add_argument("--sigma", type=float, nargs="+", default=[0.0, 1e-3], help="rad")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--punches", type=int, default=4, help="punches per sequence")
    parser.add_argument("--dt", type=float, default=0.01, help="control period [s]")
    parser.add_argument("--quick", action="store_true", help="4 + 2 sequences of 3 punches")
    parser.add_argument("--save-model", type=Path, help="write the last model as JSON")
    parser.add_argument(
        "--outlier", type=float, default=DEFAULT_OUTLIER, help="broad emission weight (0: none)"
    )
    parser.add_argument("--failures", action="store_true", help="print each mislabelled segment")
    args = parser.parse_args()
    if args.quick:
        args.train, args.test, args.punches = 4, 2, 3
    settings = BoxingSettings(punches=args.punches, dt=args.dt)
    print(
        f"boxing corpus: {args.train} training + {args.test} held-out sequences of "
        f"{args.punches} punches, dt = {args.dt:g} s, seed {args.seed}, outlier weight "
        f"{args.outlier:g}"
    )
    header = f"{'sigma':>8} | {'labels':>15} | {'states':>15} | {'time':>15} | {'seg/phases':>10}"
    print(header + f" | {'s':>6}")
    print(f"{'[rad]':>8} | {'HMM   alone':>15} | {'HMM   alone':>15} | {'HMM   alone':>15} |")
    results = []
    for sigma in args.sigma:
        r = boxing_accuracy(args.train, args.test, sigma, args.seed, settings, args.outlier)
        results.append(r)
        print(
            f"{sigma:8.0e} | {r['accuracy']:6.1%}  {r['accuracy_no_transitions']:6.1%} | "
            f"{r['state_accuracy']:6.1%}  {r['state_accuracy_no_transitions']:6.1%} | "
            f"{r['time_accuracy']:6.1%}  {r['time_accuracy_no_transitions']:6.1%} | "
            f"{r['segments']:>4}/{r['phases']:<5} | {r['seconds']:6.1f}"
        )
        if r["unseen_states"]:
            print(f"         ({r['unseen_states']} held-out segments in states never trained on)")
        if args.failures:
            for m in r["mistakes"]:
                print(
                    f"         sequence {m['sequence']} {m['start']:.2f}-{m['end']:.2f} s: "
                    f"{m['state']} labelled {m['hmm']} (HMM), {m['alone']} (alone); "
                    f"moving tasks {', '.join(m['tasks']) or 'none'}"
                )
    print()
    for r in results:
        verdict = "PASS" if r["accuracy"] >= TARGET else "FAIL"
        print(
            f"{verdict}  sigma = {r['sigma']:.0e}: held-out labels {r['accuracy']:.1%} "
            f">= {TARGET:.0%}"
        )
    if args.save_model is not None:
        text = json.dumps(results[-1]["model"], indent=2).encode("utf-8")
        write_file(args.save_model, text, overwrite=True)
        print(f"model written to {args.save_model}")


if __name__ == "__main__":
    main()
