"""Property-based hostile input: valid files of every format, mutated by hypothesis, are either
read or refused with one :class:`~taskrec.errors.TaskrecError`, never another exception.

The valid files are a stack file, a candidate file, a settings file, a result JSON and a motion
CSV and ``.npz`` (the texts of :mod:`_text_formats`, a motion simulated from its stack). The
mutations are byte-level (bits flipped, the file cut short, random bytes inserted) and, for the
structured formats, a field's value replaced by one of another type, an extreme number, or a
deep structure. Each mutated file is read through the library's reader and through
``taskrec.apps.cli.main`` for one verb that reads it: the command exits 0, or 2 with exactly
one stderr line ``taskrec: error: ...``.

The runs are derandomized (the same examples on every run) and sized so that the whole file
takes well under a minute on one core.
"""

from __future__ import annotations

import io
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from _text_formats import CANDIDATES_TEXT, RESULT_TEXT, SETTINGS_TEXT, STACK, STACK_TEXT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from taskrec.apps import cli
from taskrec.apps.commands import simulate as simulate_command
from taskrec.control.stackfile import load_stack_file, scenario_from_dict
from taskrec.errors import TaskrecError
from taskrec.importers.load import load_motion
from taskrec.motion import save_motion
from taskrec.recognition.candidates import load_candidates
from taskrec.recognition.result import load_result
from taskrec.recognition.settings import load_settings
from taskrec.robot import Robot

PREFIX = "taskrec: error: "
#: Most control steps a mutated stack file is simulated for by ``taskrec simulate`` here (a
#: longer one is read and checked, not run: the run's length is bounded by design elsewhere).
MAX_RUN_STEPS = 2000


def _profile(examples: int) -> Callable[[Any], Any]:
    """Hypothesis settings of one property: ``examples`` examples, the same on every run."""
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


# --- mutations ---------------------------------------------------------------------------------


def byte_mutations(valid: bytes) -> st.SearchStrategy[bytes]:
    """``valid`` with bits flipped, cut short, or with random bytes inserted."""
    size = len(valid)

    def flipped(changes: list[tuple[int, int]]) -> bytes:
        data = bytearray(valid)
        for index, mask in changes:
            data[index % size] ^= mask
        return bytes(data)

    flips = st.lists(
        st.tuples(st.integers(0, size - 1), st.integers(1, 255)), min_size=1, max_size=4
    )
    cut = st.integers(0, size - 1).map(lambda n: valid[:n])
    inserted = st.tuples(st.integers(0, size), st.binary(min_size=1, max_size=24)).map(
        lambda pair: valid[: pair[0]] + pair[1] + valid[pair[0] :]
    )
    return st.one_of(flips.map(flipped), cut, inserted)


def _nested(depth: int) -> Any:
    """A list nested ``depth`` deep around one number."""
    value: Any = 1.0
    for _ in range(depth):
        value = [value]
    return value


LEAVES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(),
    st.text(max_size=12),
    st.sampled_from([0, -1, 1e308, -1e308, 5e-324, 1e-300, 10**30, "1e309", "", "x" * 300]),
)
#: Values a field is replaced by: other types, extremes, containers, deep structures.
HOSTILE = st.one_of(
    LEAVES,
    st.recursive(
        LEAVES,
        lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner),
        max_leaves=12,
    ),
    st.integers(1, 130).map(_nested),
)


