"""The plugin author's guide shows the sample plugin package as it is, not as it was."""

from __future__ import annotations

import re
from pathlib import Path

from actionframes import registry

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "plugin_guide.md"
EXAMPLE = ROOT / "examples" / "plugin_example"


def code_blocks(text: str) -> list[str]:
    return re.findall(r"^```[a-z]*\n(.*?)^```", text, flags=re.S | re.M)


def test_guide_shows_the_example_files_verbatim():
    blocks = code_blocks(GUIDE.read_text(encoding="utf-8"))
    for rel in ("pyproject.toml", "setup.cfg", "actionframes_example/height.py", "actionframes_example/__init__.py"):
        text = (EXAMPLE / rel).read_text(encoding="utf-8")
        assert text in blocks, f"docs/plugin_guide.md does not show {EXAMPLE.name}/{rel} as it is"


def test_guide_names_the_groups_and_the_opt_out_variables():
    text = GUIDE.read_text(encoding="utf-8")
    for word in (
        *registry.GROUPS,
        registry.DISABLE_ENV,
        registry.ALLOW_ENV,
        "reinstall",
        "pip install -e .",
        'registry.load_task("height")',
    ):
        assert word in text, word


def _example_installed() -> bool:
    import importlib.metadata as md

    try:
        md.distribution("actionframes-example")
    except md.PackageNotFoundError:
        return False
    return True


def test_python_snippets_run_in_order():
    """Every Python block but the example package's files (checked verbatim above and tested
    by the package's own tests) runs, in order, in one namespace; the blocks that use the
    installed sample plugin run when it is installed (CI installs it)."""
    text = GUIDE.read_text(encoding="utf-8")
    files = {
        (EXAMPLE / rel).read_text(encoding="utf-8")
        for rel in ("actionframes_example/height.py", "actionframes_example/__init__.py")
    }
    blocks = [b for b in re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M) if b not in files]
    assert len(blocks) >= 6
    installed = _example_installed()
    scope: dict = {}
    ran = 0
    for code in blocks:
        if not installed and ("actionframes_example" in code or '"height"' in code):
            continue
        exec(compile(code, str(GUIDE), "exec"), scope)
        ran += 1
    assert ran >= 5
    assert scope["task"].dim in (1, 3) and "CentreJoints" in scope and "HandsMidpoint" in scope


def test_criteria_table_with_alpha_builds_the_guide_criterion():
    """The guide's [[criteria]] table: alpha goes to the controller, the other keys to the
    constructor of the guide's CentreJoints."""
    import numpy as np

    from actionframes.control.controller import Controller
    from actionframes.scenario import definition as scenario

    text = GUIDE.read_text(encoding="utf-8")
    (table,) = [b for b in re.findall(r"^```toml\n(.*?)^```", text, flags=re.S | re.M) if "[[criteria]]" in b]
    spec = scenario.parse('[robot]\nname = "humanoid"\n\n' + table)
    (crit,) = spec.criteria
    assert (crit.type, crit.alpha) == ("centre_joints", 0.2)
    scope: dict = {}
    code = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    exec(compile(next(c for c in code if "class HandsMidpoint" in c), str(GUIDE), "exec"), scope)
    exec(compile(next(c for c in code if "class CentreJoints" in c), str(GUIDE), "exec"), scope)
    robot = scope["robot"]
    centre = scope["CentreJoints"](robot, **crit.params)
    assert centre.weight == 2.0
    ctrl = Controller(robot)
    ctrl.add_criterion(centre, alpha=crit.alpha)
    elbow = robot.joint_index("l_elbow")
    q0 = ctrl.q[elbow]
    for _ in range(5):
        ctrl.step(0.01)
    assert np.all(np.isfinite(ctrl.q))
    assert abs(ctrl.q[elbow] - centre.middle[0]) < abs(q0 - centre.middle[0])  # moved toward the middle
