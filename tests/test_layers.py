"""The package's layers: every import goes to the same layer or one below, never up.

The layers are those of docs/design.md ("Layers"), bottom first; the test reads the real
import graph (tests/test_import_graph.py: module level, local and ``TYPE_CHECKING``
imports) and checks the diagram lists the same layers in the same order.
"""

from __future__ import annotations

import re
from pathlib import Path

from test_import_graph import import_graph

ROOT = Path(__file__).resolve().parent.parent

#: Bottom first: each layer's name in docs/design.md and the modules it holds (a name
#: holds itself and every module below it; the longest matching name decides).
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    (
        "foundation",
        (
            "actionframes.errors",
            "actionframes.parameters",
            "actionframes.spatial",
            "actionframes._rotation_kernels",
            "actionframes.registry",
            "actionframes._jit",
        ),
    ),
    ("model", ("actionframes.model",)),
    ("robots", ("actionframes.robots",)),
    ("collision", ("actionframes.collision",)),
    ("descriptors", ("actionframes.descriptors",)),
    ("plugin_api", ("actionframes.plugin_api",)),
    ("plugins", ("actionframes.plugins",)),
    ("control", ("actionframes.control",)),
    ("physics", ("actionframes.physics",)),
    ("walking", ("actionframes.walking",)),
    ("scenario", ("actionframes.scenario",)),
    ("report", ("actionframes.report",)),
    ("run", ("actionframes.run",)),
    ("sweep", ("actionframes.sweep",)),
    ("tools", ("actionframes.testing", "actionframes.cli")),
    ("facade", ("actionframes",)),
]


def layer_of(module: str, layers: list[tuple[str, tuple[str, ...]]] = LAYERS) -> int:
    """The index in ``layers`` of the module's layer (KeyError: in none)."""
    best, found = -1, None
    for i, (_, names) in enumerate(layers):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, found = len(name), i
    if found is None:
        raise KeyError(module)
    return found


def upward_imports(graph: dict[str, set[str]], layers: list[tuple[str, tuple[str, ...]]] = LAYERS) -> list[str]:
    """Every import of a module of a higher layer, as "a (layer) -> b (layer)"."""
    out = []
    for a in sorted(graph):
        for b in sorted(graph[a]):
            la, lb = layer_of(a, layers), layer_of(b, layers)
            if lb > la:
                out.append(f"{a} ({layers[la][0]}) -> {b} ({layers[lb][0]})")
    return out


def test_no_module_imports_a_layer_above_its_own():
    found = upward_imports(import_graph())
    assert not found, "imports of a higher layer:\n  " + "\n  ".join(found)


def test_every_module_is_in_a_layer():
    for module in import_graph():
        layer_of(module)  # raises KeyError naming the module


def test_an_upward_import_is_found():
    layers = [("low", ("p.low",)), ("high", ("p.high",))]
    graph = {"p.low.a": {"p.high.b", "p.low.c"}, "p.low.c": set(), "p.high.b": {"p.low.a"}}
    assert upward_imports(graph, layers) == ["p.low.a (low) -> p.high.b (high)"]


def test_the_design_documents_diagram_lists_these_layers_in_this_order():
    text = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    diagram = text.split("<!-- layers -->")[1]
    named = re.findall(r"^\|\s*`(\w+)`\s*\|", diagram, flags=re.M)
    assert named == [name for name, _ in reversed(LAYERS)], (
        "docs/design.md's layer diagram (top first) must list: " + ", ".join(n for n, _ in reversed(LAYERS))
    )
