"""Hostile YAML/JSON files given to every verb that reads them: each is refused with exit code 2
and exactly one stderr line ``taskrec: error: <file>: ...`` naming the field, quoting at most
~80 characters of the value, leaving no new file, within a time bound.

The command runs in-process (``taskrec.apps.cli.main``) under an alarm that aborts it after
:data:`DEADLINE` seconds; the inputs that would exhaust memory or block if they were read
(the alias bomb, a FIFO, a link to ``/dev/zero``) run in a subprocess with a timeout and a
memory limit instead.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from _text_formats import (
    ALIAS_BOMB,
    CANDIDATE_CASES,
    CANDIDATES_TEXT,
    MAPPING_CASES,
    MAPPING_TEXT,
    RESULT,
    RESULT_CASES,
    RESULT_TEXT,
    SEGMENTATION_CASES,
    SEGMENTATION_TEXT,
    SETTINGS_CASES,
    SETTINGS_TEXT,
    STACK,
    STACK_CASES,
    STACK_TEXT,
    Case,
    deadline,
    generic_cases,
)

from taskrec.apps.cli import main
from taskrec.control.stackfile import scenario_from_dict
from taskrec.importers.load import load_motion
from taskrec.motion import save_motion

#: Longest time [s] one refused command may take in-process.
DEADLINE = 20
#: Address space [bytes] a subprocess may use: a hostile file read in full would exceed it.
MEMORY_LIMIT = 3 * 2**30
PREFIX = "taskrec: error: "

Argv = Callable[[str, str, str, str], list[str]]


#: Verb -> (format, valid text, suffix, the command for (file, motion, clip, out folder)).
VERBS: dict[str, tuple[str, str, str, Argv]] = {
    "simulate": (
        "stack",
        STACK_TEXT,
        ".yaml",
        lambda f, m, c, o: ["simulate", f, "--out", f"{o}/m.npz", "--quiet"],
    ),
    "recognize-candidates": (
        "candidates",
        CANDIDATES_TEXT,
        ".yaml",
        lambda f, m, c, o: ["recognize", m, "--candidates", f, "--json", f"{o}/r.json", "--quiet"],
    ),
    "segment-candidates": (
        "candidates",
        CANDIDATES_TEXT,
        ".yaml",
        lambda f, m, c, o: ["segment", m, "--candidates", f, "--json", f"{o}/s.json", "--quiet"],
    ),
    "recognize-settings": (
        "settings",
        SETTINGS_TEXT,
        ".yaml",
        lambda f, m, c, o: ["recognize", m, "--settings", f, "--json", f"{o}/r.json", "--quiet"],
    ),
    "segment-settings": (
        "settings",
        SETTINGS_TEXT,
        ".yaml",
        lambda f, m, c, o: ["segment", m, "--settings", f, "--json", f"{o}/s.json", "--quiet"],
    ),
    "replay-result": (
        "result",
        RESULT_TEXT,
        ".json",
        lambda f, m, c, o: ["replay", f, "--motion", m, "--out", f"{o}/r.npz", "--quiet"],
    ),
    "report-result": (
        "result",
        RESULT_TEXT,
        ".json",
        lambda f, m, c, o: ["report", f, "--motion", m, "--out", f"{o}/r.html", "--quiet"],
    ),
    "view-result": (
        "result",
        RESULT_TEXT,
        ".json",
        lambda f, m, c, o: ["view", m, "--result", f, "--html", f"{o}/v.html", "--quiet"],
    ),
    "replay-segmentation": (
        "segmentation",
        SEGMENTATION_TEXT,
        ".json",
        lambda f, m, c, o: ["replay", f, "--motion", m, "--out", f"{o}/r.npz", "--quiet"],
    ),
    "imitate-mapping": (
        "mapping",
        MAPPING_TEXT,
        ".yaml",
        lambda f, m, c, o: ["imitate", c, "--mapping", f, "--out", f"{o}/i.npz"],
    ),
}

SPECIFIC: dict[str, list[Case]] = {
    "stack": STACK_CASES,
    "candidates": CANDIDATE_CASES,
    "settings": SETTINGS_CASES,
    "result": RESULT_CASES,
    "segmentation": SEGMENTATION_CASES,
    "mapping": MAPPING_CASES,
}
#: Inputs run in a subprocess (they would block or fill the memory if they were read).
SUBPROCESS_ONLY = {"alias_bomb", "fifo", "dev_zero_link"}
#: Generic cases a format accepts: an empty settings file means the default settings, and a
#: settings mapping cut between two fields is a shorter valid one.
VALID_GENERIC = {"settings": {"empty", "blank", "truncated"}}
#: A segmentation is read by the result reader, whose generic cases are run already.
NO_GENERIC = {"segmentation"}


def _cases() -> Iterator[object]:
    for verb, (kind, _, suffix, _) in VERBS.items():
        generic = [] if kind in NO_GENERIC else generic_cases(suffix == ".yaml")
        for case in [*generic, *SPECIFIC[kind]]:
            if case[0] in SUBPROCESS_ONLY or case[0] in VALID_GENERIC.get(kind, set()):
                continue
            yield pytest.param(verb, case, id=f"{verb}-{case[0]}")


@pytest.fixture(scope="module")
def motion_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 0.3 s Talos motion (31 samples) of the valid stack file."""
    scenario = scenario_from_dict(STACK)
    path = tmp_path_factory.mktemp("motion") / "m.npz"
    return save_motion(scenario.simulate(noisy=False), path, robot=scenario.robot)


