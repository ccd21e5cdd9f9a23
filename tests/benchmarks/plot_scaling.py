"""Plot how the cost grows with the number of dofs and of collision pairs.

Usage: python tests/benchmarks/plot_scaling.py BENCH.json [OUT.png]

Reads a pytest-benchmark JSON (``--benchmark-json``) holding the benchmarks of
test_bench_scaling.py (and the collision criterion of test_bench_control.py) and draws two
panels of medians (the shaded band reaches down to the fastest round): by dofs (serial chains: forward pass, all-body Jacobians, solver step,
control step) and by collision pairs (the humanoid's full control step, the collision
criterion alone). Writes ``docs/performance_scaling.png`` by default. Needs matplotlib
(``pip install ".[plot]"``); it is not needed to run the benchmarks.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

DEFAULT_OUT = Path(__file__).resolve().parents[2] / "docs" / "performance_scaling.png"

#: panel → [(group, key in extra_info, label)]
PANELS = {
    "dofs": [
        ("scaling: control step", "dof", "control step (tip position task, joint limits)"),
        ("scaling: solver step", "dof", "solver step"),
        ("scaling: all-body Jacobians", "dof", "all-body Jacobians"),
        ("scaling: forward pass", "dof", "forward pass"),
    ],
    "pairs": [
        ("scaling: control step by collision pairs", "pairs", "humanoid control step"),
        ("collision criterion", "pairs", "collision criterion alone"),
    ],
}


def series(data: dict) -> dict[str, list[tuple[int, float, float]]]:
    """Group → sorted [(n, median µs, min µs)]."""
    out: dict[str, list[tuple[int, float, float]]] = defaultdict(list)
    wanted = {(g, k) for panel in PANELS.values() for g, k, _ in panel}
    for b in data["benchmarks"]:
        for g, k in wanted:
            if b.get("group") == g and k in b.get("extra_info", {}):
                out[g].append((int(b["extra_info"][k]), b["stats"]["median"] * 1e6, b["stats"]["min"] * 1e6))
    return {g: sorted(v) for g, v in out.items()}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0].startswith("-"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    try:
        import matplotlib
    except ImportError:
        print(
            "plot_scaling.py draws with matplotlib, which is not installed; "
            'install it with: pip install ".[plot]" (or pip install matplotlib)',
            file=sys.stderr,
        )
        return 2
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, NullFormatter

    with open(argv[0], encoding="utf-8") as f:
        data = json.load(f)
    found = series(data)
    if not found:
        print(
            f"plot_scaling.py: {argv[0]} holds none of the scaling benchmarks "
            f"(run tests/benchmarks/test_bench_scaling.py with --benchmark-enable)",
            file=sys.stderr,
        )
        return 1
    out = Path(argv[1]) if len(argv) > 1 else DEFAULT_OUT
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2), dpi=100)
    for ax, (panel, lines) in zip(axes, PANELS.items()):
        ticks: set[int] = set()
        for group, _, label in lines:
            points = found.get(group)
            if points:
                xs, ys, lows = zip(*points)
                ticks.update(xs)
                (line,) = ax.plot(xs, ys, marker="o", markersize=3, label=label)
                ax.fill_between(xs, lows, ys, color=line.get_color(), alpha=0.15, linewidth=0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(sorted(ticks))
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}" if f"{v:g}"[0] in "235" else ""))
        ax.set_xlabel("dofs (serial chain)" if panel == "dofs" else "collision pairs (humanoid, 35 dofs)")
        ax.set_ylabel("median [µs]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    machine = data.get("machine_info", {}).get("cpu", {}).get("brand_raw", "")
    fig.suptitle(
        f"Cost by dofs and by collision pairs ({machine}; medians, shaded down to the min)".replace("(; ", "("),
        fontsize=9,
    )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
