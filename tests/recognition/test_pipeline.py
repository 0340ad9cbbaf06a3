"""Recognition of simulated stacks end to end (:func:`taskrec.recognition.pipeline.recognize`)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from _recognition_cases import (
    FEET,
    look_alike_motions,
    moving_names,
    simulate_example,
    simulate_tasks,
)

import taskrec
from taskrec.errors import MotionError, StillMotionError, TaskrecError
from taskrec.experiments.scenarios import random_scenario, scenario_rng
from taskrec.motion import Motion


@pytest.fixture(scope="module")
def look_alike(talos: taskrec.Robot) -> dict[str, Motion]:
    return look_alike_motions(talos)


@pytest.mark.parametrize("noise", [0.0, 1e-3])
def test_the_look_alike_pair_is_told_apart(
    talos: taskrec.Robot, look_alike: dict[str, Motion], noise: float
) -> None:
    results = {}
    for name, motion in look_alike.items():
        if noise:
            motion = taskrec.add_encoder_noise(talos, motion, taskrec.EncoderNoise(noise, seed=5))
        results[name] = taskrec.recognize(talos, motion)
    assert moving_names(results["no_task"]) == {"position:right_hand"}
    assert moving_names(results["task"]) == {"position:right_hand", "position:left_hand"}
    for result in results.values():
        assert result.contacts == FEET and result.complete
    # After the right hand, the "task" motion keeps the left hand's share; the other almost nothing.
    rest = {
        name: r.remaining_motion[1 + [t.name for t in r.tasks].index("position:right_hand")]
        for name, r in results.items()
    }
    assert rest["task"] > 2 * rest["no_task"]


def test_gain_and_target_of_the_reaching_hand(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    result = taskrec.recognize(talos, look_alike["task"])
    right, left = result.task("position:right_hand"), result.task("position:left_hand")
    assert right.gain == pytest.approx(2.0, rel=0.01) and left.gain == pytest.approx(2.0, rel=0.01)
    np.testing.assert_allclose(left.target, [0.1638, 0.4143, 0.7909], atol=1e-3)
    assert right.score < 1e-4 and right.moving and right.priority == 1


def test_scale_test_finds_the_moving_tasks_the_holds_and_the_gazed_point(
    talos: taskrec.Robot,
) -> None:
    result = taskrec.recognize(talos, simulate_example(talos, "paper_scale_test.yaml"))
    assert result.contacts == ["left_foot"]
    assert moving_names(result) == {"gaze:head", "position:left_hand", "position:right_hand"}
    holds = {task.name for task in result.tasks if not task.moving}
    # The feet-distance task holds the free foot's position; the balance task holds the CoM.
    assert holds == {"com[xy]", "position:right_foot"}
    gaze = result.task("gaze:head")
    assert gaze.target is None and np.linalg.norm(np.subtract(gaze.point, [1.5, -0.4, 1.0])) < 0.02
    assert gaze.gain == pytest.approx(1.0, rel=0.01)
    assert result.remaining_motion[-1] < 1e-3
    assert [t.moving for t in result.tasks][:2] == [False, False]  # holds first


@pytest.mark.parametrize(
    ("entry", "name"),
    [
        ({"kind": "orientation", "frames": ["right_hand"], "offset": [0.2, 0.3, 0.0]}, None),
        (
            {
                "kind": "pose",
                "frames": ["left_hand"],
                "offset": {"translation": [0.1, 0.1, 0.1], "rotation": [0.0, 0.3, 0.1]},
            },
            None,
        ),
        (
            {"kind": "relative_position", "frames": ["left_hand", "right_hand"]}
            | {"offset": [0.0, 0.1, 0.1]},
            "relative_position:left_hand,right_hand",
        ),
        (
            {"kind": "posture", "joints": ["head_1_joint", "head_2_joint"], "offset": [0.2, -0.2]},
            "posture:neck",
        ),
    ],
)
def test_each_kind_is_recognized_with_its_gain_and_target(
    talos: taskrec.Robot, entry: dict[str, Any], name: str | None
) -> None:
    gain = 3.5
    motion = simulate_tasks(talos, [entry | {"gain": gain}])
    result = taskrec.recognize(talos, motion)
    expected = name or f"{entry['kind']}:{entry['frames'][0]}"
    assert moving_names(result) == {expected}
    task = result.task(expected)
    assert task.gain == pytest.approx(gain, rel=0.01)
    true_final = _final_value(talos, motion, task)
    if task.kind == "orientation":
        angle = np.linalg.norm(pin.log3(np.asarray(task.target).T @ true_final))
        assert angle < 0.02
    elif task.kind == "pose":
        assert np.linalg.norm(np.asarray(task.target["translation"]) - true_final) < 5e-3
    else:
        np.testing.assert_allclose(task.target, true_final, atol=5e-3)


def _final_value(robot: taskrec.Robot, motion: Motion, task: Any) -> Any:
    """The recognized feature's value at the end of a (converged) motion."""
    data = robot.compute_kinematics(motion.q[-1], robot.model.createData())
    if task.kind == "orientation":
        return data.oMf[robot.frame_id(task.frames[0])].rotation
    if task.kind == "pose":
        return data.oMf[robot.frame_id(task.frames[0])].translation
    if task.kind == "relative_position":
        a, b = (data.oMf[robot.frame_id(f)].translation for f in task.frames)
        return b - a
    return np.array(
        [motion.q[-1][robot.model.joints[robot.joint_id(j)].idx_q] for j in task.joints]
    )


