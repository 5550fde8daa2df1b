"""The package layout: no import cycles, model/ never imports dashboard/, the short public paths work.

Imports are read statically (every ``import`` statement, function-level ones included), so a cycle
hidden inside a function is caught too.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph() -> dict[str, set[str]]:
    files = sorted(ROOT.glob("model/**/*.py")) + sorted(ROOT.glob("dashboard/**/*.py"))
    modules = {_module_name(p): p for p in files}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        is_pkg = path.name == "__init__.py"
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = name.split(".") if is_pkg else name.split(".")[:-1]
                    pkg = pkg[: len(pkg) - (node.level - 1)]
                    base = ".".join(pkg + ([base] if base else []))
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                # a dotted name depends on the deepest project module it names
                while t and t not in modules:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    deps.add(t)
        graph[name] = deps
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_checker_sees_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    graph = _import_graph()
    # a package's __init__ importing its own submodules is not a cycle of concepts; none do today
    assert _cycles(graph) == []


def test_model_never_imports_dashboard():
    graph = _import_graph()
    upward = {m: sorted(d for d in deps if d.startswith("dashboard")) for m, deps in graph.items() if m.startswith("model")}
    assert {m: d for m, d in upward.items() if d} == {}


@pytest.mark.parametrize("name", ["plan", "Scenario", "Params", "load_log", "fit", "get_preset", "PlanResult"])
def test_short_public_paths(name):
    import model

    assert getattr(model, name) is not None
    assert name in dir(model)


def test_short_paths_name_the_real_objects():
    import model
    from model.flight.params import Params
    from model.planning.planner import plan

    assert model.plan is plan and model.Params is Params
    with pytest.raises(AttributeError):
        model.no_such_name  # noqa: B018


def test_importing_model_is_cheap():
    # the lazy short paths must not pull the science stack in on `import model`
    import subprocess
    import sys

    code = "import sys, model; print(sorted(m for m in ('numpy', 'pandas', 'scipy', 'numba') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def test_flight_depends_on_nothing_else_in_model():
    graph = _import_graph()
    for m, deps in graph.items():
        if m.startswith("model.flight"):
            assert all(d.startswith("model.flight") or d == "model" for d in deps), (m, deps)


def test_every_module_imports():
    for path in sorted(ROOT.glob("model/**/*.py")):
        if path.name != "__main__.py":
            importlib.import_module(_module_name(path))
