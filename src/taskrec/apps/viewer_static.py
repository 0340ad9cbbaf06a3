"""The static 3-D replay page: one self-contained HTML file (meshcat's ``static_html``) that plays
a motion offline (:mod:`taskrec.apps.viewer`)."""

from __future__ import annotations

import contextlib
import io
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.apps.viewer_scene import (
    COMPARE_COLOR,
    HOLD_COLOR,
    MARKER_RADIUS,
    STATIC_FPS,
    TARGET_COLOR,
    Marker,
    Rgba,
    require_extra,
    visual_model,
)
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.robot import Robot


def _frames(motion: Motion, fps: float) -> np.ndarray:
    """Sample indices of ``motion`` at about ``fps`` frames per second."""
    step = max(1, round(1.0 / (fps * motion.dt))) if len(motion) > 1 else 1
    return np.arange(0, len(motion), step)


def static_html(
    robot: Robot,
    motion: Motion,
    compare: Motion | None = None,
    markers: list[Marker] | tuple[Marker, ...] = (),
    fps: float = STATIC_FPS,
) -> str:
    """The self-contained replay page (module doc) as HTML text: the motion at about ``fps``
    frames per second, looping. A meshcat server runs on ``127.0.0.1`` while it is built."""
    meshcat = require_extra("meshcat")
    geom = require_extra("meshcat.geometry")
    animation = require_extra("meshcat.animation")
    visualize = require_extra("pinocchio.visualize")
    motion = motion.check_robot(robot)
    compare = compare.check_robot(robot) if compare is not None else None
    geometry = visual_model(robot)
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its server's address
        vis = meshcat.Visualizer()
    try:
        pairs: list[tuple[str, Motion, Rgba | None]] = [("observed", motion, None)]
        if compare is not None:
            pairs.append(("replayed", compare, COMPARE_COLOR))
        robots = []
        for name, shown, shade in pairs:
            viz = visualize.MeshcatVisualizer(robot.model, pin.GeometryModel(), geometry.copy())
            viz.initViewer(viewer=vis, loadModel=False)
            viz.loadViewerModel(rootNodeName=name, visual_color=shade)
            viz.display(shown.q[0])
            robots.append((viz, shown))
        for marker in markers:
            color = HOLD_COLOR if marker.hold else TARGET_COLOR
            rgb = int(color[0] * 255) << 16 | int(color[1] * 255) << 8 | int(color[2] * 255)
            node = vis["targets"][marker.name.replace("/", "_")]
            node.set_object(geom.Sphere(MARKER_RADIUS), geom.MeshLambertMaterial(color=rgb))
            node.set_transform(pin.SE3(np.eye(3), np.asarray(marker.position)).homogeneous)
        anim = animation.Animation(default_framerate=fps)
        for frame_index, k in enumerate(_frames(motion, fps)):
            with anim.at_frame(vis, frame_index) as frame:
                for viz, shown in robots:
                    viz.viewer = frame  # the pose updates go into the animation frame
                    viz.display(shown.q[min(int(k), len(shown) - 1)])
        for viz, _ in robots:
            viz.viewer = vis
        vis.set_animation(anim, play=True, repetitions=0)
        return vis.static_html()
    finally:
        _close_meshcat(vis)


def _close_meshcat(vis: Any) -> None:
    """Stop the meshcat server process that ``meshcat.Visualizer()`` started."""
    window = vis.window
    process = getattr(window, "server_proc", None)
    window.zmq_socket.close(linger=0)
    if process is not None and process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def export_static_html(
    robot: Robot,
    motion: Motion,
    path: str | Path,
    compare: Motion | None = None,
    markers: list[Marker] | tuple[Marker, ...] = (),
    overwrite: bool = False,
    fps: float = STATIC_FPS,
) -> Path:
    """Write :func:`static_html`'s page to ``path`` atomically (refused if it exists unless
    ``overwrite``); returns the path."""
    page = static_html(robot, motion, compare, markers, fps)
    return write_file(Path(path), page.encode("utf-8"), overwrite)