def test_a_conflicting_lower_task_gets_the_lower_priority(talos: taskrec.Robot) -> None:
    hand = {"kind": "position", "frames": ["right_hand"], "gain": 3.0, "offset": [0.3, -0.1, 0.3]}
    elbow = {"kind": "position", "frames": ["right_elbow"], "gain": 1.0, "offset": [0, -0.25, 0]}
    for stack, first in (
        ([hand, elbow], "position:right_hand"),
        ([elbow, hand], "position:right_elbow"),
    ):
        result = taskrec.recognize(talos, simulate_tasks(talos, stack))
        assert moving_names(result) == {"position:right_hand", "position:right_elbow"}
        priorities = {task.name: task.priority for task in result.tasks}
        second = ({"position:right_hand", "position:right_elbow"} - {first}).pop()
        assert priorities[first] < priorities[second]
        lower = result.task(second)
        assert lower.estimate == "hierarchy"
        assert lower.gain == pytest.approx(
            3.0 if second == "position:right_hand" else 1.0, rel=0.02
        )


def test_com_hold_below_a_torso_task_is_a_hold(talos: taskrec.Robot) -> None:
    stack = [
        {"kind": "com", "dims": [0, 1], "gain": 1.0},
        {"kind": "orientation", "frames": ["torso"], "gain": 2.0, "offset": [0.0, 0.2, 0.0]},
    ]
    result = taskrec.recognize(talos, simulate_tasks(talos, stack))
    assert [(t.name, t.moving) for t in result.tasks] == [
        ("com[xy]", False),
        ("orientation:torso", True),
    ]
    assert result.task("com[xy]").gain is None


def test_a_damped_task_deep_in_the_stack_is_found_below_the_tasks_truly_above_it(
    talos: taskrec.Robot,
) -> None:
    # The torso's position, below the hands and the held postures, keeps singular values of
    # J P near 0.01 (both feet fixed): the controller damps it, so it is no exponential and it
    # follows the law only below the tasks truly above it, not below the gaze, which is lower
    # in the stack but explained by its own model and selected first. Dragged candidates
    # (an elbow, the head's position) explain the same joint motion without following the law.
    stack = [
        {
            "kind": "pose",
            "frames": ["left_hand"],
            "gain": 8.8,
            "offset": {"translation": [-0.01, 0.11, -0.11], "rotation": [-0.04, 0.21, 0.0]},
        },
        {
            "name": "torso",
            "kind": "posture",
            "joints": ["torso_1_joint", "torso_2_joint"],
            "gain": 0.7,
        },
        {
            "name": "neck",
            "kind": "posture",
            "joints": ["head_1_joint", "head_2_joint"],
            "gain": 3.8,
        },
        {"kind": "orientation", "frames": ["right_hand"], "gain": 3.9, "offset": [-0.05, 0, -0.3]},
        {"kind": "position", "frames": ["torso"], "gain": 9.5, "offset": [0.022, 0.019, 0.017]},
        {"kind": "gaze", "frames": ["head"], "gain": 1.0, "point": [1.36, 0.14, 1.71]},
    ]
    result = taskrec.recognize(talos, simulate_tasks(talos, stack, noise=1e-4))
    assert moving_names(result) == {
        "pose:left_hand",
        "orientation:right_hand",
        "position:torso",
        "gaze:head",
    }
    assert {t.name for t in result.tasks if not t.moving} == {"posture:torso", "posture:neck"}
    assert result.task("position:torso").gain == pytest.approx(9.5, rel=0.02)


