"""Scheduled stacks: events in stack files, applied at their instant, with continuous switches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import taskrec
from taskrec.control.simulate import task_errors
from taskrec.control.stackfile import load_stack_file, scenario_from_dict
from taskrec.errors import StackFileError

STACKS = Path(taskrec.__file__).parent / "data" / "stacks"
BASE = {
    "robot": "talos",
    "dt": 0.005,
    "duration": 1.2,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {
            "name": "hand",
            "kind": "position",
            "frames": ["right_hand"],
            "gain": 4.0,
            "offset": [0.15, 0.0, 0.1],
        },
        {"name": "balance", "kind": "com", "dims": [0, 1], "gain": 5.0},
    ],
}


def hand_positions(scenario, motion, frame: str = "right_hand") -> np.ndarray:
    """The world position of ``frame`` along ``motion``, shape ``(T, 3)``."""
    robot = scenario.robot
    data = robot.model.createData()
    fid = robot.frame_id(frame)
    out = []
    for q in motion.q:
        robot.compute_kinematics(q, data)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


def test_a_retarget_moves_the_hand_to_the_new_target_from_the_event_on() -> None:
    content = {**BASE, "events": [{"at": 0.6, "set": "hand", "offset": [0.0, -0.1, 0.0]}]}
    sc = scenario_from_dict(content)
    motion = sc.simulate()
    p = hand_positions(sc, motion)
    k = round(0.6 / sc.dt)
    # Before the event, exactly the motion without events.
    plain = scenario_from_dict(BASE).simulate()
    np.testing.assert_allclose(motion.q[: k + 1], plain.q[: k + 1], atol=1e-12)
    # After: the hand heads for its position at the event + the offset.
    target = p[k] + np.array([0.0, -0.1, 0.0])
    assert np.linalg.norm(p[-1] - target) < 0.2 * np.linalg.norm(p[k] - target)
    assert np.linalg.norm(hand_positions(sc, plain)[-1] - target) > 0.08


def test_the_switch_is_continuous_and_the_feet_stay_fixed() -> None:
    events = [{"at": 0.6, "set": "hand", "offset": [0.0, -0.15, 0.0], "gain": 8.0}]
    smooth = scenario_from_dict({**BASE, "events": events})
    abrupt = scenario_from_dict({**BASE, "events": events, "transition": 0})
    k = round(0.6 / smooth.dt)

    def jump(sc):
        v = np.diff(sc.simulate().q[:, 7:], axis=0) / sc.dt
        before = float(np.abs(np.diff(v[k - 20 : k - 1], axis=0)).max())
        return float(np.abs(v[k] - v[k - 1]).max()), before

    smooth_jump, smooth_before = jump(smooth)
    abrupt_jump, _ = jump(abrupt)
    assert abrupt_jump > 0.1  # rad/s: a bare switch jumps
    assert smooth_jump < 0.2 * abrupt_jump  # the blended one does not
    assert smooth_jump < 20 * smooth_before + 1e-9
    errors = task_errors(smooth.robot, smooth.simulate(), smooth.stack)
    for name in ("contact:left_foot", "contact:right_foot"):
        assert np.abs(errors[name]).max() < 1e-4


def test_push_and_remove_change_the_stack_at_their_instant() -> None:
    content = {
        **BASE,
        "events": [
            {
                "at": 0.4,
                "push": {
                    "name": "left",
                    "kind": "position",
                    "frames": ["left_hand"],
                    "gain": 5.0,
                    "offset": [0.1, 0.0, 0.1],
                },
                "priority": 1,
            },
            {"at": 0.8, "remove": "left"},
        ],
    }
    sc = scenario_from_dict(content)
    left = hand_positions(sc, sc.simulate(), "left_hand")
    k_push, k_remove = round(0.4 / sc.dt), round(0.8 / sc.dt)
    rise = np.linalg.norm(left[k_remove] - left[k_push])
    assert rise > 0.05  # pushed: the left hand reaches
    assert np.linalg.norm(left[k_push] - left[0]) < 0.3 * rise  # before, only dragged
    # The initial stack is left as the file built it.
    assert [t.name for t in sc.stack.tasks][2:] == ["hand", "balance"]


def test_target_initial_sends_a_task_back_to_its_value_at_the_start() -> None:
    content = {**BASE, "duration": 2.5, "events": [{"at": 0.8, "set": "hand", "target": "initial"}]}
    sc = scenario_from_dict(content)
    p = hand_positions(sc, sc.simulate())
    assert np.linalg.norm(p[-1] - p[0]) < 0.01 * np.linalg.norm(p[round(0.8 / sc.dt)] - p[0]) + 1e-4


@pytest.mark.parametrize(
    ("events", "message"),
    [
        ([{"at": 0.5, "remove": "nothing"}], "no task named 'nothing'"),
        ([{"at": 2.0, "remove": "hand"}], "must lie inside the motion"),
        ([{"at": 0.5}], "exactly one of push, remove, set"),
        ([{"at": 0.5, "set": "hand"}], "at least one"),
        ([{"at": 0.5, "set": "hand", "gain": 500}], "gain x dt"),
        ([{"at": 0.5, "remove": "contact:left_foot"}], "contacts change by lift and land"),
        ([{"at": 0.5, "lift": "left_hand"}], "no contact 'contact:left_hand' to lift"),
        ([{"at": 0.5, "land": "left_foot"}], "was not lifted"),
        ([{"at": 0.5, "lift": "left_foot", "gain": 2}], "lift takes only a name"),
        ([{"at": 0.5, "lift": ["left_foot"]}], "'lift' must name a task"),
        ([{"at": 0.5, "push": {"name": "hand", "kind": "com", "gain": 1}}], "already has"),
        ([{"at": "soon", "remove": "hand"}], "'at' must be a time"),
        ("not a list", "'events' must be a list"),
    ],
)
def test_bad_events_are_refused_with_one_line(events, message) -> None:
    with pytest.raises(StackFileError, match=message) as info:
        scenario_from_dict({**BASE, "events": events})
    assert "\n" not in str(info.value)


def test_shipped_scheduled_examples_run_without_reaching_a_joint_limit() -> None:
    from taskrec.experiments.scheduled_scenarios import approaches_limit

    for name in ("reach_hold_return", "boxing_jab_jab_uppercut", "waiter"):
        sc = load_stack_file(STACKS / f"{name}.yaml")
        assert sc.events
        motion = sc.simulate()
        assert not approaches_limit(sc.robot, motion), name


def test_a_lifted_foot_moves_and_a_landed_one_stays_where_it_landed() -> None:
    step = {
        "name": "swing",
        "kind": "position",
        "frames": ["left_foot"],
        "gain": 8.0,
        "offset": [0.08, 0.0, 0.04],
    }
    content = {
        **BASE,
        "duration": 1.5,
        "tasks": [
            {
                "name": "balance",
                "kind": "com",
                "dims": [0, 1],
                "gain": 5.0,
                "target": [-0.01, -0.07],
            }
        ],
        "events": [
            {"at": 0.6, "lift": "left_foot"},
            {"at": 0.6, "push": step, "priority": 1},
            {"at": 1.0, "remove": "swing"},
            {"at": 1.0, "land": "left_foot"},
        ],
    }
    scenario = scenario_from_dict(content)
    motion = scenario.simulate(noisy=False)
    foot = hand_positions(scenario, motion, "left_foot")
    right = hand_positions(scenario, motion, "right_foot")
    lift, land = round(0.6 / 0.005), round(1.0 / 0.005)
    assert np.abs(foot[: lift + 1] - foot[0]).max() < 1e-4  # held until lifted
    assert np.linalg.norm(foot[land] - foot[0] - [0.08, 0.0, 0.04]) < 0.005  # swung
    assert np.abs(foot[land + 1 :] - foot[land + 1]).max() < 1e-3  # held where it landed
    assert np.abs(right - right[0]).max() < 1e-4  # the other foot never moved
    assert scenario.events[0].to_dict() == {"at": 0.6, "lift": "left_foot"}
