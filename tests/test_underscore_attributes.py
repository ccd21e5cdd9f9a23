"""No module of the framework reads another module's underscore attributes or imports its
underscore names.

Python's convention for private: ``_x`` belongs to the module that defines it. A read
``obj._x`` inside module M (``obj`` not ``self``, ``cls`` or ``super()``) is M's own business
when one of M's classes defines ``_x`` (``self._x = ...``, ``cls._x = ...``, a class-level
``_x``, a ``__slots__`` entry) or M defines it at module level: a class reading another
instance of itself, a module reading the helper objects it made. It is a read of another
module's private state when ``_x`` is defined only by another module (``robot._mass`` in
kinematics.py, ``plan._frames`` in tick.py, ``solver._Winv`` in controller.py), or when
another module's class defines it too (``rel._H`` in plan.py, where both the plan and
``RelativeKinematics`` hold an ``_H``: the read cannot be told from the other's). Between
modules the contract is public: documented read-only records and accessors (``Robot.tree``,
``Kinematics.joint_axes``, ``DescriptorPlan.arrays``, ``Solver.tick_settings``...).

Imports follow the same rule: ``from .m import _y`` of a public module's underscore name is
refused; a module whose own name starts with an underscore (``_kernels``, ``_relative_kernels``)
is the package's internal module and its names are for the package.

Third-party names with an underscore that have no public spelling are listed in
:data:`THIRD_PARTY`, each with its reason; the list must match the source exactly.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: ``owner._name`` reads of third-party objects (no framework module defines ``_name``) → why
THIRD_PARTY = {
    "argparse._SubParsersAction": "the type of ArgumentParser.add_subparsers(), which has no public name",
    "os._exit": "documented: a forked child leaves without the parent's clean-up",
    "caching._CacheLocator": "numba's cache has no public hook for a cache folder of our own",
    "caching._hash_source_file": "numba's cache has no public hook for the sources' stamp",
    "caching.CacheImpl._locator_classes": "numba's cache has no public hook for a cache locator",
    "alias._getvalue": "numba's array structure proxy: its LLVM value, as numba's own intrinsics take it",
}


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def defined_names(tree: ast.Module) -> tuple[set[str], set[str]]:
    """The underscore names a module defines: (those of its classes and objects: ``self._x``,
    ``cls._x``, class-level names and ``__slots__``; those at module level)."""
    attrs: set[str] = set()
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.ctx, (ast.Store, ast.Del))
            and isinstance(node.value, ast.Name)
            and node.value.id in ("self", "cls")
        ):
            attrs.add(node.attr)
        if isinstance(node, ast.ClassDef):
            for st in node.body:
                targets: list[ast.expr] = []
                if isinstance(st, ast.Assign):
                    targets = st.targets
                elif isinstance(st, ast.AnnAssign):
                    targets = [st.target]
                elif isinstance(st, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    attrs.add(st.name)
                for t in targets:
                    if isinstance(t, ast.Name):
                        attrs.add(t.id)
                        if t.id == "__slots__" and isinstance(st.value, (ast.Tuple, ast.List)):
                            attrs.update(e.value for e in st.value.elts if isinstance(e, ast.Constant))
    module: set[str] = set()
    for st in tree.body:
        if isinstance(st, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            module.add(st.name)
        elif isinstance(st, (ast.Assign, ast.AnnAssign)):
            for t in st.targets if isinstance(st, ast.Assign) else [st.target]:
                if isinstance(t, ast.Name):
                    module.add(t.id)
    return {n for n in attrs if _private(n)}, {n for n in module if _private(n)}


def violations(sources: dict[str, str]) -> tuple[list[str], set[str]]:
    """The reads of other modules' underscore attributes and the imports of their underscore
    names in ``sources`` (path → text, the whole package), and the third-party reads met
    (``owner._name``)."""
    trees = {path: ast.parse(text, filename=path) for path, text in sources.items()}
    defined = {path: defined_names(tree) for path, tree in trees.items()}
    found: list[str] = []
    third: set[str] = set()
    private_modules = {Path(p).stem for p in sources if _private(Path(p).stem)}  # an internal module is the package's
    for path, tree in trees.items():
        attrs, module = defined[path]
        others_attrs = {n for p, (a, _) in defined.items() if p != path for n in a}
        others_all = others_attrs | {n for p, (_, m) in defined.items() if p != path for n in m}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("actionframes")):
                internal = any(_private(part) for part in (node.module or "").split("."))
                for alias in node.names:
                    if _private(alias.name) and node.module and not internal and alias.name not in private_modules:
                        found.append(f"{path}:{node.lineno}: from {'.' * node.level}{node.module} import {alias.name}")
            if not (isinstance(node, ast.Attribute) and _private(node.attr)):
                continue
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                continue
            if isinstance(owner, ast.Call) and isinstance(owner.func, ast.Name) and owner.func.id == "super":
                continue
            text = ast.unparse(node)
            if node.attr in attrs or node.attr in module:
                if node.attr in others_attrs:
                    found.append(f"{path}:{node.lineno}: {text} (another module's class defines {node.attr} too)")
            elif node.attr in others_all:
                found.append(f"{path}:{node.lineno}: {text}")
            else:
                third.add(text)
    return found, third


def _package_sources(folders: Iterable[str] = ("framework",)) -> dict[str, str]:
    files = sorted(p for d in folders for p in (ROOT / d).rglob("*.py") if "__pycache__" not in p.parts)
    assert len(files) > 40
    return {str(p.relative_to(ROOT)): p.read_text(encoding="utf-8") for p in files}


def test_no_module_of_the_framework_reads_another_modules_underscore_attributes():
    found, third = violations(_package_sources())
    assert not found, "reads of other modules' private names in framework/:\n  " + "\n  ".join(found)
    assert third == set(THIRD_PARTY), (
        f"third-party underscore reads not listed: {sorted(third - set(THIRD_PARTY))}; "
        f"listed but gone: {sorted(set(THIRD_PARTY) - third)}"
    )


def test_the_check_finds_reads_of_another_modules_private_and_leaves_own_ones():
    sources = {
        "robot.py": "class Robot:\n    __slots__ = ('_mass',)\n    def f(self, other):\n"
        "        self._mass = 1\n        return other._mass\n",
        "plan.py": "class Plan:\n    _frames = ()\n    def __init__(self, rel):\n        self._H = rel._H\n",
        "relative.py": "class Rel:\n    def __init__(self):\n        self._H = 0\n",
        "kinematics.py": "from .robot import Robot\nfrom ._kernels import _fast\nfrom .plan import _helper\n"
        "def _helper():\n    pass\n"
        "def f(robot, plan, other):\n    super()._reset()\n    x = other._helper\n"
        "    return robot._mass, plan._frames, argparse._SubParsersAction\n",
    }
    found, third = violations(sources)
    hits = sorted(h.split(": ", 1)[1] for h in found)
    # own: Robot reading another Robot's _mass, a module's own _helper, super(), an internal module's
    # _fast; refused: another module's _mass and _frames, the _H two classes define, a private import
    assert hits == [
        "from .plan import _helper",
        "plan._frames",
        "rel._H (another module's class defines _H too)",
        "robot._mass",
    ]
    assert third == {"argparse._SubParsersAction"}
