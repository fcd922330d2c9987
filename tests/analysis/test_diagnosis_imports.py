"""No import cycle runs through the diagnosis package (issue 30, item 2).

The graph is read from the source with :mod:`ast`, not by importing: every ``import`` and
``from ... import`` of a ``rocklab.*`` module, at module level or inside a function (both run),
relative ones resolved against the importing module; imports under ``if TYPE_CHECKING:`` do not
run and are left out. ``from package import name`` is an edge to the submodule ``name`` when there
is one, else to the package. A package's own ``__init__`` (which imports its submodules to
export their names) is not counted as imported by each of its submodules.
"""
from __future__ import annotations

import pytest

import ast
from pathlib import Path

import rocklab

ROOT = Path(rocklab.__file__).resolve().parent
DIAGNOSIS = "rocklab.analysis.diagnosis"


def _modules() -> dict[str, tuple[Path, bool]]:
    """Every module of rocklab: dotted name -> (file, is a package)."""
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


def _runtime_imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    """The import statements that run, at any depth, skipping ``if TYPE_CHECKING:`` bodies."""
    found: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                for other in child.orelse:
                    visit_one(other)
                continue
            visit_one(child)

    def visit_one(node: ast.AST) -> None:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append(node)
        visit(node)

    visit(tree)
    return found


def _enclosing(name: str, modules: dict) -> str | None:
    """``name`` or the nearest rocklab module that contains it (``a.b.c`` -> ``a.b``)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph() -> dict[str, set[str]]:
    """rocklab module -> the rocklab modules it imports when it runs."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, (path, is_pkg) in modules.items():
        package = name if is_pkg else name.rpartition(".")[0]
        deps: set[str] = set()
        for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                deps.update(m for m in (_enclosing(a.name, modules) for a in node.names) if m)
                continue
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for alias in node.names:
                target = f"{base}.{alias.name}"
                if target in modules:
                    deps.add(target)
                elif (m := _enclosing(base, modules)) is not None:
                    deps.add(m)
        graph[name] = deps - {name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan 1972), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                connect(w)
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
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return found


def test_the_graph_sees_the_diagnosis_modules_and_their_imports():
    graph = import_graph()
    assert f"{DIAGNOSIS}.effects" in graph["rocklab.analysis.diagnosis.checks"]
    assert f"{DIAGNOSIS}.extension_fits" in graph[f"{DIAGNOSIS}.catalogue"]
    # report reads the pipeline's Diagnosis; the pipeline does not import report
    assert f"{DIAGNOSIS}.pipeline" in graph[f"{DIAGNOSIS}.report"]
    assert f"{DIAGNOSIS}.report" not in graph[f"{DIAGNOSIS}.pipeline"]
    # function-level imports count: checks reads the reach tables of rocklab.analysis.calibration
    assert "rocklab.analysis.calibration" in graph[f"{DIAGNOSIS}.checks"]


def test_a_cycle_is_found_when_there_is_one():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.slow
def test_no_import_cycle_runs_through_the_diagnosis():
    through = [c for c in cycles(import_graph()) if any(m.startswith(DIAGNOSIS) for m in c)]
    assert through == []
