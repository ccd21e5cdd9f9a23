"""The package's import graph, read from the source, has no circle.

Every import counts: at module level, inside a function and under ``TYPE_CHECKING`` (a
circle hidden in a local import is still two modules that cannot be understood, tested or
moved one without the other). The graph is built with :mod:`ast` from framework/, plugins/
and robots/ as they are installed (``actionframes``, ``actionframes.plugins``,
``actionframes.robots``).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: Source folder → package name (setup.cfg's package_dir).
PACKAGES = {"framework": "actionframes", "plugins": "actionframes.plugins", "robots": "actionframes.robots"}


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Module name → source file of every module of the installed package."""
    out: dict[str, Path] = {}
    for folder, package in PACKAGES.items():
        for path in sorted((root / folder).rglob("*.py")):
            parts = list(path.relative_to(root / folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join([package, *parts])] = path
    return out


def _targets(name: str, path: Path, node: ast.Import | ast.ImportFrom, known: dict[str, Path]) -> list[str]:
    """The modules of the package an import statement names (``from m import x``: the
    module ``m.x`` when it is one, else ``m``)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    base = node.module or ""
    if node.level:
        package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        package = package[: len(package) - (node.level - 1)]
        base = ".".join(package + ([node.module] if node.module else []))
    return [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module → the package's modules it imports anywhere in its source (module level,
    functions, ``TYPE_CHECKING``). A module's own parent packages are left out: importing
    ``actionframes.walking.plan`` runs ``actionframes/walking/__init__`` first anyway."""
    known = modules(root)
    graph: dict[str, set[str]] = {name: set() for name in known}
    for name, path in known.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            for target in _targets(name, path, node, known):
                while target and target not in known:  # an attribute of a module: the module
                    target = target.rpartition(".")[0]
                if target and target != name and not name.startswith(target + "."):
                    graph[name].add(target)
    return graph


def circles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm,
    iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                component = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.add(w)
                    if w == v:
                        break
                if len(component) > 1:
                    found.append(frozenset(component))
    return found


def _describe(component: frozenset[str], graph: dict[str, set[str]]) -> str:
    edges = ", ".join(f"{a} -> {b}" for a in sorted(component) for b in sorted(graph[a] & component))
    return "{" + ", ".join(sorted(component)) + "} (" + edges + ")"


def test_the_graph_sees_every_kind_of_import():
    """Module level, local and TYPE_CHECKING imports are all edges (a graph without them
    would find no circle and prove nothing)."""
    graph = import_graph()
    assert "actionframes.scenario.definition" in graph["actionframes.run.runner"]  # module level
    assert "actionframes.report.html" in graph["actionframes.run.runner"]  # inside a function
    assert "actionframes.collision.potential" in graph["actionframes.descriptors.criterion"]  # TYPE_CHECKING
    assert "actionframes.parameters" in graph["actionframes.plugins.tasks.position"]  # from actionframes import m


def test_circles_are_found():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e"}}
    assert circles(graph) == [frozenset({"a", "b", "c"})]


def test_no_import_circle():
    graph = import_graph()
    found = circles(graph)
    assert not found, "import circle(s): " + "; ".join(_describe(c, graph) for c in found)


@pytest.mark.parametrize("package", sorted(PACKAGES))
def test_every_source_folder_is_read(package):
    assert any(name == PACKAGES[package] or name.startswith(PACKAGES[package] + ".") for name in modules())
