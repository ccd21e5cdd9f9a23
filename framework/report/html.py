"""A run as one self-contained HTML page: verdicts, figures, plots and the animation.

Everything is inlined (CSS, SVG plots, the GIF and the key-frame strip as data URIs), so the
file opens offline and can be mailed or attached to a CI run. Plots are drawn as SVG here,
without matplotlib: the task errors over time (log scale) and the physics margins (CoP and
COM margins of the balance check, closest distances of the watched pairs) in millimetres.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from actionframes.report.figures import key_figures, physics_model_lines, record_only_tasks

PASS_BG = "#c9f0d2"
FAIL_BG = "#f8c9c9"
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")

CSS = f"""
body {{ font-family: sans-serif; margin: 24px; color: #222; max-width: 1100px; }}
h1 {{ font-size: 22px; margin-bottom: 4px; }}
.meta {{ color: #555; margin-bottom: 16px; }}
.overall {{ display: inline-block; padding: 6px 14px; font-weight: bold; font-size: 18px; border-radius: 4px; }}
table {{ border-collapse: collapse; margin: 8px 0 16px 0; }}
th, td {{ border: 1px solid #bbb; padding: 5px 9px; text-align: left; vertical-align: top; font-size: 14px; }}
th {{ background: #eee; }}
td.pass {{ background: {PASS_BG}; font-weight: bold; }}
td.fail {{ background: {FAIL_BG}; font-weight: bold; }}
td.recorded {{ color: #666; font-style: italic; }}
details {{ margin: 4px 0; }}
pre {{ font-size: 12px; background: #f7f7f7; padding: 6px; overflow-x: auto; }}
img {{ max-width: 100%; border: 1px solid #ccc; }}
svg text {{ font-size: 11px; font-family: sans-serif; }}
"""


Series = tuple[Sequence[float] | np.ndarray, Sequence[float] | np.ndarray]  # (t [s], y)


def _data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode("ascii")


def _finite(t: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t_arr, y_arr = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    n = min(len(t_arr), len(y_arr))
    t_arr, y_arr = t_arr[:n], y_arr[:n]
    keep = np.isfinite(t_arr) & np.isfinite(y_arr)
    return t_arr[keep], y_arr[keep]


def svg_plot(
    series: Mapping[str, Series],
    *,
    title: str,
    ylabel: str,
    log: bool = False,
    width: int = 520,
    height: int = 260,
    zero_line: bool = False,
) -> str:
    """Line plot of named (t [s], y) series as an inline SVG element (empty string if no data)."""
    curves = {name: _finite(t, y) for name, (t, y) in series.items()}
    if log:
        curves = {n: (t, np.log10(np.maximum(y, 1e-9))) for n, (t, y) in curves.items()}
    curves = {n: c for n, c in curves.items() if c[0].size}
    if not curves:
        return ""
    left, right, top, bottom = 58, 150, 24, 34
    t_all = np.concatenate([c[0] for c in curves.values()])
    y_all = np.concatenate([c[1] for c in curves.values()])
    t0, t1 = float(t_all.min()), float(t_all.max())
    y0, y1 = float(y_all.min()), float(y_all.max())
    if zero_line:
        y0, y1 = min(y0, 0.0), max(y1, 0.0)
    if log:
        y0, y1 = math.floor(y0), math.ceil(y1)
    if y1 - y0 < 1e-12:
        y0, y1 = y0 - 1.0, y1 + 1.0
    if t1 - t0 < 1e-12:
        t1 = t0 + 1.0
    pw, ph = width - left - right, height - top - bottom

    def x(t: float) -> float:
        return left + (t - t0) / (t1 - t0) * pw

    def y(v: float) -> float:
        return top + (1.0 - (v - y0) / (y1 - y0)) * ph

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" role="img" '
        f'aria-label="{html.escape(title)}">',
        f'<rect x="0" y="0" width="{width}" height="{height}" fill="white"/>',
        f'<text x="{left}" y="15" font-weight="bold">{html.escape(title)}</text>',
        f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>',
    ]
    ticks = range(int(y0), int(y1) + 1) if log else np.linspace(y0, y1, 5)
    for v in ticks:
        label = f"1e{int(v)}" if log else f"{v:.3g}"
        parts.append(f'<line x1="{left}" x2="{left + pw}" y1="{y(v):.1f}" y2="{y(v):.1f}" stroke="#eee"/>')
        parts.append(f'<text x="{left - 4}" y="{y(v) + 4:.1f}" text-anchor="end">{label}</text>')
    for v in np.linspace(t0, t1, 5):
        parts.append(f'<text x="{x(v):.1f}" y="{top + ph + 14}" text-anchor="middle">{v:.3g}</text>')
    parts.append(f'<text x="{left + pw / 2}" y="{height - 4}" text-anchor="middle">t [s]</text>')
    parts.append(
        f'<text x="12" y="{top + ph / 2}" transform="rotate(-90 12 {top + ph / 2})" '
        f'text-anchor="middle">{html.escape(ylabel)}</text>'
    )
    if zero_line and y0 < 0.0 < y1:
        parts.append(f'<line x1="{left}" x2="{left + pw}" y1="{y(0.0):.1f}" y2="{y(0.0):.1f}" stroke="#000"/>')
    for k, (name, (t, v)) in enumerate(curves.items()):
        colour = PALETTE[k % len(PALETTE)]
        step = max(1, len(t) // 400)  # a few hundred points per curve are plenty on screen
        points = " ".join(f"{x(a):.1f},{y(b):.1f}" for a, b in zip(t[::step], v[::step]))
        parts.append(f'<polyline fill="none" stroke="{colour}" stroke-width="2" points="{points}"/>')
        ly = top + 12 + 16 * k
        parts.append(
            f'<line x1="{left + pw + 8}" x2="{left + pw + 26}" y1="{ly - 4}" y2="{ly - 4}" '
            f'stroke="{colour}" stroke-width="3"/>'
        )
        parts.append(f'<text x="{left + pw + 30}" y="{ly}">{html.escape(name)}</text>')
    parts.append("</svg>")
    return "\n".join(parts)


def _margin_series(verdicts: Sequence[Any]) -> dict[str, Series]:
    out: dict[str, Series] = {}
    for v in verdicts:
        t = v.series.get("t")
        if t is None:
            continue
        for key, values in v.series.items():
            if key in ("cop_margin", "com_margin") or key.startswith("distance:"):
                label = key.removeprefix("distance:").replace("|", " – ") if key.startswith("distance:") else key
                out[label] = (t, np.asarray(values, dtype=float) * 1000.0)
    return out


def _figures_table(figures: Mapping[str, Any]) -> str:
    rows = []
    for key, value in figures.items():
        if isinstance(value, float):
            text = f"{value:.6g}"
        elif isinstance(value, (dict, list, tuple)):
            text = html.escape(str(value))
        else:
            text = html.escape(str(value))
        rows.append(f"<tr><td>{html.escape(key)}</td><td>{text}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def _goals_table(f: Mapping[str, Any]) -> str:
    """Each task's worst goal: which, when, its error against its tolerance."""
    rows = [
        '<h2>Goals</h2><table id="goals"><tr><th>task</th><th>goal</th><th>t [s]</th><th>error</th>'
        "<th>tolerance</th><th>judged on</th><th>verdict</th></tr>"
    ]
    for name, j in f["worst_by_task"].items():
        scale, unit = (1000.0, "mm") if j["unit"] == "m" else (1.0, "rad")
        cls, word = ("pass", "pass") if j["passed"] else ("fail", "MISSED")
        rows.append(
            f"<tr><td>{html.escape(name)}</td><td>{html.escape(j['goal'])}</td><td>{j['time']:.3f}</td>"
            f"<td>{j['error'] * scale:.4g} {unit}</td><td>{j['tolerance'] * scale:.4g} {unit}</td>"
            f'<td>{html.escape(j["source"])}</td><td class="{cls}">{word}</td></tr>'
        )
    for name, why in f.get("not_judged", {}).items():
        rows.append(
            f'<tr><td>{html.escape(name)}</td><td class="recorded" colspan="6">not judged: {html.escape(why)}</td></tr>'
        )
    return "".join(rows) + "</table>"


def report_html(result: Any, *, animation: bytes | None = None, strip_png: bytes | None = None) -> str:
    """The page for a :class:`~actionframes.run.runner.RunResult`.

    Args:
        result: the run.
        animation: GIF bytes of the run (see :mod:`actionframes.report.animation`), inlined when given.
        strip_png: PNG bytes of the key-frame strip, inlined when given.
    """
    s = result.scenario
    sim = s.simulation
    label = html.escape(Path(s.label).name)
    if not result.physics and not result.verdicts:
        overall, bg = "NOT CHECKED (physics off)", "#eee"
    elif not result.physics:
        overall, bg = (
            (
                "GOALS REACHED (physics off: the controller alone)"
                if result.passed
                else "GOALS MISSED (physics off: the controller alone)"
            ),
            PASS_BG if result.passed else FAIL_BG,
        )
    elif result.passed:
        overall, bg = "ALL CHECKS PASS", PASS_BG
    else:
        overall, bg = f"{sum(not v.passed for v in result.verdicts)} CHECK(S) FAILED", FAIL_BG
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>actionframes report: {label}</title>",
        f"<style>{CSS}</style></head><body>",
        f"<h1>{label}</h1>",
        f'<div class="meta">robot {html.escape(str(s.robot.name or s.robot.urdf))}, {sim.duration:g} s, '
        f"control {sim.control_rate:g} Hz, physics {sim.physics_rate:g} Hz</div>",
        f'<div class="overall" style="background:{bg}">{overall}</div>',
    ]
    if result.verdicts:
        out.append('<h2>Verdicts</h2><table id="verdicts"><tr><th>check</th><th>verdict</th><th>figures</th></tr>')
        for v in result.verdicts:
            cls, word = ("pass", "pass") if v.passed else ("fail", "FAIL")
            out.append(
                f'<tr><td>{html.escape(v.name)}</td><td class="{cls}">{word}</td>'
                f"<td>{html.escape(key_figures(v))}</td></tr>"
            )
        out.append("</table>")
        failures = [(v.name, f) for v in result.verdicts for f in v.failures]
        if failures:
            out.append(
                "<h3>Failures</h3><ul>"
                + "".join(f"<li><b>{html.escape(n)}</b>: {html.escape(f)}</li>" for n, f in failures)
                + "</ul>"
            )
    notes = physics_model_lines(result.report)
    if notes:
        out.append(
            '<h2>Physics model</h2><ul id="physics-model">'
            + "".join(f"<li>{html.escape(line)}</li>" for line in notes)
            + "</ul>"
        )
    if animation is not None:
        out.append(
            f'<h2>The run</h2><img id="animation" alt="animation of the run" src="{_data_uri(animation, "image/gif")}">'
        )
    if strip_png is not None:
        out.append(
            f'<h2>Key frames</h2><img id="key-frames" alt="key frames" src="{_data_uri(strip_png, "image/png")}">'
        )
    recorded = record_only_tasks(s)
    tasks = result.report["tasks"]
    if tasks:
        out.append(
            "<h2>Tasks</h2><table><tr><th>task</th><th>type</th><th>initial error</th>"
            "<th>final error</th><th>largest error</th></tr>"
        )
        for name, t in tasks.items():
            if name in recorded:
                out.append(
                    f"<tr><td>{html.escape(name)}</td><td>{html.escape(t['type'])}</td>"
                    f'<td class="recorded" colspan="3">recorded only (not controlled)</td></tr>'
                )
                continue
            cells = "".join(
                f"<td>{'–' if t[k] is None else f'{t[k]:.4g}'}</td>"
                for k in ("initial_error", "final_error", "max_error")
            )
            out.append(f"<tr><td>{html.escape(name)}</td><td>{html.escape(t['type'])}</td>{cells}</tr>")
        out.append("</table>")
    series = result.report["series"]["tasks"]
    errors = {
        name: (series["t"], series[f"{name}.error"])
        for name in tasks
        if name not in recorded and f"{name}.error" in series
    }
    plots = [
        svg_plot(errors, title="task errors toward their goals", ylabel="error [m, rad]", log=True),
        svg_plot(_margin_series(result.verdicts), title="physics margins", ylabel="[mm]", zero_line=True),
    ]
    plots = [p for p in plots if p]
    if plots:
        out.append('<h2>Plots</h2><div id="plots">' + "\n".join(plots) + "</div>")
    goals = next((v for v in result.verdicts if v.name == "goals"), None)
    if goals is not None and goals.figures.get("judgements"):
        out.append(_goals_table(goals.figures))
    if result.verdicts:
        out.append("<h2>Figures</h2>")
        for v in result.verdicts:
            out.append(f"<details><summary>{html.escape(v.name)}</summary>{_figures_table(v.figures)}</details>")
    versions = ", ".join(f"{k} {v}" for k, v in result.report.get("versions", {}).items())
    out.append(f'<p class="meta">{html.escape(versions)}</p></body></html>')
    return "\n".join(out) + "\n"


def write_html(
    path: str | Path, result: Any, *, animation: bytes | None = None, strip_png: bytes | None = None
) -> Path:
    """Write :func:`report_html` to ``path``, atomically; returns the path.

    Raises:
        OutputError: the file cannot be written.
    """
    from actionframes.report.outputs import write_atomic

    return write_atomic(path, report_html(result, animation=animation, strip_png=strip_png), option="--html")


__all__ = ["report_html", "write_html", "svg_plot", "PASS_BG", "FAIL_BG"]
