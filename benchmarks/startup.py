"""Start-up time of the command line and of ``import taskrec`` (issue targets printed).

Run: ``python benchmarks/startup.py [--runs N]``. Each figure is the median wall time of ``N``
fresh interpreter processes (after one warm-up, so the files are in the page cache), measured in
this one run, with BLAS pinned to one thread:

* ``import pinocchio``: the floor any command that computes kinematics pays;
* ``import taskrec``: the package face, which imports its names on first use (target <= 1.0 s);
* ``taskrec --help``: the command line's parser alone (target <= 0.6 s);
* ``import taskrec.recognition.pipeline``: what a ``recognize`` call loads before it starts.

Then the ten slowest imports of ``taskrec --help`` from ``python -X importtime``, so that a
regression names its module.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

TARGETS = {"import taskrec": 1.0, "taskrec --help": 0.6}


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[name] = "1"
    return env


def _commands() -> dict[str, list[str]]:
    python = sys.executable
    return {
        "import pinocchio": [python, "-c", "import pinocchio"],
        "import taskrec": [python, "-c", "import taskrec"],
        "taskrec --help": [python, "-m", "taskrec", "--help"],
        "import taskrec.recognition.pipeline": [
            python,
            "-c",
            "import taskrec.recognition.pipeline",
        ],
    }


def wall_time(command: list[str], runs: int) -> float:
    """Median wall time [s] of ``runs`` runs of ``command`` after one warm-up."""
    env = _environment()
    subprocess.run(command, env=env, check=True, capture_output=True)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def slowest_imports(command: list[str], count: int = 10) -> list[tuple[float, str]]:
    """The ``count`` largest cumulative import times [s] of ``command`` (``-X importtime``)."""
    traced = [command[0], "-X", "importtime", *command[1:]]
    out = subprocess.run(traced, env=_environment(), capture_output=True, text=True, check=True)
    rows = []
    for line in out.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cumulative, name = (part.strip() for part in line[len("import time:") :].split("|"))
        rows.append((int(cumulative) * 1e-6, name))
    return sorted(rows, reverse=True)[:count]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="processes per command (default 7)")
    args = parser.parse_args()
    measured = {name: wall_time(cmd, args.runs) for name, cmd in _commands().items()}
    floor = measured["import pinocchio"]
    print(f"{'command':<38} {'median [s]':>10} {'/ pinocchio':>12} {'target':>8}")
    for name, seconds in measured.items():
        target = TARGETS.get(name)
        verdict = "" if target is None else ("PASS" if seconds <= target else "FAIL")
        target_text = "" if target is None else f"<= {target:.1f}"
        print(f"{name:<38} {seconds:>10.3f} {seconds / floor:>12.2f} {target_text:>8} {verdict}")
    print("\nslowest imports of 'taskrec --help' (cumulative, s):")
    for seconds, module in slowest_imports(_commands()["taskrec --help"]):
        print(f"  {seconds:8.4f}  {module}")


if __name__ == "__main__":
    main()
