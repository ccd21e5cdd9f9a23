"""The user guide's Python examples run as written, in order, in one namespace."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

GUIDE = Path(__file__).resolve().parents[1] / "docs" / "user_guide.md"


def test_python_examples_run_in_order():
    blocks = re.findall(r"^( *)```python\n(.*?)^\1```", GUIDE.read_text(encoding="utf-8"), flags=re.S | re.M)
    assert len(blocks) >= 5
    scope: dict = {}
    for indent, code in blocks:
        code = "\n".join(line[len(indent) :] for line in code.splitlines())
        exec(compile(code, str(GUIDE), "exec"), scope)
    assert scope["robot"].dof == 35 + 6  # the free ball's six dofs
    assert scope["record"].q.shape[1] == scope["robot"].dof
    assert np.abs(scope["record"].results[-1].errors["left_foot"]).max() < 1e-3