def test_the_gaze_point_depth_follows_the_law_and_the_gaze_is_told_from_the_head_orientation(
    talos: taskrec.Robot,
) -> None:
    # At σ = 1e-3 the image-plane fit puts this gazed point (2.2 m away) at about 0.35 m, where
    # its Jacobian explains the head's motion so badly that the head's orientation wins; the
    # controller law's residual rejects such a near point.
    stack = [
        {
            "kind": "posture",
            "joints": ["torso_1_joint", "torso_2_joint"],
            "gain": 2.7,
            "offset": [0.18, -0.19],
        },
        {"kind": "gaze", "frames": ["head"], "gain": 5.7, "point": [2.14, -0.45, 1.74]},
        {"kind": "com", "dims": [0, 1], "gain": 1.0},
        {"kind": "orientation", "frames": ["torso"], "gain": 3.1, "offset": [0.015, -0.13, 0]},
    ]
    motion = simulate_tasks(talos, stack, duration=4.0)
    motion = taskrec.add_encoder_noise(talos, motion, taskrec.EncoderNoise(1e-3, seed=0))
    result = taskrec.recognize(talos, motion)
    assert moving_names(result) == {"posture:torso", "gaze:head", "orientation:torso"}
    data = talos.compute_kinematics(motion.q[-1], talos.model.createData())
    head = data.oMf[talos.frame_id("head")].translation
    assert np.linalg.norm(np.asarray(result.task("gaze:head").point) - head) > 1.0


@pytest.mark.parametrize(("index", "level"), [(11, 1), (45, 2)])
def test_another_gaze_depth_lets_simplification_drop_a_head_look_alike(
    talos: taskrec.Robot, index: int, level: int
) -> None:
    # Benchmark scenarios (seed 0) with the benchmark's noise: a gaze, and with it the head's
    # orientation, which explains what the gaze's loosely fitted depth leaves of the head's
    # motion. With the gaze's point at another depth on its line of sight (a variant), the
    # orientation is redundant and goes.
    scenario = random_scenario(talos, scenario_rng(0, index))
    seed = int(np.random.SeedSequence([0, index, level]).generate_state(1)[0])
    noise = taskrec.EncoderNoise(joints=(0.0, 1e-4, 1e-3)[level], seed=seed)
    result = taskrec.recognize(talos, taskrec.add_encoder_noise(talos, scenario.motion, noise))
    assert moving_names(result) == {entry["name"] for entry in scenario.moving_entries}


def test_a_hold_below_a_damped_task_is_a_hold_though_it_moves_a_little(
    talos: taskrec.Robot,
) -> None:
    # Benchmark scenario 15 (seed 0, no noise): the head's position holds its value below the
    # hand orientations, but the controller damps it (σ(J P) down to 0.09), so it drifts by a
    # fraction of a millimetre and comes back; the law's target is its initial value: a hold.
    scenario = random_scenario(talos, scenario_rng(0, 15))
    result = taskrec.recognize(talos, scenario.motion)
    assert moving_names(result) == {entry["name"] for entry in scenario.moving_entries}
    head = result.task("position:head")
    assert not head.moving and head.gain is None


