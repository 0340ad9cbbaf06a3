"""3-D replay of motions in the browser: a live viser viewer, and a static page for sharing.

* :class:`LiveViewer` serves the robot moving along a motion with `viser` (Pinocchio's
  ``ViserVisualizer`` on a ``viser.ViserServer`` that we create, bound to ``127.0.0.1`` unless
  another host is asked for), with play/pause, a time slider, a speed slider, an optional second
  robot (a replay, drawn translucent blue) and markers at the recognized targets.
* :func:`export_static_html` writes one self-contained HTML page (meshcat's ``static_html``: the
  meshes, the animation and the three.js viewer inlined) that plays the motion offline. It is
  built in this process: no meshcat server is started and no port is opened.

The meshes are the robot's URDF visuals (example-robot-data ships them). Both viewers are in the
optional extra ``viewer`` (``pip install 'taskrec[viewer]'``); without it the functions here raise
a one-line :class:`~taskrec.errors.TaskrecError` saying so.
"""

from __future__ import annotations

from taskrec.apps.viewer_live import LiveViewer, check_port
from taskrec.apps.viewer_scene import (
    COMPARE_COLOR,
    HOLD_COLOR,
    MARKER_RADIUS,
    STATIC_FPS,
    TARGET_COLOR,
    Marker,
    target_markers,
    visual_model,
)
from taskrec.apps.viewer_static import export_static_html, static_html

__all__ = [
    "COMPARE_COLOR",
    "HOLD_COLOR",
    "MARKER_RADIUS",
    "STATIC_FPS",
    "TARGET_COLOR",
    "LiveViewer",
    "Marker",
    "check_port",
    "export_static_html",
    "static_html",
    "target_markers",
    "visual_model",
]
