"""Package faces import their public names on first use (PEP 562)."""

from __future__ import annotations

import subprocess
import sys
import types

import pytest

import taskrec
from taskrec import _lazy


def test_a_face_resolves_names_and_submodules_and_caches_them(monkeypatch) -> None:
    face = types.ModuleType("face_for_test")
    monkeypatch.setitem(sys.modules, "face_for_test", face)
    getattr_, dir_ = _lazy.exports(
        "face_for_test", {"dumps": "json", "loads": "json"}, {"path": "os.path"}
    )
    face.__getattr__ = getattr_  # type: ignore[attr-defined]
    import json
    import os.path

    assert getattr_("dumps") is json.dumps
    assert getattr_("path") is os.path
    assert vars(face)["dumps"] is json.dumps  # cached: the next look-up is a plain attribute
    assert {"dumps", "loads", "path"} <= set(dir_())
    with pytest.raises(AttributeError, match="module 'face_for_test' has no attribute 'nope'"):
        getattr_("nope")


def test_every_public_name_of_taskrec_resolves() -> None:
    for name in taskrec.__all__:
        assert getattr(taskrec, name) is not None, name
    assert set(taskrec.__all__) <= set(dir(taskrec))
    with pytest.raises(AttributeError):
        _ = taskrec.no_such_name


def test_from_import_of_a_lazy_name_works_in_a_fresh_process() -> None:
    code = (
        "import sys; from taskrec import Motion, recognize; "
        "from taskrec.models import ExponentialModel; "
        "print(recognize.__module__, 'scipy.optimize' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["taskrec.recognition.pipeline", "True"]
