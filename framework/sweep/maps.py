"""``map.png`` of a sweep: each variant's outcome, and chosen figures, over the axes.

One axis: a strip of outcomes and, per figure, the figure over the axis' values. Two axes:
maps with the first axis across and the second up. More axes: small multiples, one row of
maps (the first two axes) per combination of the others. Zipped axes are drawn as one
axis, the variants in order. Needs matplotlib (the ``plot`` and ``sweep`` extras).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from actionframes.sweep.definition import Sweep, SweepError, toml_value
from actionframes.sweep.table import row

#: Outcome → (code, colour) of the outcome maps.
OUTCOMES = {
    "passed": (0, "#3a9d5d"),
    "failed": (1, "#d1495b"),
    "ran": (2, "#6c8ebf"),
    "rejected": (3, "#edae49"),
    "crashed": (4, "#222222"),
    "timeout": (5, "#7b5ea7"),
    "not run": (6, "#ffffff"),
}
#: The figure mapped when the sweep file names none, in order of preference.
DEFAULT_FIGURES = ("balance.min_cop_margin",)
MAX_PANELS = 48
#: Colour of a cell without a finite figure (a run without it, or a margin of −inf: no support).
NO_VALUE = "#d9d9d9"


def figures_to_map(sweep: Sweep, cols: Sequence[str], physics_cols: Sequence[str] | None = None) -> list[str]:
    """The results.csv columns to map: the sweep's ``map``, else the min CoP margin (with
    the balance check), else the first task's final error.

    Args:
        cols: the columns of this run; physics_cols: those with physics (the figures
            ``map`` may name; default ``cols``). A figure of the checks is left out of a
            run without physics.

    Raises:
        SweepError: ``map`` names a column results.csv does not have (or that is not a figure).
    """
    axes = {a.name for a in sweep.axes}
    numeric = [c for c in cols if "." in c and c not in axes]
    valid = [c for c in (physics_cols or cols) if "." in c and c not in axes]
    for name in sweep.map:
        if name not in valid:
            from actionframes.errors import suggest

            raise SweepError(
                f"{sweep.label}: [sweep] key 'map': {name!r} is not a figure of results.csv{suggest(name, valid)}"
            )
    if [m for m in sweep.map if m in numeric]:
        return [m for m in sweep.map if m in numeric]
    first = next((c for c in DEFAULT_FIGURES if c in numeric), None) or next(
        (c for c in numeric if c.endswith(".final_error")), None
    )
    return [first] if first is not None else []


def _label(v: Any) -> str:
    if isinstance(v, float) and not isinstance(v, bool):
        return f"{v:.4g}"
    text = toml_value(v)
    return text if len(text) <= 18 else text[:16] + "…"


def _number(v: Any) -> float:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v) if math.isfinite(v) else math.nan
    return math.nan


def _figure_value(record: Mapping[str, Any], column: str) -> float:
    cell = row(record, [column])[0]
    if cell in ("", "true", "false"):
        return {"": math.nan, "true": 1.0, "false": 0.0}[cell]
    try:
        return _number(float(cell))
    except ValueError:
        return math.nan


def draw(sweep: Sweep, records: Mapping[str, Mapping[str, Any]], figures: Sequence[str], path: str | Path) -> None:
    """Write the map of a sweep's records (variant id → record) to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    shape = sweep.shape
    axes = sweep.axes if sweep.combine == "grid" else sweep.axes[:1]
    index_of: dict[str, tuple[int, ...]]
    if sweep.combine == "zip":
        index_of = {v.id: (n,) for n, v in enumerate(sweep.variants)}
        labels = [[_label(v.values[axes[0].name]) for v in sweep.variants]]
    else:
        index_of = {v.id: v.index for v in sweep.variants}
        labels = [[_label(x) for x in a.values] for a in axes]
    outcome = np.full(shape, OUTCOMES["not run"][0], dtype=float)
    values = {f: np.full(shape, np.nan) for f in figures}
    for vid, rec in records.items():
        idx = index_of[vid]
        outcome[idx] = OUTCOMES.get(rec.get("outcome", ""), OUTCOMES["crashed"])[0]
        for f in figures:
            values[f][idx] = _figure_value(rec, f)
    if len(shape) == 1:  # a 1-d map is a 2-d one with one row
        outcome, values = outcome[:, None], {f: v[:, None] for f, v in values.items()}
        labels = labels + [[""]]
    rest = [range(n) for n in outcome.shape[2:]]
    combos = list(itertools.product(*rest))[:MAX_PANELS]
    ncols = 1 + len(figures)
    size = (4.2 * ncols, 3.6 * len(combos) if outcome.shape[1] > 1 else 1.2 + 2.4 * (len(figures) > 0))
    one_d = outcome.shape[1] == 1
    fig, grid = plt.subplots(len(combos), ncols, figsize=size, squeeze=False, constrained_layout=True)
    cmap = ListedColormap([c for _, c in sorted(OUTCOMES.values())])
    figure_cmap = matplotlib.colormaps["viridis"].with_extremes(bad=NO_VALUE)
    xname = axes[0].name if sweep.combine == "grid" else " / ".join(a.name for a in sweep.axes)
    yname = axes[1].name if len(axes) > 1 and sweep.combine == "grid" else ""

    def ticks(ax, which: str, texts: list[str]) -> None:
        step = max(1, math.ceil(len(texts) / 8))
        pos = list(range(0, len(texts), step))
        (ax.set_xticks if which == "x" else ax.set_yticks)(pos)
        (ax.set_xticklabels if which == "x" else ax.set_yticklabels)([texts[p] for p in pos], fontsize=7)

    for r, combo in enumerate(combos):
        sel: tuple[slice | int, ...] = (slice(None), slice(None), *combo)
        title = ", ".join(f"{a.name} = {_label(a.values[k])}" for a, k in zip(axes[2:], combo))
        ax = grid[r][0]
        ax.imshow(
            outcome[sel].T,
            origin="lower",
            cmap=cmap,
            vmin=-0.5,
            vmax=len(OUTCOMES) - 0.5,
            interpolation="nearest",
            aspect="auto",
        )
        ax.set_title("outcome" + (f" ({title})" if title else ""), fontsize=9)
        for c, f in enumerate(figures, start=1):
            ax = grid[r][c]
            data = values[f][sel]
            if one_d:
                x = np.arange(data.shape[0])
                ax.plot(x, data[:, 0], color="#555555", lw=1, zorder=1)
                colours = [cmap(int(o)) for o in outcome[sel][:, 0]]
                ax.scatter(x, data[:, 0], c=colours, edgecolors="#333333", s=28, zorder=2)
                ax.set_ylabel(f, fontsize=8)
            else:
                im = ax.imshow(data.T, origin="lower", cmap=figure_cmap, interpolation="nearest", aspect="auto")
                fig.colorbar(im, ax=ax, shrink=0.85).ax.tick_params(labelsize=7)
                bad = np.argwhere(outcome[sel] != OUTCOMES["passed"][0])
                if bad.size:  # every variant that did not pass, crossed out
                    ax.scatter(bad[:, 0], bad[:, 1], marker="x", s=14, color="white", linewidths=0.8)
            ax.set_title(f + (f" ({title})" if title else ""), fontsize=9)
        for ax in grid[r]:
            ticks(ax, "x", labels[0])
            ax.set_xlabel(xname, fontsize=8)
            if not one_d:
                ticks(ax, "y", labels[1])
                ax.set_ylabel(yname, fontsize=8)
            elif ax is grid[r][0]:
                ax.set_yticks([])
    present = sorted({int(o) for o in outcome.ravel()})
    names = {code: name for name, (code, _) in OUTCOMES.items()}
    handles = [Patch(facecolor=cmap(k), edgecolor="#333333", label=names[k]) for k in present]
    ran = outcome != OUTCOMES["not run"][0]
    if any(np.isnan(v[ran]).any() for v in values.values()):
        handles.append(Patch(facecolor=NO_VALUE, edgecolor="#333333", label="no figure (e.g. no support left)"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8, frameon=False)
    if len(list(itertools.product(*rest))) > MAX_PANELS:
        fig.suptitle(f"first {MAX_PANELS} combinations of the axes after the second", fontsize=9)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


__all__ = ["draw", "figures_to_map", "OUTCOMES"]
