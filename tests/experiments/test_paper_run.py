"""The paper's experiments run end to end into figures and a summary (short motions)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib.image as mpimg
import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.experiments.paper import FIGURES, SUMMARY, run_paper

#: Share of the stack files' durations the test simulates (keeps the test to a few seconds).
SHORT = 0.3


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out_dir = tmp_path_factory.mktemp("paper") / "figures"
    return out_dir, run_paper(out_dir, noise=1e-3, seed=0, duration_scale=SHORT)


def test_every_figure_is_a_non_trivial_image(paper_run: tuple[Path, dict[str, Any]]) -> None:
    out_dir, _ = paper_run
    for name in FIGURES:
        image = mpimg.imread(out_dir / name)
        assert image.ndim == 3 and image.shape[2] in (3, 4), name
        assert image.shape[0] > 300 and image.shape[1] > 500, name
        rgb = image[:, :, :3]
        assert float(rgb.std()) > 0.02, f"{name} is almost blank"
        assert float(rgb.min()) < 0.3, f"{name} has no dark ink (labels, curves)"


def test_summary_parses_and_matches_the_returned_dict(
    paper_run: tuple[Path, dict[str, Any]],
) -> None:
    out_dir, summary = paper_run
    written = json.loads((out_dir / SUMMARY).read_text(encoding="utf-8"))
    assert written == json.loads(json.dumps(summary))
    assert written["noise_joints_rad"] == 1e-3 and written["seed"] == 0
    assert written["figures"] == list(FIGURES)
    assert set(written["experiments"]) == {"no_task", "task", "scale_test"}


def test_the_look_alike_pair_is_told_apart(paper_run: tuple[Path, dict[str, Any]]) -> None:
    _, summary = paper_run
    pair = summary["look_alike_pair"]
    assert pair["told_apart"] is True
    assert pair["left_hand_tasks_in_task_motion"]
    assert pair["left_hand_tasks_in_no_task_motion"] == []
    # The two left-hand paths end at the same point: the motions look alike.
    assert pair["left_hand_paths_largest_gap_m"] < pair["left_hand_travel_m"]


def test_the_task_motion_keeps_clearly_more_motion_after_the_right_hand(
    paper_run: tuple[Path, dict[str, Any]],
) -> None:
    _, summary = paper_run
    remaining = summary["look_alike_pair"]["remaining_after_right_hand"]
    assert remaining["noise_free"]["no_task"] < 1e-3
    assert remaining["noise_free"]["task"] > 10 * remaining["noise_free"]["no_task"]
    assert remaining["noisy"]["task"] > 2 * remaining["noisy"]["no_task"]


def test_fits_good_for_the_controlled_hands_and_poor_for_the_dragged_one(
    paper_run: tuple[Path, dict[str, Any]],
) -> None:
    _, summary = paper_run
    fits = summary["fits"]
    assert fits["right_hand"]["r2"] > 0.999
    assert fits["left_hand_scale_test"]["r2"] > 0.999
    assert fits["left_hand"]["r2"] < 0.98
    left = fits["left_hand"]
    assert left["residual_rms_early_m"] > 3 * left["encoder_noise_rms_m"]
    right = fits["right_hand"]
    assert right["residual_rms_early_m"] < 1.5 * right["encoder_noise_rms_m"]


def test_successive_projections_match_recognition_and_reach_the_noise(
    paper_run: tuple[Path, dict[str, Any]],
) -> None:
    _, summary = paper_run
    scale = summary["experiments"]["scale_test"]
    shares = summary["scale_test_successive_projections"]["shares"]
    assert len(shares) == len(scale["recognized_tasks"]) + 1
    # Fig. 7 follows the selection order, the result its priority order: same ends. Fig. 7
    # integrates over every sample, recognition over its decision grid (50 ms): the two
    # estimates of the same shares agree to a fraction of a percent of the motion.
    ends = [scale["remaining_motion"][0], scale["remaining_motion"][-1]]
    np.testing.assert_allclose([shares[0], shares[-1]], ends, atol=2.5e-3)
    assert shares[-1] <= scale["stop"]["threshold"]
    assert np.all(np.diff(shares) <= 1e-9)


def test_a_second_run_into_the_same_folder_is_refused(
    paper_run: tuple[Path, dict[str, Any]],
) -> None:
    out_dir, _ = paper_run
    before = {name: (out_dir / name).read_bytes() for name in (*FIGURES, SUMMARY)}
    with pytest.raises(TaskrecError, match="exists"):
        run_paper(out_dir, duration_scale=SHORT)
    assert {name: (out_dir / name).read_bytes() for name in before} == before


def test_a_bad_duration_scale_is_refused(tmp_path: Path) -> None:
    with pytest.raises(TaskrecError, match="duration_scale"):
        run_paper(tmp_path / "out", duration_scale=0.0)
    assert not (tmp_path / "out").exists()
