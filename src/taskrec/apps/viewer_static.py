"""The static 3-D replay page: one self-contained HTML file (meshcat's ``static_html``) that plays
a motion offline (:mod:`taskrec.apps.viewer`).

The page is built without any server: meshcat's ``Visualizer`` normally sends its scene to a
server process (a web server on every interface, port 7000, and a ZeroMQ socket) that keeps the
scene tree and renders the page on request. Here the visualizer is given an :class:`OfflineWindow`
instead, which hands each command to that server's own scene-tree code in this process; no
socket is opened and no process is started, so nothing is left running however taskrec ends.
"""

from __future__ import annotations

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
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.robot import Robot


def _frames(motion: Motion, fps: float) -> np.ndarray:
    """Sample indices of ``motion`` at about ``fps`` frames per second."""
    step = max(1, round(1.0 / (fps * motion.dt))) if len(motion) > 1 else 1
    return np.arange(0, len(motion), step)


class _Reply:
    """Stands for the server's ZeroMQ reply socket: keeps the last reply sent."""

    def __init__(self) -> None:
        self.data = b""

    def send(self, data: bytes) -> None:
        """Keep ``data``, the reply to the last request."""
        self.data = data


class OfflineWindow:
    """A meshcat ``ViewerWindow`` with no server (module doc): the scene tree lives in this
    process, in an instance of meshcat's ``ZMQWebSocketBridge`` made without its sockets, whose
    message handler records each command and renders the page exactly as the server would."""

    def __init__(self) -> None:
        zmqserver = require_extra("meshcat.servers.zmqserver")
        tree = require_extra("meshcat.servers.tree")
        self._umsgpack = require_extra("umsgpack")
        bridge = object.__new__(zmqserver.ZMQWebSocketBridge)  # no __init__: binds nothing
        bridge.tree = tree.SceneTree()
        bridge.websocket_pool = set()  # no browser is ever connected
        bridge.zmq_socket = _Reply()
        self._bridge = bridge
        self.web_url = None

    def _ask(self, frames: list[bytes]) -> bytes:
        """The bridge's reply to the request ``frames`` (a ZeroMQ multipart message)."""
        self._bridge.zmq_socket.data = b""
        self._bridge.handle_zmq(frames)
        return bytes(self._bridge.zmq_socket.data)

    def send(self, command: Any) -> None:
        """Record one meshcat command (``set_object``, ``set_transform``, ...) in the scene."""
        data = command.lower()
        frames = [data["type"].encode(), data["path"].encode(), self._umsgpack.packb(data)]
        reply = self._ask(frames)
        if reply != b"ok":
            raise TaskrecError(f"meshcat refused a {data['type']} command: {reply.decode()}")

    def get_scene(self) -> str:
        """The self-contained page of the scene recorded so far (HTML text)."""
        return self._ask([b"get_scene"]).decode("utf-8")


def static_html(
    robot: Robot,
    motion: Motion,
    compare: Motion | None = None,
    markers: list[Marker] | tuple[Marker, ...] = (),
    fps: float = STATIC_FPS,
) -> str:
    """The self-contained replay page (module doc) as HTML text: the motion at about ``fps``
    frames per second, looping. No server runs and no socket is opened while it is built."""
    meshcat = require_extra("meshcat")
    visualize = require_extra("pinocchio.visualize")
    motion = motion.check_robot(robot)
    compare = compare.check_robot(robot) if compare is not None else None
    geometry = visual_model(robot)
    vis = meshcat.Visualizer(window=OfflineWindow())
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
    _draw_markers(vis, markers)
    animation = require_extra("meshcat.animation")
    anim = animation.Animation(default_framerate=fps)
    for frame_index, k in enumerate(_frames(motion, fps)):
        with anim.at_frame(vis, frame_index) as frame:
            for viz, shown in robots:
                viz.viewer = frame  # the pose updates go into the animation frame
                viz.display(shown.q[min(int(k), len(shown) - 1)])
    for viz, _ in robots:
        viz.viewer = vis
    vis.set_animation(anim, play=True, repetitions=0)
    return str(vis.static_html())


def _draw_markers(vis: Any, markers: list[Marker] | tuple[Marker, ...]) -> None:
    """A sphere at each marker: red for a moving task's target, grey for a hold."""
    geom = require_extra("meshcat.geometry")
    for marker in markers:
        color = HOLD_COLOR if marker.hold else TARGET_COLOR
        rgb = int(color[0] * 255) << 16 | int(color[1] * 255) << 8 | int(color[2] * 255)
        node = vis["targets"][marker.name.replace("/", "_")]
        node.set_object(geom.Sphere(MARKER_RADIUS), geom.MeshLambertMaterial(color=rgb))
        node.set_transform(pin.SE3(np.eye(3), np.asarray(marker.position)).homogeneous)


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
