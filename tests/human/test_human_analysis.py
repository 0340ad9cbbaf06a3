"""A whole clip's analysis: every movement in one episode, and which movements are reaches."""

from __future__ import annotations

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.episodes import hand_candidate


def test_every_movement_belongs_to_the_episode_that_covers_it(punch: ClipAnalysis) -> None:
    assert sorted(punch.episode_of) == list(range(len(punch.segments)))
    assert len(punch.fits) == len(punch.segments)
    for k, e in punch.episode_of.items():
        episode, seg = punch.episodes[e], punch.segments[k]
        assert k in episode.segments
        assert episode.start <= seg.start and seg.stop <= episode.stop
    assert [s.start for s in punch.segments] == sorted(s.start for s in punch.segments)


def test_a_reaching_segment_is_one_whose_hand_is_its_episodes_task(punch: ClipAnalysis) -> None:
    reaching = punch.reaching_segments()
    for k, seg in enumerate(punch.segments):
        task = punch.episodes[punch.episode_of[k]].task
        assert (k in reaching) == (task == hand_candidate(seg.hand)) == punch.is_reaching(k)
    assert len(punch.episodes) == 2 and punch.seconds > 0
