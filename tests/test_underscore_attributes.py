"""No module of the framework reads another object's underscore attributes beyond those
still listed here, and the list only shrinks.

``obj._name`` where ``obj`` is not ``self``, ``cls`` or ``super()`` is a read of another
object's private state (``robot._mass``, ``plan._frames``, ``kin._axes``): the contract
between modules is then whatever the other module happens to hold. The built-ins in
``plugins/`` and ``examples/`` read none (``test_public_api``); the framework's own modules
still read the counts below (some are third-party names: ``argparse._SubParsersAction``,
``os._exit``, numba's cache internals). A new read fails the test; a read replaced by a
public accessor must lower its file's count here, so that the list cannot go stale.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: file → the number of reads of other objects' underscore attributes it still has
KNOWN = {
    "framework/control/compile_ahead.py": 2,
    "framework/_jit/cache.py": 3,
    "framework/_jit/borrowed.py": 1,
    "framework/cli.py": 6,
    "framework/collision/potential.py": 8,
    "framework/control/controller.py": 10,
    "framework/collision/distance.py": 4,
    "framework/descriptors/frame_form.py": 9,
    "framework/descriptors/frame_resolver.py": 2,
    "framework/model/kinematics.py": 39,
    "framework/control/_plan.py": 21,
    "framework/control/records.py": 1,
    "framework/registry.py": 1,
    "framework/descriptors/relative.py": 46,
    "framework/model/robot.py": 14,
    "framework/sweep/execution.py": 1,
    "framework/testing.py": 20,
    "framework/control/_tick.py": 25,
}


def private_reads(source: str) -> list[str]:
    """The ``obj._name`` reads in ``source`` of an object other than self, cls, super()."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")):
            continue
        owner = node.value
        if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
            continue
        if isinstance(owner, ast.Call) and isinstance(owner.func, ast.Name) and owner.func.id == "super":
            continue
        found.append(f"{node.lineno}: {ast.unparse(node)}")
    return found


def test_the_framework_reads_no_new_private_attributes_and_the_list_of_old_ones_is_current():
    files = sorted(p for p in (ROOT / "framework").rglob("*.py") if "__pycache__" not in p.parts)
    assert len(files) > 40
    problems = []
    for path in files:
        name = str(path.relative_to(ROOT))
        reads = private_reads(path.read_text(encoding="utf-8"))
        known = KNOWN.get(name, 0)
        if len(reads) > known:
            problems.append(f"{name}: {len(reads)} reads of other objects' underscore attributes, {known} known:\n  "
                            + "\n  ".join(reads))
        elif len(reads) < known:
            problems.append(f"{name}: {len(reads)} reads left, {known} listed: lower its count in KNOWN")
    assert not problems, "\n".join(problems)


def test_the_check_finds_reads_of_others_and_leaves_own_ones():
    source = "x = kin._axes\nself._own = robot._mass\ncls._also_own = 1\nsuper()._reset()\nplan._frames[0]\n"
    assert [h.split(": ")[1] for h in private_reads(source)] == ["kin._axes", "robot._mass", "plan._frames"]
