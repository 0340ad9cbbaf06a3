"""Human motion: hand movements in motion capture, their minimum-jerk analysis, and imitation by
a robot.

* :mod:`taskrec.human.paths`: hand paths in the body's frame, foot paths in the world;
* :mod:`taskrec.human.capture`, :mod:`taskrec.human.point_mapping`: the same from any point
  capture (C3D markers, BVH joints, CSV or npz points) and a mapping of its points to the body's
  parts (:func:`load_capture`, :func:`capture_paths`);
* :mod:`taskrec.human.movements`: the hand movements, cut from the hands' speed;
* :mod:`taskrec.human.fits`: the minimum-jerk fits of each movement and their bounds;
* :mod:`taskrec.human.model_choice`: the models of a movement compared by BIC;
* :mod:`taskrec.human.episodes`: recognition of one movement, or two simultaneous ones
  (:mod:`taskrec.human.point_episodes` for a point capture);
* :mod:`taskrec.human.analysis`: a whole clip (:func:`analyze_clip`) or capture
  (:func:`analyze_paths`);
* :mod:`taskrec.human.report`, :mod:`taskrec.human.figures`: ``taskrec human``'s JSON report
  and the paper's Fig. 8 and Fig. 9;
* :mod:`taskrec.human.mapping`, :mod:`taskrec.human.reference`,
  :mod:`taskrec.human.execution`, :mod:`taskrec.human.evaluation`,
  :mod:`taskrec.human.imitation`, :mod:`taskrec.human.imitation_plot`: ``taskrec imitate``, a
  robot executing the recognized hand tasks.

The names below are imported on first use; matplotlib only when a figure is drawn, pybullet only
when a clip or the humanoid is loaded.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from taskrec import _lazy

if TYPE_CHECKING:
    from taskrec.human.analysis import ClipAnalysis as ClipAnalysis
    from taskrec.human.analysis import analyze_clip as analyze_clip
    from taskrec.human.analysis import analyze_paths as analyze_paths
    from taskrec.human.capture import capture_paths as capture_paths
    from taskrec.human.capture import load_capture as load_capture
    from taskrec.human.episodes import HUMAN_CANDIDATES as HUMAN_CANDIDATES
    from taskrec.human.episodes import SUPPORT_TOLERANCE as SUPPORT_TOLERANCE
    from taskrec.human.episodes import Episode as Episode
    from taskrec.human.execution import ImitationSettings as ImitationSettings
    from taskrec.human.figures import plot_fig8 as plot_fig8
    from taskrec.human.figures import plot_fig9 as plot_fig9
    from taskrec.human.fits import MODEL_KEYS as MODEL_KEYS
    from taskrec.human.fits import REACH_R2 as REACH_R2
    from taskrec.human.fits import MovementFits as MovementFits
    from taskrec.human.imitation import format_imitation_summary as format_imitation_summary
    from taskrec.human.imitation import imitate as imitate
    from taskrec.human.imitation import imitate_capture as imitate_capture
    from taskrec.human.imitation import imitate_clip as imitate_clip
    from taskrec.human.imitation_plot import plot_imitation as plot_imitation
    from taskrec.human.imitation_result import ImitationResult as ImitationResult
    from taskrec.human.mapping import HandMapping as HandMapping
    from taskrec.human.mapping import hand_mapping as hand_mapping
    from taskrec.human.model_choice import ModelChoice as ModelChoice
    from taskrec.human.model_choice import choose_model as choose_model
    from taskrec.human.movements import Movement as Movement
    from taskrec.human.movements import MovementSettings as MovementSettings
    from taskrec.human.paths import HANDS as HANDS
    from taskrec.human.paths import REFERENCE_FRAME as REFERENCE_FRAME
    from taskrec.human.paths import BodyPaths as BodyPaths
    from taskrec.human.paths import body_paths as body_paths
    from taskrec.human.point_mapping import PointMapping as PointMapping
    from taskrec.human.point_mapping import load_point_mapping as load_point_mapping
    from taskrec.human.report import clip_report as clip_report
    from taskrec.human.report import format_human_report as format_human_report
    from taskrec.human.report import human_report as human_report
    from taskrec.human.report import load_analysis as load_analysis

#: Public name -> the module that defines it (imported on first use).
_EXPORTS: dict[str, str] = {
    "BodyPaths": "taskrec.human.paths",
    "HANDS": "taskrec.human.paths",
    "REFERENCE_FRAME": "taskrec.human.paths",
    "body_paths": "taskrec.human.paths",
    "capture_paths": "taskrec.human.capture",
    "load_capture": "taskrec.human.capture",
    "PointMapping": "taskrec.human.point_mapping",
    "load_point_mapping": "taskrec.human.point_mapping",
    "ModelChoice": "taskrec.human.model_choice",
    "choose_model": "taskrec.human.model_choice",
    "Movement": "taskrec.human.movements",
    "MovementSettings": "taskrec.human.movements",
    "MODEL_KEYS": "taskrec.human.fits",
    "REACH_R2": "taskrec.human.fits",
    "MovementFits": "taskrec.human.fits",
    "HUMAN_CANDIDATES": "taskrec.human.episodes",
    "SUPPORT_TOLERANCE": "taskrec.human.episodes",
    "Episode": "taskrec.human.episodes",
    "ClipAnalysis": "taskrec.human.analysis",
    "analyze_clip": "taskrec.human.analysis",
    "analyze_paths": "taskrec.human.analysis",
    "load_analysis": "taskrec.human.report",
    "clip_report": "taskrec.human.report",
    "human_report": "taskrec.human.report",
    "format_human_report": "taskrec.human.report",
    "plot_fig8": "taskrec.human.figures",
    "plot_fig9": "taskrec.human.figures",
    "HandMapping": "taskrec.human.mapping",
    "hand_mapping": "taskrec.human.mapping",
    "ImitationSettings": "taskrec.human.execution",
    "ImitationResult": "taskrec.human.imitation_result",
    "imitate": "taskrec.human.imitation",
    "imitate_clip": "taskrec.human.imitation",
    "imitate_capture": "taskrec.human.imitation",
    "format_imitation_summary": "taskrec.human.imitation",
    "plot_imitation": "taskrec.human.imitation_plot",
}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = _lazy.exports(__name__, _EXPORTS)
