"""The figures a run's summary and its HTML report both show: each verdict's key figures,
the physics model's notes, the tasks that only record a value.

Kept apart from :mod:`actionframes.run.runner` so that the report pages read them without
importing the runner that writes the pages.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.physics.validators.base import Verdict
    from actionframes.scenario.definition import Scenario


def physics_model_lines(report: dict) -> list[str]:
    """The report's inertia repairs and PyBullet messages as lines of text (none when none)."""
    simulation = report.get("simulation", {})
    repairs = simulation.get("inertia_repairs") or []
    lines = []
    if repairs:
        lines.append(
            f"inertia of {len(repairs)} link(s) taken from their collision geometry (PyBullet could not "
            'simulate it as written; [simulation] inertia = "strict" refuses): '
            + ", ".join(f"{r['link']} ({r['reason']})" for r in repairs)
        )
    caps = simulation.get("damping_caps") or []
    if caps:
        lines.append(
            f"damping of {len(caps)} joint(s) lowered to what the physics step can integrate (PyBullet "
            "applies it explicitly; the URDF's would make them spin away): "
            + ", ".join(f"{d['joint']} ({d['damping']:g} → {d['capped']:.3g})" for d in caps)
        )
    lines.extend(o["note"] for o in simulation.get("range_overlaps") or [])
    lines.extend(f"PyBullet: {m}" for m in simulation.get("pybullet_messages") or [])
    return lines


def fmt(x: Any, unit: str = "", scale: float = 1.0, digits: int = 3) -> str:
    """``x * scale`` with ``digits`` decimals and its unit; "–" for None."""
    if x is None:
        return "–"
    if isinstance(x, float) and not math.isfinite(x):
        return "none (support lost)" if x < 0 else str(x)
    return f"{x * scale:.{digits}f}{unit}"


def key_figures(v: Verdict) -> str:
    """A verdict's key figures as one line of text (the summary's and the HTML report's)."""
    f = v.figures
    if v.name == "balance":
        if f.get("applicable") is False:
            return "not applicable (fixed base or no floor)"
        return (
            f"min CoP margin {fmt(f['min_cop_margin'], ' mm', 1000, 1)}, "
            f"min COM margin {fmt(f['min_com_margin'], ' mm', 1000, 1)}, tilt ≤ {fmt(f['max_tilt'], ' rad')}, "
            f"slip ≤ {fmt(f['max_slip'], ' mm', 1000, 1)}, lift ≤ {fmt(f['max_lift'], ' mm', 1000, 1)}"
            + (f", placement ≤ {fmt(f['gait']['max_placement_error'], ' mm', 1000, 1)}" if "gait" in f else "")
        )
    if v.name == "collisions":
        text = f"{f['violating_pairs']} violating pair(s)"
        if f["violating_pairs"]:
            text += f", depth ≤ {fmt(f['max_depth'], ' mm', 1000, 1)}"
        for pair, d in f["min_distances"].items():
            text += f", {pair} ≥ {fmt(d, ' mm', 1000, 1)}"
        return text
    if v.name == "goals":
        return goals_figures(f)
    if v.name == "tracking":
        worst = next(iter(f["worst_joints"]), "")
        return (
            f"joint error ≤ {fmt(f['max_joint_error'], ' rad', 1, 4)} ({worst}), "
            f"base ≤ {fmt(f['max_base_error'], ' mm', 1000, 1)} / {fmt(f['max_base_rotation'], ' rad', 1, 4)}"
        )
    return ""


def goals_figures(f: Mapping[str, Any]) -> str:
    """The goals check's key figures: how many goals were judged, on which state, the worst."""

    def length(x: float, unit: str) -> str:
        return fmt(x, " mm", 1000, 1) if unit == "m" else fmt(x, " rad", 1, 4)

    text = f"{f['judged']} goal(s) of {len(f['tasks'])} task(s) judged on the {f['source']}'s state"
    w = f.get("worst")
    if w:
        text += (
            f", worst {w['task']} ({w['goal']}) {length(w['error'], w['unit'])} "
            f"{'≤' if w['passed'] else '>'} {length(w['tolerance'], w['unit'])} at t={w['time']:.3f} s"
        )
    return text


def record_only_tasks(scenario: Scenario) -> set[str]:
    """Names of the tasks that only record a value: activation 0 and never blended in."""
    return {
        t.name
        for t in scenario.tasks
        if t.activation == 0.0 and not any((w.activation or 0.0) > 0.0 for w in t.schedule)
    }


__all__ = ["fmt", "key_figures", "goals_figures", "physics_model_lines", "record_only_tasks"]
