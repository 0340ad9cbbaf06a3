"""3-D replay: the live viser viewer serves on 127.0.0.1 at the port asked, plays and stops;
the static page is one offline file that opens in headless Chromium; bad input is one line."""

from __future__ import annotations

import base64
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from _motions import generate_motions

from taskrec.apps.cli import main
from taskrec.importers.load import load_motion
from taskrec.recognition.pipeline import recognize
from taskrec.recognition.result import save_result
from taskrec.robot import Robot

viewer = pytest.importorskip("taskrec.apps.viewer")
viewer_static = pytest.importorskip("taskrec.apps.viewer_static")
pytest.importorskip("viser")
pytest.importorskip("meshcat")


def viser_version() -> str:
    from importlib.metadata import version

    return version("viser")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def motion_files(talos: Robot, tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("view")
    first, second = generate_motions(talos, folder, 2, duration=1.0)
    result = recognize(talos, load_motion(first, talos))
    save_result(result, folder / "m.json")
    return folder, first, second, result


def test_markers_are_the_recognized_targets(talos: Robot, motion_files) -> None:
    result = motion_files[3]
    markers = {m.name: m for m in viewer.target_markers(talos, result, talos.posture())}
    hand = result.task("position:right_hand")
    np.testing.assert_allclose(markers["position:right_hand"].position, hand.target)
    assert not markers["position:right_hand"].hold
    np.testing.assert_allclose(markers["gaze:head"].position, result.task("gaze:head").point)


def test_live_viewer_serves_on_loopback_and_plays(talos: Robot, motion_files) -> None:
    _, first, second, result = motion_files
    motion = load_motion(first, talos)
    port = free_port()
    markers = viewer.target_markers(talos, result, motion.q[0])
    live = viewer.LiveViewer(talos, motion, load_motion(second, talos), markers, port=port)
    try:
        assert live.url == f"http://127.0.0.1:{port}"
        with urllib.request.urlopen(live.url, timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read().lower()
        # Bound to the loopback only: another address of this machine does not answer.
        address = _other_address()
        if address is not None:
            with pytest.raises(OSError), socket.create_connection((address, port), timeout=2):
                pass
        assert live.show_time(0.5) == 50 and live.index == 50
        live.slider.value = 0.0
        live.serve(seconds=0.4)
        assert 0.1 < float(live.slider.value) < 0.9  # played about 0.4 s of motion
        live.playing.value = False
        before = float(live.slider.value)
        live.serve(seconds=0.2)
        assert float(live.slider.value) == before  # paused
    finally:
        live.close()


def _other_address() -> str | None:
    """A non-loopback IPv4 address of this machine, if it has one."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("10.255.255.255", 1))  # no packet is sent: this only picks an interface
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith("127.") else address


def test_port_in_use_is_a_one_line_error(motion_files, capsys: pytest.CaptureFixture[str]) -> None:
    _, first, _, _ = motion_files
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["view", str(first), "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"taskrec: error: cannot serve on 127.0.0.1:{port}")
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("browser", "sig"),
    [(False, signal.SIGINT), (True, signal.SIGTERM)],
    ids=["ctrl-c", "terminated-with-a-client"],
)
def test_view_command_serves_until_interrupted(motion_files, browser: bool, sig: int) -> None:
    _, first, _, _ = motion_files
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "taskrec", "view", str(first), "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith(f"viewer: http://127.0.0.1:{port} "), line + proc.stderr.read()
        with urllib.request.urlopen(f"http://127.0.0.1:{port}", timeout=10) as page:
            assert page.status == 200
        client = None
        if browser:  # a client on the websocket receives the scene while the viewer plays
            from websockets.sync.client import connect

            client = connect(
                f"ws://127.0.0.1:{port}",
                subprotocols=[f"viser-v{viser_version()}"],
                open_timeout=10,
                max_size=None,
            )
            client.recv(timeout=10)
            time.sleep(1.0)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
        if client is not None:
            client.close()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0 and "viewer stopped" in out and "Traceback" not in err


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def test_static_page_is_one_offline_file(
    talos: Robot, motion_files, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, first, second, _ = motion_files
    out = tmp_path / "replay.html"
    argv = ["view", str(first), "--compare", str(second), "--result", str(folder / "m.json")]
    assert main([*argv, "--html", str(out)]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1].startswith(f"wrote {out}")
    text = out.read_text()
    assert text.lstrip().lower().startswith("<html") or "<html" in text[:500].lower()
    assert re.search(r"""(src|href)=["']https?:""", text) is None  # nothing from the network
    # The scene is embedded as meshcat commands (msgpack in base64 data URLs).
    commands = [
        base64.b64decode(data)
        for data in re.findall(r'fetch\("data:application/octet-binary;base64,([^"]*)"\)', text)
    ]
    for what in (b"/meshcat/observed/", b"/meshcat/replayed/", b"/meshcat/targets/"):
        assert any(what in c for c in commands), what
    (anim,) = [c for c in commands if b"set_animation" in c]
    assert anim.count(b"/meshcat/observed/") > 10  # every link is animated
    # An existing page is not replaced without --overwrite.
    assert main([*argv, "--html", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    if CHROMIUM is None:
        pytest.skip("chromium is not installed: the page was checked by parsing only")
    # Chromium renders in software here: a page with one robot (half the meshes) is enough.
    light = tmp_path / "light.html"
    assert main(["view", str(first), "--result", str(folder / "m.json"), "--html", str(light)]) == 0
    shot = tmp_path / "shot.png"
    run = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--enable-logging=stderr",
            "--timeout=8000",  # real time: the page's fetches stall a virtual-time budget
            f"--screenshot={shot}",
            "--window-size=800,600",
            light.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line]
    errors = [line for line in console if re.search(r"Uncaught|Error|Failed", line)]
    assert errors == [], errors
    import matplotlib.image as mpimg

    image = mpimg.imread(shot)
    assert image.shape[:2] == (600, 800)
    # The robot is drawn: below the menu bar, pixels that are not of the blue background (an
    # empty meshcat scene has about 4 700 of them, its grid lines; Talos adds 10 000 or more).
    body = image[30:, :, :3]
    assert int(np.sum(body[..., 0] >= body[..., 2] - 0.1)) > 9000


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--robot", "romeo"], "romeo"),
        (["--compare", "{d}/missing.npz"], "missing.npz"),
        (["--result", "{d}/missing.json"], "missing.json"),
        (["--html", "{d}/page.txt"], "must end in .html"),
        (["--port", "70000"], "not in 1..65535"),
    ],
)
def test_bad_view_input_is_one_line(
    motion_files, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    folder, first, _, _ = motion_files
    assert main(["view", str(first), *[a.format(d=folder) for a in extra]]) == 2
    err = capsys.readouterr().err
    assert err.startswith("taskrec: error: ") and len(err.strip().splitlines()) == 1
    assert message in err or message in err.lower()


def test_static_page_samples_about_30_frames_per_second() -> None:
    from taskrec.motion import Motion

    motion = Motion(np.arange(101) * 0.01, np.zeros((101, 1)), "x", ["j"])
    frames = viewer_static._frames(motion, 30)
    assert frames[0] == 0 and np.all(np.diff(frames) == 3) and len(frames) == 34


def test_missing_viewer_extra_is_a_one_line_error(
    motion_files, monkeypatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _, first, _, _ = motion_files
    monkeypatch.setitem(sys.modules, "viser", None)  # as if not installed
    assert main(["view", str(first), "--port", str(free_port())]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "taskrec: error: the viewer needs viser: pip install 'taskrec[viewer]'"
