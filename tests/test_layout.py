"""The package's shape: imports point one way, the library loads lazily, functions stay short.

The import graph is read from the source (every ``import`` and ``from ... import``, at module
level or inside a function), so an import made only when a function runs counts too.
"""

from __future__ import annotations

import ast
import statistics
import subprocess
import sys
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[1] / "src" / "taskrec"

#: Stages that nothing below them may import.
TOP_STAGES = ("taskrec.apps", "taskrec.experiments")

#: Functions allowed over the length limit: argparse tables (a list of options, no logic).
PARSER_TABLES = {"taskrec.apps.cli._build_parser", "taskrec.apps.cli.build_parser"}

MAX_FUNCTION_LINES = 60


def _module_name(path: Path) -> str:
    parts = path.relative_to(SOURCE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, ast.Module]:
    return {_module_name(p): ast.parse(p.read_text()) for p in sorted(SOURCE.rglob("*.py"))}


def _executed(tree: ast.AST) -> list[ast.AST]:
    """The nodes of ``tree`` that can run: all but the bodies of ``if TYPE_CHECKING:``."""
    nodes: list[ast.AST] = []
    todo = [tree]
    while todo:
        node = todo.pop()
        nodes.append(node)
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            todo.extend(node.orelse)
        else:
            todo.extend(ast.iter_child_nodes(node))
    return nodes


def _imported(name: str, tree: ast.Module, known: set[str]) -> set[str]:
    """The taskrec modules ``name`` imports when it runs (a ``from pkg import sub`` names the
    submodule)."""
    out: set[str] = set()
    for node in _executed(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module in known:
                out.add(node.module)
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                if sub in known:
                    out.add(sub)
    out.discard(name)
    return out


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    return {name: _imported(name, tree, known) for name, tree in modules.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return None


def test_graph_reader_skips_type_checking_imports() -> None:
    tree = ast.parse(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from taskrec.apps import cli\n"
        "def f():\n    import taskrec.robots\n"
    )
    assert _imported("x", tree, {"taskrec.apps.cli", "taskrec.robots"}) == {"taskrec.robots"}


def test_graph_reader_finds_a_planted_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycle(graph) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle() -> None:
    graph = _graph()
    assert "taskrec.robots" in graph and graph["taskrec.recognition.pipeline"]
    assert _cycle(graph) is None


def test_library_never_imports_apps_or_experiments() -> None:
    below = {
        name: deps
        for name, deps in _graph().items()
        if name not in ("taskrec", "taskrec.__main__") and not name.startswith(TOP_STAGES)
    }
    offenders = {
        f"{name} -> {dep}"
        for name, deps in below.items()
        for dep in deps
        if dep.startswith(TOP_STAGES)
    }
    assert not offenders


def _loaded_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return set(out.stdout.split())


def test_import_taskrec_is_light() -> None:
    loaded = _loaded_after("import taskrec")
    assert "taskrec" in loaded
    heavy = {"numpy", "scipy", "pinocchio", "matplotlib", "hmmlearn"}
    assert not heavy & loaded
    assert not {m for m in loaded if m.startswith(TOP_STAGES)}


def test_library_loads_no_plotting_hmm_or_upper_stages() -> None:
    library = sorted(
        name
        for name in _modules()
        if not name.startswith(TOP_STAGES) and not name.endswith("__main__")
    )
    statement = "import importlib; " + "; ".join(f"importlib.import_module('{m}')" for m in library)
    loaded = _loaded_after(statement)
    assert "taskrec.recognition.pipeline" in loaded and "taskrec.sequence.stream" in loaded
    assert not {m for m in loaded if m.split(".")[0] in ("matplotlib", "hmmlearn")}
    assert not {m for m in loaded if m.startswith(TOP_STAGES)}


def _function_lengths() -> dict[str, int]:
    lengths: dict[str, int] = {}
    for name, tree in _modules().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                assert node.end_lineno is not None
                key = f"{name}.{node.name}"
                lengths[key] = max(lengths.get(key, 0), node.end_lineno - node.lineno + 1)
    return lengths


def test_functions_are_short() -> None:
    lengths = _function_lengths()
    assert len(lengths) > 300
    too_long = {
        k: n for k, n in lengths.items() if n > MAX_FUNCTION_LINES and k not in PARSER_TABLES
    }
    assert not too_long


def test_modules_are_small() -> None:
    sizes = [len(p.read_text().splitlines()) for p in SOURCE.rglob("*.py")]
    assert statistics.median(sizes) < 200
