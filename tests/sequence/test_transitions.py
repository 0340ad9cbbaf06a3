"""The transition model: Viterbi, the outlier component, fitting, JSON, and the boxing corpus."""

from __future__ import annotations

import itertools
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from taskrec.errors import TaskrecError
from taskrec.experiments.boxing import BoxingSettings, boxing_accuracy
from taskrec.sequence.transitions import TransitionModel, load_model, save_model


def _toy_model(outlier: float = 0.0) -> TransitionModel:
    """Three states on a line of 1-D descriptors; a→b→c→a is likely, the rest is not."""
    return TransitionModel(
        states=["a", "b", "c"],
        start=np.array([0.8, 0.1, 0.1]),
        transitions=np.array([[0.05, 0.9, 0.05], [0.05, 0.05, 0.9], [0.9, 0.05, 0.05]]),
        means=np.array([[0.0], [1.0], [2.0]]),
        variances=np.array([[0.25], [0.25], [0.25]]),
        frequencies=np.array([1 / 3, 1 / 3, 1 / 3]),
        features=["x"],
        outlier=outlier,
    )


@pytest.mark.parametrize("outlier", [0.0, 0.05])
def test_viterbi_is_the_most_probable_path(outlier: float) -> None:
    """hmmlearn's decoding with our parameters equals a brute-force search over all paths, and
    uses the transitions: 0.45 (closer to a than to b) after a is read as b. With an outlier
    component hmmlearn's GMMHMM is used, and must agree with :meth:`log_likelihood` too."""
    model = _toy_model(outlier)
    x = np.array([[0.1], [0.45], [1.9], [0.2], [1.4]])
    loglik = model.log_likelihood(x)
    best, best_score = None, -np.inf
    for path in itertools.product(range(3), repeat=len(x)):
        score = np.log(model.start[path[0]]) + loglik[0, path[0]]
        for k in range(1, len(x)):
            score += np.log(model.transitions[path[k - 1], path[k]]) + loglik[k, path[k]]
        if score > best_score:
            best, best_score = path, score
    assert best is not None
    labels, log_prob = model.decode(x)
    assert labels == [model.states[i] for i in best]
    assert log_prob == pytest.approx(best_score)
    assert labels == ["a", "b", "c", "a", "b"]
    assert model.classify(x) == ["a", "a", "c", "a", "b"]  # alone, 0.45 is an a
    assert model.predict(x) == labels


def test_the_outlier_component_stops_a_loose_coordinate_from_deciding() -> None:
    """x says a; y is far off for both states, and b is looser in y. Under tight Gaussians b
    wins on y alone; with the broad component both are outliers and x decides."""
    states, start = ["a", "b"], np.array([0.5, 0.5])
    args = {
        "transitions": np.full((2, 2), 0.5),
        "means": np.array([[0.0, 0.0], [1.0, 0.0]]),
        "variances": np.array([[1e-4, 1e-4], [1e-4, 1e-2]]),
        "frequencies": start,
        "features": ["x", "y"],
    }
    x = np.array([[0.05, 2.0]])
    assert TransitionModel(states, start, outlier=0.0, **args).classify(x) == ["b"]
    assert TransitionModel(states, start, outlier=0.01, **args).classify(x) == ["a"]
    assert TransitionModel(states, start, outlier=0.01, **args).predict(x) == ["a"]
    with pytest.raises(TaskrecError, match="outlier"):
        TransitionModel(states, start, outlier=1.0, **args)


def test_fit_recovers_means_variances_and_floors_the_variance() -> None:
    rng = np.random.default_rng(0)
    xa = rng.normal([0.0, 1.0], [0.1, 0.2], size=(400, 2))
    xb = np.tile([3.0, 3.0], (100, 1))  # never varies: floored
    x = np.concatenate([xa, xb])
    states = ["a"] * 400 + ["b"] * 100
    model = TransitionModel.fit([x[:250], x[250:]], [states[:250], states[250:]], ["u", "v"])
    assert model.states == ["a", "b"]
    np.testing.assert_allclose(model.means[0], [0.0, 1.0], atol=0.03)
    np.testing.assert_allclose(np.sqrt(model.variances[0]), [0.1, 0.2], rtol=0.1)
    np.testing.assert_allclose(model.means[1], [3.0, 3.0])
    np.testing.assert_allclose(model.variances[1], [1e-4, 1e-4])
    np.testing.assert_allclose(model.frequencies, [0.8, 0.2])
    np.testing.assert_allclose(model.start, [1.0, 0.0], atol=0.01)  # both sequences start in a
    assert model.features == ["u", "v"]


