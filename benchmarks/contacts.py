"""Contact phases of the DeepMimic clips against pybullet's own contacts (issue target printed).

Each clip is replayed kinematically in pybullet (:mod:`taskrec.experiments.foot_contacts`:
a foot touches the ground when pybullet finds it within Bullet's contact-breaking threshold of
the plane), and taskrec detects its feet's contact phases from the motion alone
(:func:`taskrec.sequence.contact_phases.detect_contacts`, default tolerance). Prints, per clip
and over the split:

* the touch-downs and lift-offs of pybullet's contacts, and how many taskrec finds within
  ``--frames`` frames (target: at least 95 %), with the 95 % Wilson interval;
* the phases taskrec reports (contact or swing, between two others) shorter than 0.1 s that
  pybullet does not have (target: none);
* the median and largest event offset [frames] of the events found.

``--split dev`` (walk, dance_a, jump, kick) was looked at while the thresholds were chosen;
``--split test`` (run, dance_b, spinkick, spin) is only reported.

``python benchmarks/contacts.py [--split dev|test] [--frames 2]``
"""

from __future__ import annotations

import argparse
import itertools
import statistics

import numpy as np
from calibration import wilson

from taskrec.experiments.foot_contacts import DEV_CLIPS, TEST_CLIPS, pybullet_foot_contacts
from taskrec.mocap.deepmimic import load_clip
from taskrec.mocap.humanoid import load_humanoid
from taskrec.sequence.contact_phases import detect_contacts

SHORTEST = 0.1


def events(flags: np.ndarray) -> list[tuple[int, bool]]:
    """``(sample, touched)`` at every change of ``flags``: True for a touch-down."""
    return [(k, bool(flags[k])) for k in range(1, len(flags)) if flags[k] != flags[k - 1]]


def interior_runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` of each run of equal values that touches neither end."""
    edges = [0, *[k for k, _ in events(flags)], len(flags)]
    return [(a, b - 1) for a, b in itertools.pairwise(edges[1:-1])]


def score_clip(name: str, frames: int) -> tuple[int, int, int, list[int]]:
    """Events of pybullet's contacts, those found within ``frames``, short spurious phases,
    and the offsets of the found events, for one clip."""
    motion = load_clip(name)
    truth = pybullet_foot_contacts(motion)
    found = detect_contacts(load_humanoid(), motion).in_contact
    total, hits, spurious, offsets = 0, 0, 0, []
    for foot in range(truth.shape[1]):
        detected = events(found[:, foot])
        for k, touched in events(truth[:, foot]):
            total += 1
            near = [abs(k - j) for j, kind in detected if kind == touched and abs(k - j) <= frames]
            if near:
                hits += 1
                offsets.append(min(near))
        true_runs = set(interior_runs(truth[:, foot]))
        for a, b in interior_runs(found[:, foot]):
            if (b - a + 1) * motion.dt < SHORTEST - 0.01 * motion.dt and (a, b) not in true_runs:
                spurious += 1
    return total, hits, spurious, offsets


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=("dev", "test"), default="dev")
    parser.add_argument("--frames", type=int, default=2, help="largest event offset [frames]")
    args = parser.parse_args()
    clips = DEV_CLIPS if args.split == "dev" else TEST_CLIPS
    print(f"contact phases vs pybullet, {args.split} split, events within {args.frames} frames")
    print(f"{'clip':<24} {'events':>6} {'found':>6} {'short spurious':>15}")
    totals, all_offsets = np.zeros(3, dtype=int), []
    for name in clips:
        total, hits, spurious, offsets = score_clip(name, args.frames)
        totals += (total, hits, spurious)
        all_offsets += offsets
        print(f"{name:<24} {total:>6} {hits:>6} {spurious:>15}")
    total, hits, spurious = (int(v) for v in totals)
    low, high = wilson(hits, total)
    share = hits / total if total else float("nan")
    verdict = "PASS" if share >= 0.95 else "FAIL"
    print(
        f"events found: {hits}/{total} = {share:.3f} [95% CI {low:.3f}, {high:.3f}] "
        f"(target >= 0.95: {verdict})"
    )
    print(
        f"spurious phases shorter than {SHORTEST:g} s: {spurious} "
        f"(target 0: {'PASS' if spurious == 0 else 'FAIL'})"
    )
    if all_offsets:
        print(
            f"offset of the events found [frames]: median {statistics.median(all_offsets):g}, "
            f"largest {max(all_offsets)}"
        )


if __name__ == "__main__":
    main()
