"""Segmentation of a stepping motion: cut where the contacts change, each piece recognized with
its own contacts, and the contact timeline in the result."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from taskrec.experiments.scheduled_scenarios import ScheduledScenario
from taskrec.experiments.stepping_scenarios import random_stepping
from taskrec.robot import Robot
from taskrec.robots import load_robot
from taskrec.sequence.segmentation import segment


@pytest.fixture(scope="module")
def talos() -> Robot:
    return load_robot("talos")


@pytest.fixture(scope="module")
def stepping(talos: Robot) -> ScheduledScenario:
    return random_stepping(talos, np.random.default_rng([0, 0]))  # a dev draw


def test_the_drawn_steps_hold_their_feet_and_change_contacts(stepping: ScheduledScenario) -> None:
    contacts = [tuple(s.contacts) for s in stepping.segments]
    assert contacts[0] == ("left_foot", "right_foot")
    assert any(len(c) == 1 for c in contacts)  # single support while a foot swings
    swings = [s for s in stepping.segments if len(s.contacts) == 1]
    assert all(any(k.startswith("position:") and "foot" in k for k in s.moving) for s in swings)


def test_segmentation_cuts_at_the_contact_changes_and_uses_each_phase_contacts(
    talos: Robot, stepping: ScheduledScenario
) -> None:
    result = segment(talos, stepping.motion)
    truth = stepping.segments
    changes = [b.start for a, b in itertools.pairwise(truth) if a.contacts != b.contacts]
    for time in changes:
        assert min(abs(time - s) for s in result.switch_times) <= 0.05
    for true in truth:
        middle = (true.start + true.end) / 2
        seg = next(s for s in result.segments if s.start <= middle <= s.end)
        assert sorted(seg.result.contacts) == sorted(true.contacts)
    timeline = json.loads(result.to_json())["contact_timeline"]
    assert timeline["tolerance"]["height"] <= 0.01  # a controller's feet: tight thresholds
    assert len(timeline["steps"]) == sum(1 for s in truth if len(s.contacts) == 1) // 2
    assert result.info["contact_changes"] == len(changes)


def test_the_command_line_prints_the_contact_timeline_and_each_segment_contacts(
    talos: Robot, stepping: ScheduledScenario, tmp_path, capsys
) -> None:
    from taskrec.apps.cli import main
    from taskrec.motion import save_motion

    path = save_motion(stepping.motion, tmp_path / "steps.npz", robot=talos)
    assert main(["segment", str(path), "--quiet"]) == 0
    out = capsys.readouterr().out.splitlines()
    timeline = next(line for line in out if line.startswith("contacts changed"))
    steps = sum(1 for s in stepping.segments if len(s.contacts) == 1) // 2
    assert f"{steps} step(s)" in timeline and "single" in timeline and "double" in timeline
    rows = [line for line in out if " | " in line and not line.startswith("start")]
    assert any(row.split()[2] in ("left_foot", "right_foot") for row in rows)  # one foot
    assert rows[0].split()[2] == "left_foot,right_foot"


def test_the_frames_whose_phases_cut_are_chosen(talos: Robot, stepping: ScheduledScenario) -> None:
    from taskrec.apps.cli import build_parser
    from taskrec.apps.commands.segment import _segmentation_settings
    from taskrec.sequence.phase_contacts import phase_contacts

    right = phase_contacts(talos, stepping.motion, ["right_foot"])
    assert right is not None and right.timeline.frames == ("right_foot",)
    steps = [s for s in stepping.segments if s.contacts == ["left_foot"]]  # right foot swings
    assert len(right.timeline.steps) == len(steps) // 2
    args = build_parser().parse_args(["segment", "m.npz", "--contact-frames", "right_foot"])
    settings = _segmentation_settings(args)
    assert settings is not None and settings.contact_frames == ("right_foot",)
    assert _segmentation_settings(build_parser().parse_args(["segment", "m.npz"])) is None
