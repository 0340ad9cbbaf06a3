"""The simulation's duration is bounded by default, and the bound is lifted by a flag."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from taskrec.apps.cli import main

STACK = {
    "robot": "talos",
    "dt": 0.01,
    "duration": 700.0,
    "contacts": ["left_foot", "right_foot"],
    "tasks": [
        {
            "name": "hand",
            "kind": "position",
            "frames": ["right_hand"],
            "gain": 2.0,
            "offset": [0.1, 0.0, 0.0],
        }
    ],
}


def test_a_long_simulation_is_refused_unless_asked_for(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stack = tmp_path / "long.yaml"
    stack.write_text(yaml.safe_dump(STACK))
    out = tmp_path / "m.npz"
    assert main(["simulate", str(stack), "--out", str(out), "--quiet"]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and "duration" in error[0] and "600" in error[0]
    assert main(["simulate", str(stack), "--out", str(out), "--max-duration", "inf"]) == 2
    assert "--max-duration must be a finite time" in capsys.readouterr().err
    short = {**STACK, "duration": 0.2}
    stack.write_text(yaml.safe_dump(short))
    assert main(["simulate", str(stack), "--out", str(out), "--quiet", "--max-duration", "1"]) == 0
    assert out.exists()
    stack.write_text(yaml.safe_dump({**STACK, "duration": 2.0}))
    assert (
        main(["simulate", str(stack), "--out", str(tmp_path / "n.npz"), "--max-duration", "1"]) == 2
    )
    assert "duration" in capsys.readouterr().err