def test_given_candidates_restrict_the_answer_and_say_when_they_fall_short(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    only_left = [{"kind": "position", "frames": ["left_hand"]}]
    result = taskrec.recognize(talos, look_alike["task"], candidates=only_left)
    assert [t.name for t in result.tasks] == ["position:left_hand"]
    assert not result.complete  # the right hand's motion is explained by no candidate


def test_a_motion_that_does_not_move_is_refused(talos: taskrec.Robot) -> None:
    q = np.tile(talos.posture(), (50, 1))
    with pytest.raises(StillMotionError, match="does not move"):
        taskrec.recognize(talos, Motion(np.arange(50) * 0.01, q, "talos", talos.joint_names))


def test_too_few_samples_are_refused(talos: taskrec.Robot, look_alike: dict[str, Motion]) -> None:
    m = look_alike["task"]
    short = Motion(m.t[:6], m.q[:6], m.robot, list(m.joint_names))
    with pytest.raises(MotionError, match="too few samples"):
        taskrec.recognize(talos, short)


def test_a_motion_of_another_robot_is_refused(look_alike: dict[str, Motion]) -> None:
    romeo = taskrec.load_robot("romeo")
    with pytest.raises(TaskrecError, match="motion is for robot 'talos', not 'romeo'"):
        taskrec.recognize(romeo, look_alike["task"])


def test_a_contact_that_moves_is_refused(
    talos: taskrec.Robot, look_alike: dict[str, Motion]
) -> None:
    with pytest.raises(MotionError, match="contact 'right_hand' moves"):
        taskrec.recognize(talos, look_alike["task"], contacts=["right_hand"])


def test_a_gaze_is_not_taken_for_the_neck_posture_it_moves(talos) -> None:
    # With the torso held upright a gaze moves only the neck joints, so the neck posture
    # explains the same motion (more of it, before the torso hold is selected); noise-free
    # only the gaze decays exactly as an exponential. A gaze pushed mid-sequence:
    from taskrec.experiments.scheduled_scenarios import random_scheduled

    drawn = random_scheduled(talos, np.random.default_rng([0, 3]))
    gaze_push, next_switch = drawn.switches[0], drawn.switches[1]
    assert drawn.content["events"][0]["push"]["kind"] == "gaze"
    m = drawn.motion
    i, j = round((gaze_push + 0.15) / m.dt), round(next_switch / m.dt)
    piece = Motion(m.t[i : j + 1], m.q[i : j + 1], m.robot, list(m.joint_names))
    result = taskrec.recognize(talos, piece, ["left_foot", "right_foot"])
    moving = [t.name for t in result.moving]
    assert "gaze:head" in moving
    assert "posture:neck" not in moving


def test_a_gaze_turning_the_neck_alone_is_not_taken_for_the_neck_posture(talos) -> None:
    """A gaze pushed while the torso is still: the neck posture explains the joint motion as
    well as the gaze with a torso hold, but the gaze's exponential fits far better; the still
    torso and CoM it needs are reported as holds."""
    from taskrec.experiments.scheduled_scenarios import random_scheduled

    drawn = random_scheduled(talos, np.random.default_rng([0, 5]))
    push = next(e for e in drawn.scenario.events if e.action == "push")
    assert push.entry["kind"] == "gaze"
    motion = drawn.motion
    first = round((push.time + 0.15) / motion.dt)
    end = next((s for s in drawn.switches if s > push.time), float(motion.t[-1]))
    last = round(end / motion.dt)
    piece = Motion(
        motion.t[first : last + 1], motion.q[first : last + 1], motion.robot, motion.joint_names
    )
    result = taskrec.recognize(talos, piece, ["left_foot", "right_foot"])
    assert moving_names(result) == {"gaze:head"}
    assert "orientation:torso" in {t.name for t in result.tasks if not t.moving}


def test_two_hands_are_not_reported_through_their_relative_position(talos) -> None:
    """A hand re-targeted while the other still converges: the relative position of the hands
    fits an exponential to the noise while the slowly converging hand only follows the law;
    the two hand positions explain the same motion and are simpler, so they are reported."""
    from taskrec.experiments.scheduled_scenarios import random_scheduled

    drawn = random_scheduled(talos, np.random.default_rng([0, 22]))
    motion = drawn.motion
    start, end = drawn.switches[1], drawn.switches[2]  # right hand re-targeted at ``start``
    first, last = round((start + 0.15) / motion.dt), round(end / motion.dt)
    piece = Motion(
        motion.t[first : last + 1], motion.q[first : last + 1], motion.robot, motion.joint_names
    )
    result = taskrec.recognize(talos, piece, ["left_foot", "right_foot"])
    assert moving_names(result) == {"position:left_hand", "position:right_hand"}