def _write(tmp_path: Path, verb: str, case: Case) -> tuple[Path, Path]:
    """The hostile input (in ``in/``) and the empty output folder ``out/``."""
    _, valid, suffix, _ = VERBS[verb]
    (tmp_path / "in").mkdir()
    out = tmp_path / "out"
    out.mkdir()
    path = tmp_path / "in" / f"{case[0]}{suffix}"
    case[1](path, valid)
    return path, out


def _check_refused(code: int, err: str, path: Path, fragment: str, out: Path) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err[:2000]
    line = lines[0]
    assert line.startswith(PREFIX) and str(path) in line, line
    assert fragment in line, line
    assert len(line) <= len(PREFIX) + 2 * len(str(path)) + 400, line[:2000]
    assert sorted(p.name for p in out.iterdir()) == []


@pytest.mark.parametrize(("verb", "case"), list(_cases()))
def test_a_hostile_file_is_refused_in_one_line(
    verb: str,
    case: Case,
    motion_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)  # where a YAML python tag would create HACKED
    path, out = _write(tmp_path, verb, case)
    argv = VERBS[verb][3](str(path), str(motion_file), str(tmp_path / "capture.csv"), str(out))
    capsys.readouterr()
    started = time.perf_counter()
    with deadline(DEADLINE):
        code = main(argv)
    elapsed = time.perf_counter() - started
    _check_refused(code, capsys.readouterr().err, path, case[2], out)
    assert not (tmp_path / "HACKED").exists()
    assert elapsed < DEADLINE


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


#: One verb per format for the inputs that need a subprocess.
_SUBPROCESS_VERBS = (
    "simulate",
    "recognize-candidates",
    "recognize-settings",
    "replay-result",
    "replay-segmentation",
    "imitate-mapping",
)


@pytest.mark.parametrize("what", sorted(SUBPROCESS_ONLY))
@pytest.mark.parametrize("verb", _SUBPROCESS_VERBS)
def test_a_blocking_or_exploding_file_is_refused_fast_in_a_subprocess(
    verb: str, what: str, motion_file: Path, tmp_path: Path
) -> None:
    case = next(c for c in generic_cases(VERBS[verb][2] == ".yaml") if c[0] == what)
    path, out = _write(tmp_path, verb, case)
    argv = VERBS[verb][3](str(path), str(motion_file), str(tmp_path / "capture.csv"), str(out))
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "taskrec", *argv],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=_limit_memory,
        cwd=tmp_path,
    )
    assert time.perf_counter() - started < 30
    _check_refused(done.returncode, done.stderr, path, case[2], out)


def test_the_alias_bomb_is_as_small_as_the_issue_s() -> None:
    assert 300 < len(ALIAS_BOMB.encode()) < 400
    assert ALIAS_BOMB.count("*") == 72  # 8 levels of 9 aliases over the 9 strings


def test_the_valid_stack_file_simulates(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The valid file the hostile ones are made from passes the same command."""
    stack = tmp_path / "s.yaml"
    stack.write_text(STACK_TEXT)
    assert main(["simulate", str(stack), "--out", str(tmp_path / "m.npz"), "--quiet"]) == 0
    assert len(load_motion(tmp_path / "m.npz")) == 31


def test_the_valid_result_and_segmentation_replay(
    motion_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name, text in (("r.json", RESULT_TEXT), ("s.json", SEGMENTATION_TEXT)):
        source = tmp_path / name
        source.write_text(text)
        out = tmp_path / f"{name}.npz"
        argv = ["replay", str(source), "--motion", str(motion_file), "--out", str(out)]
        assert main([*argv, "--quiet"]) == 0, capsys.readouterr().err
        assert len(load_motion(out)) == 31
    assert RESULT["tasks"][0]["name"] == "position:right_hand"
