"""Figures (matplotlib, written to PNG without a display)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from taskrec.outputs import figure_png, write_file

#: Unit of each task kind's error, for axis labels.
ERROR_UNITS = {
    "position": "m",
    "orientation": "rad",
    "pose": "m | rad",
    "com": "m",
    "relative_position": "m",
    "gaze": "image plane (tan of angle)",
    "posture": "rad",
}
_AXES = {
    "position": "xyz",
    "com": "xyz",
    "relative_position": "xyz",
    "orientation": ["rx", "ry", "rz"],
    "pose": ["x", "y", "z", "rx", "ry", "rz"],
    "gaze": ["u = y/x", "v = z/x"],
}


def plot_task_errors(
    t: np.ndarray,
    errors: Mapping[str, np.ndarray],
    kinds: Mapping[str, str],
    path: str | Path,
    title: str = "Task errors",
) -> Path:
    """Plot each task's error components against time, one panel per task.

    Args:
        t: Sample times [s], shape ``(T,)``.
        errors: Task name -> error, shape ``(T, dim)``.
        kinds: Task name -> task kind (selects the unit and component labels).
        path: Output PNG path.
        title: Figure title.
    """
    names = list(errors)
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.2 * len(names) + 0.8), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names, strict=True):
        err = np.asarray(errors[name])
        kind = kinds.get(name, "")
        labels = list(_AXES.get(kind, [f"e{k}" for k in range(err.shape[1])]))
        for k in range(err.shape[1]):
            ax.plot(t, err[:, k], label=labels[k] if k < len(labels) else f"e{k}")
        ax.set_title(f"{name}  ({kind})", fontsize=10, loc="left")
        ax.set_ylabel(f"error [{ERROR_UNITS.get(kind, '-')}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=min(err.shape[1], 6))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return write_file(Path(path), figure_png(fig, 110), overwrite=True)  # the caller checked it