def _paths(content: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every path to a value inside ``content`` (keys and indices), the root's ``()`` first."""
    yield prefix
    if isinstance(content, dict):
        for key, value in content.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(content, list):
        for index, value in enumerate(content):
            yield from _paths(value, (*prefix, index))


def _replaced(content: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of ``content`` with the value at ``path`` replaced by ``value``."""
    if not path:
        return value
    copy = dict(content) if isinstance(content, dict) else list(content)
    copy[path[0]] = _replaced(content[path[0]], path[1:], value)
    return copy


def field_mutations(content: Any, dump: Callable[[Any], str]) -> st.SearchStrategy[bytes]:
    """The text of ``content`` with one field's value replaced by a :data:`HOSTILE` one."""
    paths = list(_paths(content))
    return st.tuples(st.sampled_from(paths), HOSTILE).map(
        lambda pair: dump(_replaced(content, pair[0], pair[1])).encode("utf-8")
    )


def _yaml(content: Any) -> str:
    return yaml.safe_dump(content, sort_keys=False)


def _json(content: Any) -> str:
    return json.dumps(content)


# --- the formats -------------------------------------------------------------------------------


@dataclass
class Inputs:
    """The valid files and where the mutated ones are written."""

    robot: Robot
    motion_npz: Path
    motion_csv: Path
    folder: Path


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Inputs]:
    folder = tmp_path_factory.mktemp("properties")
    scenario = scenario_from_dict(STACK)
    motion = scenario.simulate(noisy=False)
    npz = save_motion(motion, folder / "valid.npz", robot=scenario.robot)
    csv = save_motion(motion, folder / "valid.csv", robot=scenario.robot)
    run = simulate_command.run_scenario

    def bounded_run(scenario: Any, out: Path, *args: Any, **kwargs: Any) -> None:
        if scenario.duration / scenario.dt <= MAX_RUN_STEPS:
            run(scenario, out, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(simulate_command, "run_scenario", bounded_run)
        yield Inputs(scenario.robot, npz, csv, folder)


def _write(inputs: Inputs, name: str, content: bytes) -> Path:
    path = inputs.folder / name
    path.write_bytes(content)
    return path


def _read_or_refuse(read: Callable[[], object]) -> None:
    """``read()`` succeeds or raises one :class:`TaskrecError` of one line."""
    try:
        read()
    except TaskrecError as exc:
        message = str(exc)
        assert message and "\n" not in message, message[:500]


def _command_reads_or_refuses(
    argv: list[str], out: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``taskrec <argv>`` exits 0, or 2 with exactly one stderr line ``taskrec: error: ...``."""
    capsys.readouterr()
    code = cli.main(argv)
    err = capsys.readouterr().err
    out.unlink(missing_ok=True)
    assert "Traceback" not in err, err[:2000]
    if code == 0:
        assert all(line.startswith("taskrec: warning: ") for line in err.splitlines()), err[:2000]
    else:
        assert code == 2, err[:2000]
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith(PREFIX), err[:2000]


# --- stack files -------------------------------------------------------------------------------

STACK_MUTATIONS = st.one_of(
    byte_mutations(STACK_TEXT.encode()), field_mutations(yaml.safe_load(STACK_TEXT), _yaml)
)


@_profile(300)
@given(content=STACK_MUTATIONS)
def test_a_mutated_stack_file_is_read_or_refused(inputs: Inputs, content: bytes) -> None:
    path = _write(inputs, "stack.yaml", content)
    _read_or_refuse(lambda: load_stack_file(path))


@_profile(100)
@given(content=STACK_MUTATIONS)
def test_simulate_reads_or_refuses_a_mutated_stack_file(
    inputs: Inputs, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(inputs, "stack.yaml", content)
    out = inputs.folder / "simulated.npz"
    _command_reads_or_refuses(["simulate", str(path), "--out", str(out), "--quiet"], out, capsys)


# --- candidate and settings files --------------------------------------------------------------

CANDIDATE_MUTATIONS = st.one_of(
    byte_mutations(CANDIDATES_TEXT.encode()),
    field_mutations(yaml.safe_load(CANDIDATES_TEXT), _yaml),
)
SETTINGS_MUTATIONS = st.one_of(
    byte_mutations(SETTINGS_TEXT.encode()), field_mutations(yaml.safe_load(SETTINGS_TEXT), _yaml)
)


@_profile(300)
@given(content=CANDIDATE_MUTATIONS)
def test_a_mutated_candidate_file_is_read_or_refused(inputs: Inputs, content: bytes) -> None:
    path = _write(inputs, "candidates.yaml", content)
    _read_or_refuse(lambda: load_candidates(path, inputs.robot))


@_profile(300)
@given(content=SETTINGS_MUTATIONS)
def test_a_mutated_settings_file_is_read_or_refused(inputs: Inputs, content: bytes) -> None:
    path = _write(inputs, "settings.yaml", content)
    _read_or_refuse(lambda: load_settings(path))


def _recognize(inputs: Inputs, option: str, path: Path, out: Path) -> list[str]:
    motion = str(inputs.motion_npz)
    return ["recognize", motion, option, str(path), "--json", str(out), "--quiet"]


@_profile(100)
@given(content=CANDIDATE_MUTATIONS)
def test_recognize_reads_or_refuses_a_mutated_candidate_file(
    inputs: Inputs, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(inputs, "candidates.yaml", content)
    out = inputs.folder / "result.json"
    _command_reads_or_refuses(_recognize(inputs, "--candidates", path, out), out, capsys)


@_profile(100)
@given(content=SETTINGS_MUTATIONS)
def test_recognize_reads_or_refuses_a_mutated_settings_file(
    inputs: Inputs, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(inputs, "settings.yaml", content)
    out = inputs.folder / "result.json"
    _command_reads_or_refuses(_recognize(inputs, "--settings", path, out), out, capsys)


# --- result files ------------------------------------------------------------------------------

RESULT_MUTATIONS = st.one_of(
    byte_mutations(RESULT_TEXT.encode()), field_mutations(json.loads(RESULT_TEXT), _json)
)


@_profile(400)
@given(content=RESULT_MUTATIONS)
def test_a_mutated_result_file_is_read_or_refused(inputs: Inputs, content: bytes) -> None:
    path = _write(inputs, "result.json", content)
    _read_or_refuse(lambda: load_result(path))


@_profile(100)
@given(content=RESULT_MUTATIONS)
def test_replay_reads_or_refuses_a_mutated_result_file(
    inputs: Inputs, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(inputs, "result.json", content)
    out = inputs.folder / "replayed.npz"
    argv = ["replay", str(path), "--motion", str(inputs.motion_npz), "--out", str(out), "--quiet"]
    _command_reads_or_refuses(argv, out, capsys)


# --- motion files ------------------------------------------------------------------------------

#: Tokens a CSV cell is replaced by: not numbers, extremes, separators.
CELLS = st.one_of(
    st.sampled_from(["", "nan", "inf", "-inf", "1e309", "1e6", "-1e6", "abc", "0x10", ",", '"']),
    st.text(max_size=10),
    st.floats().map(repr),
)


def csv_mutations(valid: str) -> st.SearchStrategy[bytes]:
    """``valid`` (a motion CSV) with bytes mutated, or one cell of its table replaced."""
    lines = valid.splitlines()
    first = next(i for i, line in enumerate(lines) if not line.startswith("#"))

    def replaced(choice: tuple[int, int, str]) -> bytes:
        row, column, cell = choice
        index = first + row % (len(lines) - first)
        cells = lines[index].split(",")
        cells[column % len(cells)] = cell
        edited = [*lines[:index], ",".join(cells), *lines[index + 1 :]]
        return ("\n".join(edited) + "\n").encode("utf-8", "surrogatepass")

    cells = st.tuples(st.integers(0, 10**6), st.integers(0, 10**6), CELLS).map(replaced)
    return st.one_of(byte_mutations(valid.encode()), cells)


def _members(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as archive:
        return {name: archive[name] for name in archive.files}


#: Arrays an ``.npz`` member is replaced by: other dtypes and shapes, extremes, objects.
ARRAYS = st.one_of(
    hnp.arrays(
        st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.complex128, "<U4", "S3"]),
        hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
    ),
    st.sampled_from(
        [
            np.array([None, 1], dtype=object),
            np.full((31, 39), 1e6),
            np.full((31, 39), np.nan),
            np.zeros((0, 39)),
            np.arange(31.0)[::-1].copy(),
            np.array("romeo"),
        ]
    ),
)


def npz_mutations(valid: Path) -> st.SearchStrategy[bytes]:
    """The ``.npz`` at ``valid`` with bytes mutated, or a member replaced or left out."""
    members = _members(valid)

    def replaced(choice: tuple[str, np.ndarray | None]) -> bytes:
        name, array = choice
        changed = {k: v for k, v in members.items() if k != name}
        if array is not None:
            changed[name] = array
        buffer = io.BytesIO()
        np.savez(buffer, **changed)  # type: ignore[arg-type]
        return buffer.getvalue()

    arrays = st.tuples(st.sampled_from(sorted(members)), st.none() | ARRAYS).map(replaced)
    return st.one_of(byte_mutations(valid.read_bytes()), arrays)


def _motion_mutations(data: st.DataObject, inputs: Inputs, suffix: str) -> Path:
    """A mutated motion file of ``suffix`` (``.csv`` or ``.npz``), written."""
    if suffix == ".csv":
        strategy = csv_mutations(inputs.motion_csv.read_text())
    else:
        strategy = npz_mutations(inputs.motion_npz)
    return _write(inputs, f"motion{suffix}", data.draw(strategy))


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@_profile(250)
@given(data=st.data())
def test_a_mutated_motion_file_is_read_or_refused(
    inputs: Inputs, suffix: str, data: st.DataObject
) -> None:
    path = _motion_mutations(data, inputs, suffix)
    _read_or_refuse(lambda: load_motion(path))


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@_profile(100)
@given(data=st.data())
def test_info_reads_or_refuses_a_mutated_motion_file(
    inputs: Inputs, suffix: str, data: st.DataObject, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _motion_mutations(data, inputs, suffix)
    _command_reads_or_refuses(["info", str(path)], inputs.folder / "none", capsys)


def test_the_valid_files_are_read(inputs: Inputs, tmp_path: Path) -> None:
    """Before any mutation every file is read (the properties do not hold by refusing all)."""
    for name, text in [
        ("s.yaml", STACK_TEXT),
        ("c.yaml", CANDIDATES_TEXT),
        ("r.json", RESULT_TEXT),
    ]:
        (tmp_path / name).write_text(text)
    (tmp_path / "settings.yaml").write_text(SETTINGS_TEXT)
    assert load_stack_file(tmp_path / "s.yaml").dt == STACK["dt"]
    assert len(load_candidates(tmp_path / "c.yaml", inputs.robot)) == 3
    assert load_settings(tmp_path / "settings.yaml").significance == 3.0
    assert load_result(tmp_path / "r.json").robot == "talos"
    for path in (inputs.motion_csv, inputs.motion_npz):
        assert len(load_motion(path)) == round(STACK["duration"] / STACK["dt"]) + 1


def test_a_field_is_replaced_where_its_path_says() -> None:
    content = {"a": [1, {"b": 2}], "c": 3}
    assert list(_paths(content)) == [(), ("a",), ("a", 0), ("a", 1), ("a", 1, "b"), ("c",)]
    assert _replaced(content, ("a", 1, "b"), None) == {"a": [1, {"b": None}], "c": 3}
    assert content == {"a": [1, {"b": 2}], "c": 3}
    assert _replaced(content, (), 5) == 5
    assert _nested(3) == [[[1.0]]]