def test_fit_refuses_inconsistent_input() -> None:
    with pytest.raises(TaskrecError, match="at least one"):
        TransitionModel.fit([], [])
    with pytest.raises(TaskrecError, match="2 descriptors for 3 states"):
        TransitionModel.fit([np.zeros((2, 1))], [["a", "b", "c"]])
    with pytest.raises(TaskrecError, match="different sizes"):
        TransitionModel.fit([np.zeros((1, 1)), np.zeros((1, 2))], [["a"], ["b"]])
    model = _toy_model()
    with pytest.raises(TaskrecError, match="shape"):
        model.decode(np.zeros((3, 2)))
    with pytest.raises(TaskrecError, match="no segments"):
        model.decode(np.zeros((0, 1)))


def test_json_round_trip_and_bad_files(tmp_path: Path) -> None:
    model = _toy_model(outlier=0.02)
    path = save_model(model, tmp_path / "model.json")
    content = json.loads(path.read_text())  # plain JSON, no pickle
    assert content["states"] == ["a", "b", "c"] and isinstance(content["means"], list)
    loaded = load_model(path)
    x = np.array([[0.1], [0.5], [1.9]])
    assert loaded.decode(x) == model.decode(x)
    np.testing.assert_array_equal(loaded.transitions, model.transitions)
    assert (loaded.outlier, loaded.outlier_std) == (0.02, model.outlier_std)
    with pytest.raises(TaskrecError, match="exists"):
        save_model(model, path)

    bad = {
        "missing.json": None,
        "garbage.json": "{not json",
        "other.json": json.dumps({"segments": []}),
        "shape.json": json.dumps({**content, "start": [1.0, 0.0]}),
        "probs.json": json.dumps({**content, "start": [0.5, 0.5, 0.5]}),
        "values.json": json.dumps({**content, "means": [["x"], [1], [2]]}),
    }
    for name, text in bad.items():
        if text is not None:
            (tmp_path / name).write_text(text)
        with pytest.raises(TaskrecError) as info:
            load_model(tmp_path / name)
        assert "\n" not in str(info.value) and name in str(info.value)


def test_boxing_end_to_end_held_out_labels(tmp_path: Path) -> None:
    """Train on 4 noise-free sequences of 3 punches, label 2 held-out ones (dt = 10 ms,
    ~25 s): at least 95 % of the held-out segments get their true label, and the saved model
    labels the same."""
    result = boxing_accuracy(4, 2, sigma=0.0, seed=0, settings=BoxingSettings(punches=3))
    assert result["unseen_states"] == 0  # seed 0: every held-out state is in the training set
    assert result["segments"] == result["phases"] == 14
    assert result["accuracy"] >= 0.95
    assert result["state_accuracy"] >= 0.95
    model = TransitionModel.from_dict(result["model"])
    assert set(model.states) == {
        "guard:start",
        *(f"guard:{p}" for p in ("jab", "cross", "hook", "uppercut")),
        "jab",
        "cross",
        "hook",
        "uppercut",
    }
    loaded = load_model(save_model(model, tmp_path / "boxing.json"))
    x = np.asarray(model.means)
    assert loaded.predict(x) == model.predict(x)
    assert model.classify(x) == model.states  # each state's mean is its own best match


def test_chains_give_the_transitions_and_must_use_known_states() -> None:
    x = [np.array([[0.0], [1.0], [1.1]])]
    split = [["a", "b", "b"]]  # a segmentation that split b in two
    model = TransitionModel.fit(x, split, prior=1e-9, chains=[["a", "b", "a"]])
    np.testing.assert_allclose(model.transitions, [[0, 1], [1, 0]], atol=1e-8)
    np.testing.assert_allclose(model.means[:, 0], [0.0, 1.05])  # emissions: the segments
    default = TransitionModel.fit(x, split, prior=1e-9)
    np.testing.assert_allclose(default.transitions[1], [0, 1], atol=1e-8)  # b→b
    with pytest.raises(TaskrecError, match="unknown state 'c'"):
        TransitionModel.fit(x, split, chains=[["a", "c"]])


def test_decoding_without_hmmlearn_is_a_one_line_error_naming_the_extra(monkeypatch) -> None:
    model = _toy_model()
    monkeypatch.setitem(sys.modules, "hmmlearn", None)
    monkeypatch.setitem(sys.modules, "hmmlearn.hmm", None)
    with pytest.raises(TaskrecError, match=r"pip install 'taskrec\[sequence\]'") as info:
        model.decode(np.zeros((2, model.means.shape[1])))
    assert "\n" not in str(info.value)
    # Labelling each segment alone needs no hmmlearn.
    assert len(model.classify(np.zeros((2, model.means.shape[1])))) == 2
