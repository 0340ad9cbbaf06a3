"""3-D replay of motions in the browser: a live viser viewer, and a static page for sharing.

* :class:`LiveViewer` serves the robot moving along a motion with `viser` (Pinocchio's
  ``ViserVisualizer`` on a ``viser.ViserServer`` that we create, bound to ``127.0.0.1`` unless
  another host is asked for), with play/pause, a time slider, a speed slider, an optional second
  robot (a replay, drawn translucent blue) and markers at the recognized targets.
* :func:`export_static_html` writes one self-contained HTML page (meshcat's ``static_html``: the
  meshes, the animation and the three.js viewer inlined) that plays the motion offline.

The meshes are the robot's URDF visuals (example-robot-data ships them). Both viewers are in the
optional extra ``viewer`` (``pip install 'taskrec[viewer]'``); without it the functions here raise
a one-line :class:`~taskrec.errors.TaskrecError` saying so.
"""

from __future__ import annotations

import contextlib
import io
import socket
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.outputs import write_file
from taskrec.recognition.result import RecognitionResult
from taskrec.robot import Robot
from taskrec.robots import robots_directory

#: Colour (RGBA in [0, 1]) of the compared (replayed) robot.
COMPARE_COLOR = (0.25, 0.55, 1.0, 0.45)
#: Marker colours (RGB in [0, 1]) for moving tasks' targets and holds' values.
TARGET_COLOR = (0.9, 0.15, 0.1)
HOLD_COLOR = (0.55, 0.55, 0.55)
#: Marker sphere radius [m].
MARKER_RADIUS = 0.025
#: Frames per second of the static page's animation.
STATIC_FPS = 30


@dataclass(frozen=True)
class Marker:
    """A point drawn in the scene.

    Attributes:
        name: Label (the task's name).
        position: World position [m], shape ``(3,)``.
        hold: True for a hold's value (grey), False for a moving task's target (red).
    """

    name: str
    position: np.ndarray
    hold: bool = False


