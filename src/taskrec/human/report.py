"""The per-clip report of :func:`human_report`: fig. 8, fig. 9 and a JSON file of the movements,
their fits, the models' BIC contest and the episodes' tasks, and the report as lines for the
terminal. The clip is a DeepMimic clip (name or file) or a point capture (``.c3d``, ``.bvh``,
``.csv``, ``.npz``: :func:`load_analysis`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from taskrec.errors import TaskrecError
from taskrec.human.analysis import ClipAnalysis, analyze_clip, analyze_paths
from taskrec.human.figures import plot_fig8, plot_fig9
from taskrec.human.fits import MODEL_KEYS, MODEL_LABELS, REACH_R2, reach_timing, why_below
from taskrec.human.model_choice import CONTEST_LABELS, CRITERION
from taskrec.human.point_mapping import PointMapping
from taskrec.mocap.point_files import POINT_FORMATS, point_format
from taskrec.models.base import Fit
from taskrec.outputs import write_file

#: Short names of the contest's models, for the terminal.
_SHORT = {
    "exponential": "exp",
    "pd": "PD",
    "flash_hogan": "FH",
    "jerk_stages_direction": "line",
    "jerk_stages": "stages",
}

#: Parameters of a four-stage jerk fit (eq. 10) kept in the report, per axis or along the line.
_STAGE_PARAMS = ("t0", "t1", "t2", "t3", "K1", "K2", "K3")


def _fit_report(fit: Fit, t: np.ndarray) -> dict[str, Any]:
    """R², RMS [m], timing [s] and, for the four-stage models, the stages (``t0`` from the
    fitted window's first sample [s], ``t1..t3`` [s], ``K1..K3`` [m/s³])."""
    report: dict[str, Any] = {
        "r2": float(fit.r2),
        "rms_m": float(fit.residual_rms),
        **reach_timing(fit, t),
    }
    if fit.model == "jerk_stages":
        report["stages"] = {key: _jsonable(getattr(fit.params, key)) for key in _STAGE_PARAMS}
    return report


def _segment_report(analysis: ClipAnalysis, index: int) -> dict[str, Any]:
    """One movement (segment ``index``) as a JSON-ready dict."""
    seg, fits = analysis.segments[index], analysis.fits[index]
    t = analysis.paths.t
    window_t = t[fits.window]
    return {
        "index": index,
        "hand": seg.hand,
        "start": seg.start,
        "stop": seg.stop,
        "t_start": float(t[seg.start]),
        "t_stop": float(t[seg.stop]),
        "peak_speed": seg.peak_speed,
        "peak_time": float(t[seg.peak]),
        "rest_speed": seg.rest_speed,
        "truncated": seg.truncated,
        "fitted_samples": [fits.window.start, fits.window.stop - 1],
        "episode": analysis.episode_of[index],
        "reaching": analysis.is_reaching(index),
        "fits": {key: _fit_report(fits.fits[key], window_t) for key in MODEL_KEYS},
        "straight_line_r2_bound": fits.line_bound,
        "monotone_r2_bound": fits.monotone_bound,
        "model_choice": fits.choice.to_dict(),
        "below_reach_r2": {
            key: why for key in MODEL_KEYS if (why := why_below(fits, key)) is not None
        },
    }


def _episode_report(analysis: ClipAnalysis, index: int) -> dict[str, Any]:
    """One episode as a JSON-ready dict (its recognized tasks in selection order)."""
    episode = analysis.episodes[index]
    t = analysis.paths.t
    result = episode.result
    return {
        "index": index,
        "start": episode.start,
        "stop": episode.stop,
        "t_start": float(t[episode.start]),
        "t_stop": float(t[episode.stop]),
        "recognized_samples": [episode.window.start, episode.window.stop - 1],
        "segments": episode.segments,
        "task": episode.task,
        "recognized": [
            {
                "name": task.name,
                "selected": task.selected,
                "explained": task.explained,
                "r2": None if task.score is None else 1.0 - task.score,
                "moving": task.moving,
            }
            for task in episode.selection()
        ],
        "remaining_motion": None if result is None else result.remaining_motion[-1],
        "complete": False if result is None else result.complete,
        "error": episode.error,
        "foot_motion_m": episode.foot_motion,
        "support": episode.support,
        "recognition_s": 0.0 if result is None else float(result.info.get("seconds", 0.0)),
    }


def clip_report(analysis: ClipAnalysis) -> dict[str, Any]:
    """The per-clip report: segmentation, movements with their fits, episodes with their tasks."""
    reaching = analysis.reaching_segments()
    tasks = [e.task for e in analysis.episodes if e.task is not None]
    return {
        "clip": analysis.clip,
        "samples": analysis.samples,
        "dt": analysis.dt,
        "duration": analysis.duration,
        "frame": analysis.paths.frame,
        "mapping": {role: list(points) for role, points in analysis.paths.mapping.items()},
        "filled_samples": dict(analysis.paths.filled),
        "reach_r2": REACH_R2,
        "models": MODEL_LABELS,
        "model_criterion": CRITERION,
        "contest_models": CONTEST_LABELS,
        "chosen_models": [fits.choice.chosen for fits in analysis.fits],
        "segmentation": analysis.segmentation.to_dict(),
        "segments": [_segment_report(analysis, k) for k in range(len(analysis.segments))],
        "episodes": [_episode_report(analysis, e) for e in range(len(analysis.episodes))],
        "tasks": list(dict.fromkeys(tasks)),
        "reaching_segments": reaching,
        "reaching_r2_min": {
            key: min((analysis.fits[k].fits[key].r2 for k in reaching), default=None)
            for key in MODEL_KEYS
        },
        "runtime_s": analysis.seconds,
    }


def clip_name(clip: str) -> str:
    """A clip's name for file names: the file stem of a path, else the name given."""
    text = str(clip)
    return Path(text).stem if ("/" in text or "\\" in text or Path(text).suffix) else text


def _report_files(clip: str, out_dir: Path) -> dict[str, Path]:
    """The files :func:`human_report` writes for a clip."""
    name = clip_name(clip)
    return {
        "fig8": out_dir / f"{name}_fig8_jerk_profile.png",
        "fig9": out_dir / f"{name}_fig9_wrist_fits.png",
        "json": out_dir / f"{name}_report.json",
    }


def _check_new_files(files: dict[str, Path]) -> None:
    """Refuse to write over any of ``files`` (one-line :class:`TaskrecError`)."""
    for path in files.values():
        if path.exists():
            raise TaskrecError(f"{path} exists; choose another folder or remove it")


def refuse_mapping(clip: str, mapping: object) -> None:
    """Refuse a point mapping given with a DeepMimic clip (one-line :class:`TaskrecError`)."""
    if mapping is not None:
        raise TaskrecError(
            f"{clip}: a mapping is for point captures ({', '.join(POINT_FORMATS)}), "
            "not DeepMimic clips"
        )


def load_analysis(clip: str, mapping: PointMapping | str | Path | None = None) -> ClipAnalysis:
    """The analysis of a clip: a point capture (by its extension, ``.c3d``, ``.bvh``, ``.csv``,
    ``.npz``; ``mapping`` says which points are which, :func:`taskrec.human.capture.
    load_capture`) or a DeepMimic clip (name, ``.txt`` or ``.json``; no mapping)."""
    if point_format(clip) is not None:
        from taskrec.human.capture import load_capture

        return analyze_paths(load_capture(clip, mapping), clip_name(clip))
    refuse_mapping(clip, mapping)
    from taskrec.mocap.deepmimic import load_clip
    from taskrec.mocap.humanoid import load_humanoid

    motion = load_clip(clip)
    robot = load_humanoid()
    return analyze_clip(robot, motion, clip_name(clip))


def human_report(
    clip: str, out_dir: Path, mapping: PointMapping | str | Path | None = None
) -> dict[str, Any]:
    """Analyze a clip (:func:`load_analysis`: a DeepMimic clip, or a point capture with its
    ``mapping``) and write fig. 8, fig. 9 and the JSON report into ``out_dir`` (created when
    missing); return the report. Existing files are never overwritten (:class:`TaskrecError`)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise TaskrecError(f"{out_dir} is not a folder")
    files = _report_files(clip, out_dir)
    _check_new_files(files)
    analysis = load_analysis(clip, mapping)
    report = clip_report(analysis)
    out_dir.mkdir(parents=True, exist_ok=True)
    _check_new_files(files)
    plot_fig8(analysis, files["fig8"])
    plot_fig9(analysis, files["fig9"])
    report["files"] = {key: str(path) for key, path in files.items()}
    write_file(files["json"], json.dumps(_jsonable(report), indent=2).encode("utf-8"))
    return report


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into plain numbers and lists."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def format_human_report(report: dict[str, Any]) -> list[str]:
    """The report as lines for the terminal: one per movement and one per episode."""
    lines = [
        f"{report['clip']}: {report['samples']} samples, {report['duration']:.2f} s; "
        f"{len(report['segments'])} hand movement(s), {len(report['episodes'])} episode(s)"
    ]
    lines.append(
        f"{'#':>2} {'hand':<11} {'time [s]':<12} {'peak m/s':>8} {'R² stages':>9} "
        f"{'R² line':>8} {'R² FH':>7} {'BIC pick':>8}  role"
    )
    for seg in report["segments"]:
        fits = seg["fits"]
        role = "task" if seg["reaching"] else "not the task"
        chosen = _SHORT.get(seg["model_choice"]["chosen"], seg["model_choice"]["chosen"])
        lines.append(
            f"{seg['index']:>2} {seg['hand']:<11} {seg['t_start']:.2f}-{seg['t_stop']:.2f}"
            f"{'':<3} {seg['peak_speed']:>8.2f} {fits['jerk_stages']['r2']:>9.3f} "
            f"{fits['jerk_stages_direction']['r2']:>8.3f} {fits['flash_hogan']['r2']:>7.3f} "
            f"{chosen:>8}  {role}{' (truncated)' if seg['truncated'] else ''}"
        )
    for ep in report["episodes"]:
        names = ", ".join(task["name"] for task in ep["recognized"])
        support = ", ".join(ep["support"]) or "none"
        found = f"task {ep['task']}; selected {names}" if ep["error"] is None else ep["error"]
        lines.append(
            f"episode {ep['index']} ({ep['t_start']:.2f}-{ep['t_stop']:.2f} s): {found}; "
            f"support {support}"
        )
    return lines
