"""The boxing corpus generator: reproducible, well-formed, Markov punch types, within limits
(:mod:`taskrec.experiments.boxing.corpus` and :mod:`taskrec.experiments.boxing.punches`)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from taskrec.control.stackfile import scenario_from_dict
from taskrec.errors import TaskrecError
from taskrec.experiments.boxing import (
    GUARD,
    GUARD_GAIN,
    PUNCH_GAIN,
    PUNCH_HAND,
    PUNCH_OFFSET,
    PUNCH_TRANSITIONS,
    PUNCHES,
    BoxingSettings,
    boxing_corpus,
    boxing_sequence,
    guard_points,
    label_of,
)
from taskrec.motion import Motion
from taskrec.robot import Robot, limit_margin, position_limits
from taskrec.sequence.training import estimate_transitions


def test_same_seed_same_corpus_and_sequences_do_not_depend_on_the_corpus_size() -> None:
    a = boxing_corpus(3, seed=5)
    b = boxing_corpus(3, seed=5)
    assert [s.stack for s in a] == [s.stack for s in b]
    assert [s.phases for s in a] == [s.phases for s in b]
    assert boxing_corpus(2, seed=5)[1].stack == a[1].stack
    assert boxing_corpus(3, seed=6)[0].stack != a[0].stack
    assert a[0].stack != a[1].stack


def test_phases_alternate_punch_and_guard_and_match_the_events(talos: Robot) -> None:
    settings = BoxingSettings(punches=5, jitter=0.03, dt=0.01)
    guard = guard_points(talos)
    for seq in boxing_corpus(4, seed=2, settings=settings):
        phases = seq.phases
        assert len(phases) == 1 + 2 * settings.punches
        assert phases[0].state == "guard:start" and phases[0].start == 0.0
        assert phases[-1].end == pytest.approx(seq.duration)
        for before, after in itertools.pairwise(phases):
            assert after.start == before.end
        for phase in phases:
            assert 0.5 - 0.006 <= phase.end - phase.start <= 0.8 + 0.006  # rounded to dt
        events = seq.stack["events"]
        assert [e["at"] for e in events] == [p.start for p in phases[1:]]
        for k in range(settings.punches):
            punch, back = phases[1 + 2 * k], phases[2 + 2 * k]
            assert punch.label in PUNCHES and punch.state == punch.label
            assert back.label == GUARD and back.state == f"guard:{punch.label}"
            assert label_of(back.state) == GUARD
            hand = PUNCH_HAND[punch.label]
            assert punch.hand == back.hand == hand
            hit, ret = events[2 * k], events[2 * k + 1]
            assert hit["set"] == ret["set"] == hand
            assert hit["gain"] == PUNCH_GAIN[punch.label] and ret["gain"] == GUARD_GAIN
            jitter = np.asarray(hit["target"]) - guard[hand] - np.asarray(PUNCH_OFFSET[punch.label])
            assert np.all(np.abs(jitter) <= 0.03 + 1e-12)
            np.testing.assert_allclose(ret["target"], guard[hand])
        scenario_from_dict(seq.stack)  # a valid stack file


def test_punch_types_follow_the_documented_markov_chain() -> None:
    corpus = boxing_corpus(200, seed=11, settings=BoxingSettings(punches=12))
    punches = [[p.label for p in seq.phases[1::2]] for seq in corpus]
    states, _, matrix = estimate_transitions(punches, PUNCHES, prior=1e-9)
    assert states == list(PUNCHES)
    # 200 x 11 = 2200 transitions, ~550 per row: a standard error <= 0.022 per entry.
    np.testing.assert_allclose(matrix, np.asarray(PUNCH_TRANSITIONS), atol=0.07)


#: Jitter corners tried for each punch: always forward (+x), the direction that pitches the
#: torso back and rolls the shoulder, with every sign of y and z.
CORNERS = ((1, 1, 1), (1, -1, 1), (1, 1, -1), (1, -1, -1))


@pytest.mark.parametrize("punch", PUNCHES)
def test_every_punch_at_its_largest_jitter_stays_off_the_joint_limits(
    talos: Robot, punch: str
) -> None:
    """Each punch type thrown 4 times with its target at a corner of the jitter box, each phase
    long enough to converge (0.8 s), keeps every joint at least 0.02 rad from its limits (the
    torso pitch comes closest, ~0.07 rad)."""
    only = tuple(float(p == punch) for p in PUNCHES)
    settings = BoxingSettings(
        punches=len(CORNERS),
        phase_range=(0.8, 0.8),
        start=only,
        transitions=(only,) * len(PUNCHES),
    )
    seq = boxing_sequence(3, settings, talos)
    assert {p.label for p in seq.phases} == {punch, GUARD}
    hand = PUNCH_HAND[punch]
    nominal = guard_points(talos)[hand] + np.asarray(PUNCH_OFFSET[punch])
    for event, corner in zip(seq.stack["events"][::2], CORNERS, strict=True):
        event["target"] = (nominal + settings.jitter * np.asarray(corner)).tolist()
    robot, motion, _ = seq.simulate()
    assert limit_margin(robot.model, motion.q) > 0.02


def test_limit_margin_sees_a_joint_on_its_limit(talos: Robot) -> None:
    lo, _hi = position_limits(talos.model)
    q0 = talos.posture("half_sitting")
    i = talos.model.joints[talos.model.getJointId("torso_2_joint")].idx_q
    q = np.repeat(q0[None], 3, axis=0)
    q[2, i] = lo[i]
    motion = Motion(np.array([0.0, 0.01, 0.02]), q, talos.name, talos.joint_names)
    assert limit_margin(talos.model, motion.q) == 0.0
    still = Motion(motion.t, np.repeat(q0[None], 3, axis=0), talos.name, motion.joint_names)
    assert (
        0.0 < limit_margin(talos.model, still.q) < np.inf
    )  # grippers (closed on a limit) left out


@pytest.mark.parametrize(
    "settings",
    [
        BoxingSettings(punches=0),
        BoxingSettings(phase_range=(0.8, 0.5)),
        BoxingSettings(jitter=-0.01),
        BoxingSettings(start=(1.0, 0.0, 0.0)),
        BoxingSettings(transitions=((0.5, 0.5, 0.0, 0.1),) * 4),
    ],
)
def test_bad_settings_are_one_line_errors(talos: Robot, settings: BoxingSettings) -> None:
    with pytest.raises(TaskrecError) as info:
        boxing_sequence(0, settings, talos)
    assert "\n" not in str(info.value)


def test_an_empty_corpus_is_refused() -> None:
    with pytest.raises(TaskrecError, match="at least one sequence"):
        boxing_corpus(0)
