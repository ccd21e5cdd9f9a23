"""Print the benchmark table (median, min, and the ratio to the peer measured in the same run).

Usage: python tests/benchmarks/table.py BENCH.json [--markdown]

A benchmark names its peer with ``benchmark.extra_info["peer"] = "<other test name>"``;
the ratio is our median over the peer's, so < 1 means we are faster. Extra figures a
benchmark records (e.g. ``real_time_factor``) are shown in the last column.
"""

from __future__ import annotations

import json
import sys


def rows(data: dict) -> list[tuple[str, str, float, float, str, str]]:
    by_name = {b["name"]: b for b in data["benchmarks"]}
    out = []
    for b in data["benchmarks"]:
        median_us = b["stats"]["median"] * 1e6
        min_us = b["stats"]["min"] * 1e6
        info = dict(b.get("extra_info", {}))
        peer = info.pop("peer", None)
        ratio = ""
        if peer:
            if peer not in by_name:
                raise SystemExit(f"table.py: {b['name']} names peer {peer!r}, which did not run")
            ratio = f"{median_us / (by_name[peer]['stats']['median'] * 1e6):.2f}× {peer.removeprefix('test_bench_')}"
        extra = ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(info.items()))
        size = info.get("dof", info.get("pairs", 0))  # scaling series in order of size
        out.append(
            (
                (b.get("group") or "", size, median_us),
                (b.get("group") or "", b["name"].removeprefix("test_bench_"), median_us, min_us, ratio, extra),
            )
        )
    return [row for _, row in sorted(out, key=lambda r: r[0])]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    with open(argv[0], encoding="utf-8") as f:
        data = json.load(f)
    table = rows(data)
    header = ("group", "benchmark", "median [µs]", "min [µs]", "ratio to peer", "figures")
    if "--markdown" in argv:
        print("| " + " | ".join(header) + " |")
        print("|---|---|--:|--:|---|---|")
        for g, n, m, lo, r, e in table:
            print(f"| {g} | {n} | {m:,.1f} | {lo:,.1f} | {r} | {e} |")
    else:
        cells = [[g, n, f"{m:,.1f}", f"{lo:,.1f}", r, e] for g, n, m, lo, r, e in table]
        widths = [max(len(header[i]), *(len(c[i]) for c in cells)) for i in range(len(header))]
        print("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
        for c in cells:
            print(
                "  ".join(
                    [
                        c[0].ljust(widths[0]),
                        c[1].ljust(widths[1]),
                        c[2].rjust(widths[2]),
                        c[3].rjust(widths[3]),
                        c[4].ljust(widths[4]),
                        c[5],
                    ]
                ).rstrip()
            )
    machine = data.get("machine_info", {})
    print(
        f"\n{machine.get('cpu', {}).get('brand_raw', '')} · python {machine.get('python_version', '')} · "
        f"{data.get('datetime', '')}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
