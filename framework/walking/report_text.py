"""The walk's lines in a run's summary: planned vs. actual footsteps, CoP margin per phase."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


def _mm(x: Any, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if isinstance(x, str) or (isinstance(x, float) and math.isinf(x)):
        return "lost"
    return f"{x * 1000:.{digits}f}"


def gait_lines(gait: Mapping[str, Any]) -> list[str]:
    """Text lines of a balance verdict's ``gait`` figures."""
    lines = ["  footsteps (planned → actual, world [m]; placement error [mm]; touch-down delay [ms]):"]
    for s in gait["footsteps"]:
        px, py, pyaw = s["planned"]
        actual = s["actual"]
        got = "never placed" if actual is None else f"({actual[0]:.3f}, {actual[1]:.3f}, {actual[2]:.3f} rad)"
        delay = "no touch-down" if s["touchdown_delay"] is None else f"{s['touchdown_delay'] * 1000:+.0f} ms"
        lines.append(
            f"    {s['index']:>3} {s['foot']:<22} ({px:.3f}, {py:.3f}, {pyaw:.3f} rad) → {got}  "
            f"{_mm(s['placement_error'])} mm  {delay}"
        )
    worst = gait["max_placement_error"]
    lines.append(
        f"  largest placement error {_mm(worst)} mm (footstep {gait['worst_placement_step']}), "
        f"largest touch-down delay {_mm(gait['max_touchdown_delay'], 0)} ms"
    )
    cells = [f"{p['phase']} {_mm(p['min_cop_margin'])}" for p in gait["phases"]]
    lines.append("  min CoP margin per phase [mm]:")
    for i in range(0, len(cells), 6):
        lines.append("    " + ", ".join(cells[i : i + 6]))
    return lines


__all__ = ["gait_lines"]
