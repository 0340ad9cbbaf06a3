"""The live 3-D viewer: a viser server showing a robot moving along a motion, with play/pause,
time and speed sliders, an optional translucent second robot and target markers
(:mod:`taskrec.apps.viewer`)."""

from __future__ import annotations

import contextlib
import io
import socket
import threading
import time
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.apps.viewer_scene import (
    COMPARE_COLOR,
    HOLD_COLOR,
    MARKER_RADIUS,
    TARGET_COLOR,
    Marker,
    Rgba,
    require_extra,
    visual_model,
)
from taskrec.errors import TaskrecError
from taskrec.motion import Motion
from taskrec.robot import Robot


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
        viser = require_extra("viser")
        visualize = require_extra("pinocchio.visualize")
        require_extra("trimesh")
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
        self._add_controls()
        self._add_markers(markers)
        self._robots = self._add_robots(robot, geometry, visualize)
        self.slider.on_update(lambda _event: self.show_time(float(self.slider.value)))
        self.index = -1
        self._stop = threading.Event()
        self.show_time(0.0)

    def _add_controls(self) -> None:
        """The ``play`` checkbox, the time slider [s] over the motion and the speed slider."""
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

    def _add_markers(self, markers: list[Marker] | tuple[Marker, ...]) -> None:
        """A sphere at each marker: red for a moving task's target, grey for a hold."""
        for marker in markers:
            color = HOLD_COLOR if marker.hold else TARGET_COLOR
            safe = marker.name.replace("/", "_").replace(":", "_")
            self.server.scene.add_icosphere(
                f"targets/{safe}", MARKER_RADIUS, color=color, position=tuple(marker.position)
            )

    def _add_robots(self, robot: Robot, geometry: pin.GeometryModel, visualize: Any) -> list[Any]:
        """The observed robot, and the compared one (translucent) if any: Pinocchio's
        ``ViserVisualizer`` on our server, each with its own copy of the meshes."""
        shades: tuple[tuple[str, Rgba | None], ...] = (
            ("observed", None),
            ("replayed", COMPARE_COLOR),
        )
        robots = []
        for name, shade in shades:
            if name == "replayed" and self.compare is None:
                continue
            viz = visualize.ViserVisualizer(robot.model, pin.GeometryModel(), geometry.copy())
            viz.initViewer(viewer=self.server, open=False, loadModel=False)
            viz.loadViewerModel(rootNodeName=name, visual_color=shade)
            robots.append(viz)
        return robots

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