def _need(module: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise TaskrecError(
            f"the viewer needs {module.split('.')[0]}: pip install 'taskrec[viewer]'"
        ) from None


def visual_model(robot: Robot) -> pin.GeometryModel:
    """The robot's visual geometry (URDF meshes), for the viewers."""
    if robot.urdf_path is None:
        raise TaskrecError(f"robot '{robot.name}' has no URDF file, so no meshes to draw")
    urdf = Path(robot.urdf_path)
    dirs = [str(urdf.parent)]
    try:
        dirs.insert(0, str(robots_directory().parent.parent))  # package://example-robot-data/...
    except TaskrecError:
        pass
    try:
        return pin.buildGeomFromUrdf(
            robot.model, str(urdf), pin.GeometryType.VISUAL, package_dirs=dirs
        )
    except ValueError as exc:
        raise TaskrecError(f"cannot load the meshes of '{robot.name}': {exc}") from None


def target_markers(robot: Robot, result: RecognitionResult, q0: np.ndarray) -> list[Marker]:
    """Markers at the recognized targets that are points in the world: positions, poses'
    translations, gaze points and the centre of mass (missing axes at its value in ``q0``, shape
    ``(nq,)``); relative positions, orientations and postures have no point to draw."""
    if result.robot != robot.name:
        raise TaskrecError(f"the result is for robot '{result.robot}', not '{robot.name}'")
    data = robot.model.createData()
    com = np.array(pin.centerOfMass(robot.model, data, q0))
    markers = []
    for task in result.tasks:
        hold = not task.moving
        if task.kind == "gaze" and task.point is not None:
            point = np.asarray(task.point, dtype=float)
        elif task.kind == "position" and task.target is not None:
            target = np.asarray(task.target, dtype=float).ravel()
            if target.size == 3:
                point = target
            else:  # only some axes: the others at the frame's initial position
                data_q0 = robot.compute_kinematics(q0, data)
                point = data_q0.oMf[robot.frame_id(task.frames[0])].translation.copy()
                point[list(task.dims)] = target
        elif task.kind == "pose" and task.target is not None:
            point = np.asarray(task.target["translation"], dtype=float)
        elif task.kind == "com" and task.target is not None:
            point = com.copy()
            point[list(task.dims)] = np.asarray(task.target, dtype=float)
        else:
            continue
        markers.append(Marker(task.name, point, hold))
    return markers


def check_port(host: str, port: int) -> None:
    """Refuse a port that is out of range or already in use on ``host`` (viser would silently
    move to another one)."""
    if not 1 <= port <= 65535:
        raise TaskrecError(f"port {port} is not in 1..65535")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((host, port))
        except OSError as exc:
            raise TaskrecError(f"cannot serve on {host}:{port}: {exc.strerror or exc}") from None


def _frames(motion: Motion, fps: float) -> np.ndarray:
    """Sample indices of ``motion`` at about ``fps`` frames per second."""
    step = max(1, round(1.0 / (fps * motion.dt))) if len(motion) > 1 else 1
    return np.arange(0, len(motion), step)


class LiveViewer:
    """A viser server showing ``motion`` (module doc); it serves from construction on.

    Args:
        robot: The robot of the motions.
        motion: The motion to show (``T`` samples).
        compare: A second motion of the same robot drawn translucent (e.g. its replay).
        markers: Points to draw (:func:`target_markers`).
        host: Address to bind (``127.0.0.1``: this machine only).
        port: TCP port; refused when in use.
    """

    def __init__(
        self,
        robot: Robot,
        motion: Motion,
        compare: Motion | None = None,
        markers: list[Marker] | tuple[Marker, ...] = (),
        host: str = "127.0.0.1",
        port: int = 8080,
    ) -> None:
        viser = _need("viser")
        visualize = _need("pinocchio.visualize")
        _need("trimesh")
        self.motion = motion.check_robot(robot)
        self.compare = compare.check_robot(robot) if compare is not None else None
        check_port(host, port)
        geometry = visual_model(robot)
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        if self.server.get_port() != port:  # taken between the check and the bind
            self.server.stop()
            raise TaskrecError(f"cannot serve on {host}:{port}: address already in use")
        self.host, self.port = host, port
        start = robot.compute_kinematics(self.motion.q[0], robot.model.createData())
        centre = np.array(pin.centerOfMass(robot.model, start, self.motion.q[0]))
        self.server.initial_camera.look_at = tuple(centre)  # the robot, seen from its front-right
        self.server.initial_camera.position = tuple(centre + np.array([2.4, -1.8, 0.6]))
        # Controls and markers first: they show while the meshes are still streaming in.
        duration = float(self.motion.t[-1] - self.motion.t[0])
        gui = self.server.gui
        self.playing = gui.add_checkbox("play", initial_value=True)
        self.slider = gui.add_slider(
            "time [s]",
            min=0.0,
            max=max(duration, self.motion.dt),
            step=self.motion.dt,
            initial_value=0.0,
        )
        self.speed = gui.add_slider("speed", min=0.1, max=4.0, step=0.1, initial_value=1.0)
        for marker in markers:
            color = HOLD_COLOR if marker.hold else TARGET_COLOR
            safe = marker.name.replace("/", "_").replace(":", "_")
            self.server.scene.add_icosphere(
                f"targets/{safe}", MARKER_RADIUS, color=color, position=tuple(marker.position)
            )
        self._robots = []
        for name, color in (("observed", None), ("replayed", COMPARE_COLOR)):
            if name == "replayed" and self.compare is None:
                continue
            viz = visualize.ViserVisualizer(robot.model, pin.GeometryModel(), geometry.copy())
            viz.initViewer(viewer=self.server, open=False, loadModel=False)
            viz.loadViewerModel(rootNodeName=name, visual_color=color)
            self._robots.append(viz)
        self.slider.on_update(lambda _event: self.show_time(float(self.slider.value)))
        self.index = -1
        self._stop = threading.Event()
        self.show_time(0.0)

    @property
    def url(self) -> str:
        """Address to open in a browser."""
        return f"http://{self.host}:{self.port}"

    def show_time(self, t: float) -> int:
        """Show the sample nearest to time ``t`` [s] from the start; returns its index."""
        times = self.motion.t - self.motion.t[0]
        k = int(np.clip(np.searchsorted(times, t), 0, len(times) - 1))
        if k != self.index:
            self.index = k
            self._robots[0].display(self.motion.q[k])
            if self.compare is not None:
                self._robots[1].display(self.compare.q[min(k, len(self.compare) - 1)])
        return k

    def serve(self, seconds: float | None = None, tick: float = 1 / 30) -> None:
        """Play (looping, when ``play`` is ticked) for ``seconds`` [s], or until :meth:`close`
        or Ctrl-C when None."""
        end = None if seconds is None else time.monotonic() + seconds
        last = time.monotonic()
        duration = float(self.slider.max)
        while not self._stop.is_set() and (end is None or time.monotonic() < end):
            time.sleep(tick)
            now = time.monotonic()
            if self.playing.value:
                t = float(self.slider.value) + (now - last) * float(self.speed.value)
                self.slider.value = t if t <= duration else 0.0  # on_update shows it
            last = now

    def serve_until_interrupted(self) -> None:
        """:meth:`serve` until Ctrl-C (SIGINT) or SIGTERM, then return; in the main thread."""
        import signal

        stop = lambda *_: self._stop.set()  # noqa: E731 - a signal handler
        previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.serve()
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)

    def close(self) -> None:
        """Stop serving."""
        self._stop.set()
        self.server.stop()


def static_html(
    robot: Robot,
    motion: Motion,
    compare: Motion | None = None,
    markers: list[Marker] | tuple[Marker, ...] = (),
    fps: float = STATIC_FPS,
) -> str:
    """The self-contained replay page (module doc) as HTML text: the motion at about ``fps``
    frames per second, looping. A meshcat server runs on ``127.0.0.1`` while it is built."""
    meshcat = _need("meshcat")
    geom = _need("meshcat.geometry")
    animation = _need("meshcat.animation")
    visualize = _need("pinocchio.visualize")
    motion = motion.check_robot(robot)
    compare = compare.check_robot(robot) if compare is not None else None
    geometry = visual_model(robot)
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its server's address
        vis = meshcat.Visualizer()
    try:
        pairs = [("observed", motion, None)]
        if compare is not None:
            pairs.append(("replayed", compare, COMPARE_COLOR))
        robots = []
        for name, shown, color in pairs:
            viz = visualize.MeshcatVisualizer(robot.model, pin.GeometryModel(), geometry.copy())
            viz.initViewer(viewer=vis, loadModel=False)
            viz.loadViewerModel(rootNodeName=name, visual_color=color)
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
