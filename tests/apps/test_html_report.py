"""The HTML report: one self-contained page whose tables say what the result says, with its
figures embedded; written by ``taskrec report`` and ``recognize --report``; opens in headless
Chromium when one is installed."""

from __future__ import annotations

import base64
import io
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from _motions import generate_motions

from taskrec.apps.cli import main
from taskrec.apps.report import build_report
from taskrec.apps.report_figures import model_error
from taskrec.importers.load import load_motion
from taskrec.recognition.pipeline import recognize
from taskrec.recognition.result import RecognitionResult, save_result
from taskrec.robot import Robot


class Page(HTMLParser):
    """Collects what the tests check: element ids, tables' cell text, images, scripts, links."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.tables: dict[str, list[list[str]]] = {}
        self.images: list[str] = []
        self.external: list[str] = []
        self.scripts = 0
        self._table: str | None = None
        self._cell: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(str(a["id"]))
        if tag == "table":
            self._table = str(a.get("id"))
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self.tables[self._table].append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "img":
            self.images.append(str(a.get("src")))
        elif tag == "script":
            self.scripts += 1
        for key in ("src", "href"):
            value = a.get(key) or ""
            if value and not value.startswith(("data:", "#")):
                self.external.append(value)

    def handle_endtag(self, tag: str) -> None:
        if tag in ("td", "th") and self._cell is not None and self._table:
            self.tables[self._table][-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def recognized(talos: Robot, tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("report")
    (path,) = generate_motions(talos, folder, 1, duration=1.5)
    motion = load_motion(path, talos)
    result = recognize(talos, motion)
    save_result(result, folder / "m.json")
    return folder, path, motion, result


def parse(text: str) -> Page:
    page = Page()
    page.feed(text)
    page.close()
    return page


def test_report_tables_and_figures_say_what_the_result_says(talos: Robot, recognized) -> None:
    _, path, motion, result = recognized
    page = parse(build_report(talos, result, motion, sources={"motion": str(path)}))
    assert {"stack", "tasks", "remaining", "replay", "parameters"} <= page.ids
    stack = page.tables["stack-table"]
    assert stack[0][:4] == ["priority", "task", "kind", "gain [1/s]"]
    body = stack[1:]
    assert [r[1] for r in body] == [f"contact:{c}" for c in result.contacts] + [
        t.name for t in result.tasks
    ]
    for row, task in zip(body[len(result.contacts) :], result.tasks, strict=True):
        assert int(row[0]) == task.priority
        assert row[3] == ("-" if task.gain is None else f"{task.gain:.3f}")
        assert row[5] == ("moving" if task.moving else "hold")
    params = dict(page.tables["parameters-table"][1:])
    assert params["motion file"] == str(path) and params["samples"] == str(len(motion))
    replay_rows = dict(page.tables["replay-table"][1:])
    assert float(replay_rows["joint RMS [rad]"]) < 1e-3  # recognized well: replays well
    # Three embedded PNG figures, nothing loaded from elsewhere, no script.
    assert len(page.images) == 3 and page.external == [] and page.scripts == 0
    for src in page.images:
        assert src.startswith("data:image/png;base64,")
        image = mpimg.imread(io.BytesIO(base64.b64decode(src.split(",", 1)[1])), format="png")
        assert image.shape[0] > 200 and image.shape[1] > 500
        assert np.ptp(image[..., :3]) > 0.5  # something is drawn


def test_model_error_is_the_discrete_controller_decay() -> None:
    e = model_error(np.array([1.0, -2.0]), 2.0, 0.01, 3)
    np.testing.assert_allclose(e, [[1, -2], [0.98, -1.96], [0.98**2, -1.96 * 0.98]])
    np.testing.assert_allclose(model_error(np.array([0.5]), None, 0.01, 4), 0.5)


def test_incomplete_result_is_flagged(talos: Robot, recognized) -> None:
    _, _, motion, result = recognized
    content = result.to_dict()
    content["complete"] = False
    content["verdict"] |= {"state": "partial", "unexplained": 0.25, "intervals": [[0.5, 1.25]]}
    content["warnings"] = [{"kind": "out_of_reach", "task": "gaze:head", "message": "too far"}]
    text = build_report(talos, RecognitionResult.from_dict(content), motion)
    assert 'class="warn"' in text and "<b>partial</b>: 25.00% of the motion" in text
    assert "Unexplained motion at 0.50–1.25 s" in text and "Warning: gaze:head: too far" in text


def test_report_cli_and_recognize_report(
    recognized, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, path, _, _ = recognized
    out = tmp_path / "r.html"
    assert main(["report", str(folder / "m.json"), "--motion", str(path), "--out", str(out)]) == 0
    assert parse(out.read_text()).tables["stack-table"]
    # Existing output is refused (one line, untouched) unless --overwrite.
    out.write_text("mine")
    assert main(["report", str(folder / "m.json"), "--motion", str(path), "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err and out.read_text() == "mine"
    other = tmp_path / "rec.html"
    assert main(["recognize", str(path), "--report", str(other)]) == 0
    assert "stack-table" in other.read_text()
    # recognize --report refuses a taken path before recognizing (no JSON written either).
    capsys.readouterr()
    code = main(["recognize", str(path), "--json", str(tmp_path / "x.json"), "--report", str(out)])
    assert code == 2 and not (tmp_path / "x.json").exists() and out.read_text() == "mine"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["report", "{d}/missing.json", "--motion", "{m}", "--out", "{t}/a.html"], "not found"),
        (["report", "{d}/m.json", "--motion", "{t}/none.npz", "--out", "{t}/a.html"], "none.npz"),
        (["report", "{d}/m.json", "--motion", "{m}", "--out", "{t}/a.png"], "must end in .html"),
        (
            ["report", "{d}/m.json", "--motion", "{m}", "--out", "{t}/a.html", "--robot", "romeo"],
            "",
        ),
    ],
)
def test_report_bad_input_is_one_line(
    recognized, tmp_path: Path, capsys: pytest.CaptureFixture[str], args, message
) -> None:
    folder, path, _, _ = recognized
    argv = [a.format(d=folder, m=path, t=tmp_path) for a in args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("taskrec: error: ") and message in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "a.html").exists()


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def chromium_load(page: Path, out: Path) -> tuple[str, str]:
    """Headless Chromium's DOM of ``page`` and its log, with a screenshot to ``out``."""
    common = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr"]
    dom = subprocess.run(
        [*common, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=300
    )
    shot = subprocess.run(
        [*common, f"--screenshot={out}", "--window-size=1200,2000", page.as_uri()],
        capture_output=True,
        text=True,
        timeout=300,
    )
    return dom.stdout, dom.stderr + shot.stderr


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_report_opens_in_headless_chromium(talos: Robot, recognized, tmp_path: Path) -> None:
    _, _, motion, result = recognized
    page = tmp_path / "report.html"
    page.write_text(build_report(talos, result, motion))
    dom, log = chromium_load(page, tmp_path / "shot.png")
    assert "stack-table" in dom and dom.count("<img") == 3
    assert "Uncaught" not in log and "CONSOLE" not in log  # no console message at all
    image = mpimg.imread(tmp_path / "shot.png")
    assert image.shape[:2] == (2000, 1200) and np.ptp(image[..., :3]) > 0.5
