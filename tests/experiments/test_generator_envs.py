"""Generator environments (:mod:`taskrec.experiments.third_party.envs`) made once, even when
several benchmark workers ask for one at the same time."""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest

from taskrec.experiments.third_party import envs


def test_workers_asking_at_once_make_the_environment_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two threads need the same missing environment: one makes it while the other waits,
    then finds it ready; neither removes the other's half-made folder, and both get the same
    interpreter."""
    monkeypatch.setenv("TASKREC_GENERATOR_ENVS", str(tmp_path))
    made: list[Path] = []
    inside = [0, 0]  # now, most at once

    def slow_make(
        folder: Path, requirements: Sequence[str], constraints: Sequence[str], extra: Mapping
    ) -> None:
        inside[0] += 1
        inside[1] = max(inside)
        time.sleep(0.3)
        (folder / "bin").mkdir(parents=True)
        (folder / "bin" / "python").write_text("")
        made.append(folder)
        inside[0] -= 1

    monkeypatch.setattr(envs, "_make", slow_make)
    found: list[Path] = []

    def ask() -> None:
        found.append(envs.generator_python("fake", ["fake==1.0"], log=False))

    workers = [threading.Thread(target=ask) for _ in range(2)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    assert len(made) == 1 and inside[1] == 1
    assert found[0] == found[1] == made[0] / "bin" / "python"
    assert (made[0] / "ready").is_file()
