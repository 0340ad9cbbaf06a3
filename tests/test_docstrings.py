"""Every public function, class and method of taskrec has a docstring; those of the apps (report,
viewer, batch, progress, plots, the commands) that take or return arrays say their shapes."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np

import taskrec


def public_members():
    for info in pkgutil.walk_packages(taskrec.__path__, "taskrec."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(obj):
                yield f"{module.__name__}.{name}", obj
            elif inspect.isclass(obj):
                yield f"{module.__name__}.{name}", obj
                for attr in dir(obj):
                    static = inspect.getattr_static(obj, attr)
                    if attr.startswith("_") or not (
                        inspect.isfunction(static) or isinstance(static, property)
                    ):
                        continue
                    yield f"{module.__name__}.{name}.{attr}", getattr(obj, attr, static)


def test_every_public_member_has_a_docstring() -> None:
    missing = [name for name, obj in public_members() if not inspect.getdoc(obj)]
    assert missing == []


def test_exported_api_is_documented() -> None:
    for name in taskrec.__all__:
        assert inspect.getdoc(getattr(taskrec, name)), name


def test_array_arguments_have_their_shapes_documented() -> None:
    import taskrec.apps

    apps = [
        importlib.import_module(info.name)
        for info in pkgutil.walk_packages(taskrec.apps.__path__, "taskrec.apps.")
    ]
    assert len(apps) >= 10
    for module in apps:
        for name, obj in vars(module).items():
            if name.startswith("_") or not inspect.isfunction(obj):
                continue
            if obj.__module__ != module.__name__:
                continue
            hints = inspect.get_annotations(obj)  # strings: names under TYPE_CHECKING stay
            if any(h is np.ndarray or "ndarray" in str(h) for h in hints.values()):
                assert "shape" in inspect.getdoc(obj), f"{module.__name__}.{name}"
