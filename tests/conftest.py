"""Shared fixtures: robots are loaded once per test session (loading a URDF takes ~0.1 s)."""

from __future__ import annotations

import pytest

from taskrec.robot import Robot
from taskrec.robots import load_robot


@pytest.fixture(scope="session")
def talos() -> Robot:
    return load_robot("talos")
