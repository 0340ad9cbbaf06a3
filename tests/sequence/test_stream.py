"""Streaming recognition: events as samples arrive, agreement with batch segmentation, bounded
memory, bad samples, and ``recognize --follow``."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.apps.cli import main
from taskrec.control.stackfile import load_stack_file
from taskrec.errors import MotionError
from taskrec.motion import save_motion
from taskrec.sequence.segmentation import segment
from taskrec.sequence.settings import StreamSettings
from taskrec.sequence.stream import Recognizer

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
FEET = ["left_foot", "right_foot"]


@pytest.fixture(scope="module")
def reach_hold_return():
    scenario = load_stack_file(STACKS / "reach_hold_return.yaml")
    return scenario, scenario.simulate()


@pytest.fixture(scope="module")
def streamed(reach_hold_return):
    scenario, motion = reach_hold_return
    recognizer = Recognizer(scenario.robot, contacts=FEET)
    events = []
    for t, q in zip(motion.t, motion.q, strict=True):
        events += recognizer.push(t, q)
    events += recognizer.flush()
    return recognizer, events


def test_stream_agrees_with_batch_segmentation_on_each_segment(reach_hold_return, streamed):
    scenario, motion = reach_hold_return
    recognizer, _ = streamed
    batch = segment(scenario.robot, motion, contacts=FEET)
    assert len(recognizer.segments) == len(batch.segments) == 3
    for online, offline in zip(recognizer.segments, batch.segments, strict=True):
        assert online.start == pytest.approx(offline.start, abs=0.011)
        assert online.end == pytest.approx(offline.end, abs=0.011)
        mine = {t.name: t for t in online.result.moving}
        theirs = {t.name: t for t in offline.result.moving}
        assert set(mine) == set(theirs) == {"position:right_hand"}
        for name, task in mine.items():
            assert task.gain == pytest.approx(theirs[name].gain, rel=0.02)
            np.testing.assert_allclose(task.target, theirs[name].target, atol=2e-3)


def test_each_new_instance_is_reported_within_0_3_s(reach_hold_return, streamed):
    scenario, _ = reach_hold_return
    _, events = streamed
    started = [e for e in events if e.kind == "started" and e.task.name == "position:right_hand"]
    for switch in [0.0, *(event.time for event in scenario.events)]:
        after = [e.time for e in started if e.segment_start == pytest.approx(switch, abs=0.011)]
        assert after, f"no start reported for the segment at {switch} s"
        assert min(after) - switch <= 0.3
    # The first report at each switch names the new segment's start.
    assert sorted({round(e.segment_start, 2) for e in started}) == [0.0, 1.2, 2.4]


def test_events_describe_changes_only(streamed):
    _, events = streamed
    assert {e.kind for e in events} <= {"started", "finished", "refined"}
    times = [e.time for e in events]
    assert times == sorted(times)
    # Nothing is reported twice in a row for the same task with the same estimate.
    for a, b in itertools.pairwise(events):
        if a.task.name == b.task.name and a.kind == b.kind == "refined":
            assert a.task.gain != b.task.gain or a.task.target != b.task.target


def test_memory_is_bounded_by_the_window(reach_hold_return):
    scenario, motion = reach_hold_return
    settings = StreamSettings(window=1.0)
    recognizer = Recognizer(scenario.robot, contacts=FEET, settings=settings)
    largest = 0
    for t, q in zip(motion.t, motion.q, strict=True):
        recognizer.push(t, q)
        largest = max(largest, recognizer.buffered)
    assert recognizer.samples == len(motion)
    assert largest <= round(1.0 / motion.dt) + 2
    recognizer.flush()
    assert [round(s.start, 2) for s in recognizer.segments] == [0.0, 1.2, 2.4]


def test_bad_samples_are_refused_and_leave_the_stream_as_it_was(talos):
    recognizer = Recognizer(talos)
    q = talos.posture()
    recognizer.push(0.0, q)
    bad = [
        ((0.005, q[:-1]), "shape"),
        ((0.005, np.where(np.arange(q.size) == 9, np.nan, q)), "not finite"),
        ((0.0, q), "does not increase"),
        ((0.005, np.concatenate([q[:3], 2 * q[3:7], q[7:]])), "quaternion"),
        (("soon", q), "numbers"),
    ]
    for (t, config), message in bad:
        with pytest.raises(MotionError, match=message):
            recognizer.push(t, config)
    assert recognizer.samples == 1
    recognizer.push(0.005, q)
    assert recognizer.samples == 2


def test_unknown_contact_or_candidate_is_refused_at_once(talos):
    with pytest.raises(taskrec.TaskrecError, match="nose"):
        Recognizer(talos, contacts=["nose"])
    with pytest.raises(taskrec.TaskrecError):
        Recognizer(talos, candidates=[{"kind": "position", "frames": ["nose"]}])


def test_recognize_follow_prints_events_and_writes_segments(
    reach_hold_return, tmp_path, capsys, monkeypatch
):
    _, motion = reach_hold_return
    path = save_motion(motion, tmp_path / "reach.csv")
    out = tmp_path / "stream.json"
    code = main(["recognize", "--follow", str(path), "--contacts", "left_foot,right_foot",
                 "--json", str(out)])  # fmt: skip
    assert code == 0
    printed = capsys.readouterr().out
    assert "started  position:right_hand" in printed
    content = json.loads(out.read_text())
    assert [round(s["start"], 2) for s in content["segments"]] == [0.0, 1.2, 2.4]
    assert all("gain" in t for s in content["segments"] for t in s["tasks"])
    # stdin, cut short inside a line: one error line naming it, no traceback.
    text = path.read_text().splitlines()
    lines = [*text[:40], text[40][:25]]
    monkeypatch.setattr("sys.stdin", __import__("io").StringIO("\n".join(lines) + "\n"))
    code = main(["recognize", "--follow", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "values, expected" in err


def test_recognize_follow_refuses_a_stream_too_short(reach_hold_return, tmp_path, capsys):
    _, motion = reach_hold_return
    path = save_motion(motion, tmp_path / "reach.csv")
    short = tmp_path / "short.csv"
    short.write_text("\n".join(path.read_text().splitlines()[:8]) + "\n")
    assert main(["recognize", "--follow", str(short), "--quiet"]) == 2
    assert "too few samples" in capsys.readouterr().err
