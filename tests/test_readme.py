"""The README stays true: its test command is what CI runs, its example runs, its tables
match the registries."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from actionframes import registry, robots

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _bash_blocks(text: str) -> list[str]:
    return [b.strip() for b in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_ci_runs_the_readme_test_command_word_for_word():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    block = re.search(r"# >>> README test command\n(.*?)\n# <<< README test command", ci, flags=re.S).group(1)
    quick_start = README.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    install, tests = _bash_blocks(quick_start)[:2]
    assert block.strip() == tests
    assert install.startswith("pip install . && actionframes ")


def test_python_example_runs():
    code = re.search(r"## In Python\n\n```python\n(.*?)```", README, flags=re.S).group(1)
    scope: dict = {}
    exec(compile(code.replace("print(", "(lambda *a: None)("), "README.md", "exec"), scope)
    assert np.abs(scope["step"].errors["gaze"]).max() < 1e-4


def test_robot_table_matches_the_registry():
    rows = dict(re.findall(r"^\| `(\w+)` \| (.+?) \|$", README.split("Shipped robots", 1)[1], flags=re.M))
    assert rows == {name: robots.get(name).description for name in robots.names()}


def test_plugin_table_lists_every_builtin():
    table = README.split("## What is in the box", 1)[1].split("\n## ", 1)[0]
    for group, label in (
        (registry.TASKS, "task descriptors"),
        (registry.FRAMES, "reference frames"),
        (registry.CRITERIA, "null-space criteria"),
    ):
        row = next(line for line in table.splitlines() if line.startswith(f"| {label} |"))
        listed = set(re.findall(r"`(\w+)`", row.split("|")[2]))
        builtin = {r.name for r in registry.find(group) if r.builtin}
        assert listed == builtin, group


def test_pictures_exist():
    for path in re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", README):
        assert (ROOT / path).is_file(), path
