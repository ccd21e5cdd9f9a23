"""One row of a sweep's results.csv: a variant's record (its axis values, status and
report) read out column by column.

Both the runner of a sweep (which writes the table) and its maps (which colour cells by
the table's figures) read records this way.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value, separators=(", ", ": "))
    return str(value)


def row(record: Mapping[str, Any], cols: Sequence[str]) -> list[str]:
    """The results.csv row of a record."""
    report = record.get("report") or {}
    verdicts = {v["name"]: v for v in report.get("verdicts", [])}
    tasks = report.get("tasks", {})
    out = []
    for c in cols:
        if c in record["values"]:
            value = record["values"][c]
        elif c in ("variant", "status", "outcome", "error", "wall_time"):
            value = record[c]
        elif c == "passed":
            value = report.get("passed")
        elif c in verdicts:
            value = "pass" if verdicts[c]["passed"] else "FAIL"
        elif c.startswith("tasks.") and c.endswith(".final_error"):
            value = tasks.get(c[len("tasks.") : -len(".final_error")], {}).get("final_error")
        elif "." in c and c.split(".", 1)[0] in verdicts:
            name, figure = c.split(".", 1)
            value = verdicts[name]["figures"].get(figure)
        else:
            value = None
        out.append(_cell(value))
    return out


__all__ = ["row"]
