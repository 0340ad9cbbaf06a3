"""Fixtures of the human tests: the DeepMimic humanoid, the punch clip's analysis and its
imitation by Talos, each computed once per session (they need pybullet's clips)."""

from __future__ import annotations

import pytest

from taskrec.human.analysis import ClipAnalysis
from taskrec.human.imitation_result import ImitationResult
from taskrec.robot import Robot

PUNCH = "humanoid3d_punch"


@pytest.fixture(scope="session")
def humanoid() -> Robot:
    pytest.importorskip("pybullet")
    from taskrec.mocap import load_humanoid

    return load_humanoid()


@pytest.fixture(scope="session")
def punch(humanoid: Robot) -> ClipAnalysis:
    from taskrec.human.analysis import analyze_clip
    from taskrec.mocap import load_clip

    return analyze_clip(humanoid, load_clip(PUNCH), PUNCH)


@pytest.fixture(scope="session")
def imitation(humanoid: Robot, talos: Robot, punch: ClipAnalysis) -> ImitationResult:
    from taskrec.human.imitation import imitate
    from taskrec.mocap import load_clip

    return imitate(load_clip(PUNCH), humanoid, talos, analysis=punch, clip=PUNCH)
