"""Exponential fitting: variable projection against full least squares, on noisy decays.

Run: ``python benchmarks/fitting.py``. For 200 random decays (rate in [0.5, 10] 1/s, 3-D,
amplitudes up to 0.5 m, 4 s at 200 Hz) per noise level, prints each method's median time,
median relative rate error, 95th-percentile rate error, and the first guess's median error.
"""

from __future__ import annotations

import time

import numpy as np

from taskrec.models import ExponentialModel

DT, DURATION, TRIALS = 0.005, 4.0, 200


def main() -> None:
    rng = np.random.default_rng(0)
    t = np.arange(round(DURATION / DT) + 1) * DT
    models = {m: ExponentialModel(m) for m in ("varpro", "least_squares")}
    print(
        f"{'sigma':>8} {'method':<14} {'time [ms]':>10} {'rate err med':>13} "
        f"{'rate err p95':>13} {'guess err med':>14} {'evals med':>10}"
    )
    for sigma in (0.0, 1e-4, 1e-3, 1e-2):
        cases = []
        for _ in range(TRIALS):
            rate = rng.uniform(0.5, 10.0)
            amplitude = rng.uniform(-0.5, 0.5, 3)
            y = np.exp(-rate * t)[:, None] * amplitude + rng.uniform(-1, 1, 3)
            cases.append((rate, y + sigma * rng.standard_normal(y.shape)))
        for name, model in models.items():
            times, errors, guesses, evals = [], [], [], []
            for rate, y in cases:
                started = time.perf_counter()
                fit = model.fit(t, y)
                times.append(time.perf_counter() - started)
                errors.append(abs(fit.params.rate / rate - 1))
                guesses.append(abs(fit.params.first_guess / rate - 1))
                evals.append(fit.evaluations)
            print(
                f"{sigma:>8g} {name:<14} {np.median(times) * 1e3:>10.2f} "
                f"{np.median(errors):>13.2e} {np.percentile(errors, 95):>13.2e} "
                f"{np.median(guesses):>14.2e} {np.median(evals):>10.0f}"
            )


if __name__ == "__main__":
    main()
