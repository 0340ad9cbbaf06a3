"""The viewers open no port beyond this machine, and none outlives taskrec.

Read from the kernel's socket tables (``/proc/net/tcp`` and ``tcp6``, state ``0A`` = LISTEN) and
each process's open descriptors: every listening socket that ``taskrec`` or any process it
started holds is recorded while it runs (checked every few milliseconds), and after it ends
(normally, or on SIGTERM in the middle of its work) none of those processes and none of their
listening sockets may remain.
"""

from __future__ import annotations

import ipaddress
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from _motions import generate_motions

from taskrec.robot import Robot

pytestmark = pytest.mark.skipif(
    not Path("/proc/net/tcp").exists(), reason="reads the Linux socket tables"
)
pytest.importorskip("meshcat")

#: Seconds between two looks at the process tree and the socket tables.
POLL = 0.02


def listening_sockets() -> dict[int, tuple[str, int]]:
    """Inode -> (address, port) of every TCP socket in state LISTEN (IPv4 and IPv6)."""
    table: dict[int, tuple[str, int]] = {}
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(name).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if fields[3] != "0A":
                continue
            address, port = fields[1].split(":")
            raw = bytes.fromhex(address)
            # The kernel prints each 32-bit word in host (little-endian) order.
            packed = b"".join(raw[k : k + 4][::-1] for k in range(0, len(raw), 4))
            table[int(fields[9])] = (str(ipaddress.ip_address(packed)), int(port, 16))
    return table


def is_loopback(address: str) -> bool:
    """127.0.0.0/8, ::1, or an IPv4-mapped loopback address."""
    ip = ipaddress.ip_address(address)
    mapped = getattr(ip, "ipv4_mapped", None)
    return bool(ip.is_loopback or (mapped is not None and mapped.is_loopback))


def alive(pid: int) -> bool:
    """The process ``pid`` exists and is not a zombie (it has ended, not been reaped yet)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def descendants(root: int) -> set[int]:
    """The processes below ``root`` in the process tree."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        children.setdefault(int(stat.rsplit(")", 1)[1].split()[1]), []).append(int(entry))
    found: set[int] = set()
    todo = [root]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def socket_inodes(pid: int) -> set[int]:
    """Inodes of the sockets process ``pid`` has open."""
    inodes: set[int] = set()
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return inodes
    for fd in fds:
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    return inodes


@dataclass
class Watch:
    """What was seen of a running ``taskrec`` and the processes it started."""

    pids: set[int] = field(default_factory=set)
    listening: set[tuple[int, str, int]] = field(default_factory=set)  # (pid, address, port)

    def look(self, root: int) -> None:
        """Record the tree under ``root`` (itself included) and its listening sockets."""
        tree = {root} | descendants(root)
        self.pids |= tree
        table = listening_sockets()
        for pid in tree:
            for inode in socket_inodes(pid) & table.keys():
                self.listening.add((pid, *table[inode]))

    def remaining(self) -> tuple[set[int], set[tuple[int, str, int]]]:
        """The recorded processes still running, and their listening sockets."""
        running = {pid for pid in self.pids if alive(pid)}
        table = listening_sockets()
        held = {(pid, *table[i]) for pid in running for i in socket_inodes(pid) & table.keys()}
        return running, held


def wait_gone(watch: Watch, seconds: float = 5.0) -> tuple[set[int], set[tuple[int, str, int]]]:
    """What of ``watch`` still runs after at most ``seconds``."""
    end = time.monotonic() + seconds
    while True:
        left = watch.remaining()
        if not left[0] or time.monotonic() > end:
            return left
        time.sleep(0.1)


