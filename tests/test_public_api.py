"""Every name a module exports resolves, and the top level carries the documented API."""

from __future__ import annotations

import ast
import importlib
import pkgutil
import sys
from pathlib import Path

import pytest

import actionframes
import actionframes.plugins
import actionframes.robots


def _modules():
    names = ["actionframes", "actionframes.plugins", "actionframes.robots"]
    for pkg in (actionframes, actionframes.plugins):
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            names.append(info.name)
    return sorted(set(names))


@pytest.mark.parametrize("module", _modules())
def test_all_names_resolve(module):
    mod = importlib.import_module(module)
    for name in getattr(mod, "__all__", ()):
        assert hasattr(mod, name), f"{module}.__all__ lists {name!r}, which does not exist"


def test_documented_entry_points_exist():
    robot = actionframes.load_robot("humanoid")
    for attr in ("dof", "joint_names", "body_names", "q_min", "q_max", "q_home"):
        assert hasattr(robot, attr)
    kin = robot.kinematics(robot.q_home)
    assert kin.transform("head").shape == (4, 4)
    assert kin.jacobian("r_hand_tip", point=(0, 0, 0)).shape == (6, robot.dof)
    assert kin.com().shape == (3,) and kin.com_jacobian().shape == (3, robot.dof)


def test_the_top_level_carries_what_the_readme_uses():
    from actionframes.control.controller import Controller
    from actionframes.model.geometry import Collision, Sphere
    from actionframes.registry import load_criterion, load_frame, load_task

    assert actionframes.Controller is Controller and actionframes.Collision is Collision
    assert actionframes.Sphere is Sphere and actionframes.load_frame is load_frame
    assert actionframes.load_task is load_task and actionframes.load_criterion is load_criterion
    for name in ("Task", "Criterion", "Frame", "RelativeKinematics", "resolve_frame"):
        assert name in actionframes.__all__ and name in dir(actionframes)
    with pytest.raises(AttributeError, match="no attribute 'Contoller'"):
        actionframes.Contoller  # noqa: B018


@pytest.mark.parametrize("module", _modules())
def test_all_lists_public_names_only(module):
    mod = importlib.import_module(module)
    private = [n for n in getattr(mod, "__all__", ()) if n.startswith("_") and n != "__version__"]
    assert not private, f"{module}.__all__ lists private names {private}"


ROOT = Path(__file__).resolve().parents[1]
#: Where code outside the framework package lives (the framework's own modules may share
#: their internals with each other).
OUTSIDE = ["plugins", "robots", "examples", "tests"]
#: Known exceptions, each with its reason (to be removed when the reason goes).
KNOWN = {
    "tests/test_bad_input.py": "tests the kernels' compile note itself (actionframes._jit.cache)",
    "tests/test_kernel_cache.py": "tests the compile claims and the tick compiled ahead themselves "
    "(actionframes._jit.claims, actionframes.control.compile_ahead)",
    "tests/test_plan.py": "tests the plan of the compiled tick itself (actionframes.control._plan)",
    "tests/test_packing.py": "tests the packed arrays themselves (actionframes._jit.packing)",
    "tests/test_borrowed.py": "tests the borrowed kernels themselves (actionframes._jit.borrowed)",
    "tests/test_bad_input_robots_algebra_sweeps.py": "tests the plan's bad input (actionframes.control._plan)",
    "tests/test_compiled_tick.py": "tests the compiled tick itself (actionframes.control._tick)",
    "tests/test_tick_arithmetic.py": "tests the tick's shared arithmetic itself (actionframes.control._tick)",
    "tests/test_build_backend.py": "checks the kernels built at install time are in the kernel cache (actionframes._jit)",
    "tests/benchmarks/test_bench_plan.py": "times the plan's kernel itself (actionframes.control._plan)",
    "tests/test_written_parameters.py": "tests the reading of the kernels' sources itself (actionframes._jit.written)",
}


def _private_imports(path: Path) -> list[str]:
    """``from M import _x`` of another module's underscore name, and imports of a
    framework-private module (``actionframes.model._kernels``, ``from actionframes import _kernels``).
    A plugin package's own helper module (``from ._common import ...``) is its own business."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.ImportFrom):
            module = node.module or ""
            own = node.level > 0  # relative: the same package
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__") and not own:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: from {module} import {alias.name}")
            if module.startswith("actionframes") and any(p.startswith("_") for p in module.split(".")[1:]):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: from {module} import ...")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "actionframes" and any(p.startswith("_") for p in parts[1:]):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: import {alias.name}")
    return found


def _python_files(folders: list[str]) -> list[Path]:
    """The project's Python files in those folders (no virtual environments or builds)."""
    files = [p for d in folders for p in (ROOT / d).rglob("*.py") if ".venv" not in p.parts and "build" not in p.parts]
    assert len(files) > 20
    return files


def test_no_module_outside_the_framework_imports_private_names():
    files = [p for p in _python_files(OUTSIDE) if str(p.relative_to(ROOT)) not in KNOWN]
    found = [hit for p in files for hit in _private_imports(p)]
    assert not found, "private imports outside framework/:\n" + "\n".join(found)


def test_the_private_import_check_finds_them(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    bad = tmp_path / "bad.py"
    bad.write_text(
        "from actionframes import _kernels\nfrom actionframes.descriptors.relative import _core\n"
        "import actionframes.model._kernels\nfrom ._common import helper\n",
        encoding="utf-8",
    )
    assert len(_private_imports(bad)) == 3


def _private_attributes(path: Path) -> list[str]:
    """``obj._name`` reads of another object's underscore attribute (``self._x`` and
    ``cls._x`` are an object's own business)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
            and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
        ):
            found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_the_plugins_and_examples_read_no_private_attributes():
    """The built-ins teach the public contract: no ``kin._axes``, ``robot._mass``..."""
    found = [hit for p in _python_files(["plugins", "examples"]) for hit in _private_attributes(p)]
    assert not found, "private attributes read in plugins/ or examples/:\n" + "\n".join(found)


def test_the_private_attribute_check_finds_them(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    bad = tmp_path / "bad.py"
    bad.write_text("x = kin._axes\nself._own = robot._mass\ncls._also_own = 1\n", encoding="utf-8")
    assert [h.split(": ")[1] for h in _private_attributes(bad)] == ["kin._axes", "robot._mass"]