def stop(proc: subprocess.Popen[bytes], watch: Watch) -> None:
    """Kill whatever of the run is left (a failing test must not leave servers behind)."""
    for pid in [proc.pid, *watch.pids]:
        if alive(pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    proc.wait()


@pytest.fixture(scope="module")
def motion(talos: Robot, tmp_path_factory: pytest.TempPathFactory) -> Path:
    (path,) = generate_motions(talos, tmp_path_factory.mktemp("ports"), 1, duration=0.5)
    return path


def start(*argv: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "taskrec", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )


def pinocchio_loaded(pid: int) -> bool:
    """Pinocchio's library is mapped in ``pid``: the command has started its work."""
    try:
        return "pinocchio" in Path(f"/proc/{pid}/maps").read_text(errors="replace")
    except OSError:
        return False


@dataclass
class Run:
    """A whole ``view --html`` run: what was seen, when its work started and how long it took."""

    watch: Watch
    returncode: int
    stderr: str
    started: float  # seconds from the start to Pinocchio loaded
    seconds: float
    page: Path


@pytest.fixture(scope="module")
def whole_run(motion: Path, tmp_path_factory: pytest.TempPathFactory) -> Run:
    out = tmp_path_factory.mktemp("page") / "page.html"
    began = time.monotonic()
    proc = start("view", str(motion), "--html", str(out), "--quiet")
    watch = Watch()
    started = None
    try:
        while proc.poll() is None:
            watch.look(proc.pid)
            if started is None and pinocchio_loaded(proc.pid):
                started = time.monotonic() - began
            time.sleep(POLL)
        _, err = proc.communicate()
    finally:
        stop(proc, watch)
    seconds = time.monotonic() - began
    return Run(watch, proc.returncode, err.decode(), started or 0.0, seconds, out)


def test_static_page_is_built_without_a_listening_socket(whole_run: Run) -> None:
    assert whole_run.returncode == 0, whole_run.stderr
    assert whole_run.page.stat().st_size > 100_000  # the page, with its meshes
    listening = whole_run.watch.listening
    exposed = {s for s in listening if not is_loopback(s[1])}
    assert exposed == set(), f"listening beyond this machine while building: {exposed}"
    assert listening == set(), f"a static page needs no server: {listening}"
    assert wait_gone(whole_run.watch) == (set(), set())


@pytest.mark.parametrize("fraction", [0.3, 0.85, 1.5], ids=["early", "late", "once-listening"])
def test_static_page_interrupted_by_sigterm_leaves_nothing(
    motion: Path, tmp_path: Path, whole_run: Run, fraction: float
) -> None:
    # SIGTERM that far into the work (from Pinocchio loaded to the page written, as timed on
    # the whole run), or as soon as something listens: a server started for the page must be
    # stopped with taskrec. Past 1, only then (or never: the page is done first).
    delay = whole_run.started + fraction * (whole_run.seconds - whole_run.started)
    out = tmp_path / "page.html"
    began = time.monotonic()
    proc = start("view", str(motion), "--html", str(out), "--quiet")
    watch = Watch()
    try:
        while proc.poll() is None and time.monotonic() - began < delay and not watch.listening:
            watch.look(proc.pid)
            time.sleep(POLL)
        interrupted = proc.poll() is None
        if fraction < 0.5:
            assert interrupted, "the page was done before it could be interrupted"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=20)
        running, held = wait_gone(watch)
        assert running == set(), f"still running after SIGTERM: {running}"
        assert held == set()
        assert b"Traceback" not in err
        assert [p.name for p in tmp_path.iterdir() if p != out] == []  # no temporary file
        if interrupted:  # else (a busy machine was faster this time) it ended by itself
            assert proc.returncode in (143, -signal.SIGTERM), err.decode()
        if fraction < 0.5:
            assert not out.exists()
        elif out.exists():  # the signal came as the page was written: it is whole
            assert out.stat().st_size == whole_run.page.stat().st_size
    finally:
        stop(proc, watch)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_live_viewer_listens_on_loopback_only_and_stops_on_sigterm(motion: Path) -> None:
    pytest.importorskip("viser")
    port = free_port()
    proc = start("view", str(motion), "--port", str(port))
    watch = Watch()
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline().decode()
        assert line.startswith(f"viewer: http://127.0.0.1:{port} "), line
        for _ in range(10):  # serving: its sockets are all open now
            watch.look(proc.pid)
            time.sleep(POLL)
        assert any(port == p for _, _, p in watch.listening), watch.listening
        exposed = {s for s in watch.listening if not is_loopback(s[1])}
        assert exposed == set(), f"listening beyond this machine: {exposed}"
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=20)
        assert proc.returncode == 0
        assert wait_gone(watch) == (set(), set())
    finally:
        stop(proc, watch)
