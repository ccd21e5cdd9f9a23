"""Random mutations of the shipped scenarios through ``actionframes run --no-physics``.

Whatever the mutation (a key deleted or misspelt, a value of another type, NaN, a
negative or huge number, an unknown name, an unknown key), the command keeps its
contract: exit status 0, 1 or 2 only (never 3, an internal error), no traceback, a
one-line message for bad input, and no partial report file.

CI runs a short, deterministic form; ``ACTIONFRAMES_FUZZ_EXAMPLES=500`` runs a longer,
random one.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from actionframes import cli
from actionframes.scenario.definition import tomllib  # tomli before Python 3.11
from actionframes.sweep.definition import toml_dumps

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "examples").glob("*.toml")) + sorted((ROOT / "framework" / "scenarios").glob("*.toml"))
DURATION = 0.03  # [s]: a few ticks, so that each run is short

#: The progress lines on a non-terminal stderr, and the first run's note.
PROGRESS = re.compile(
    r"^(\S+: +\d+% after \d+\.\d s(, \d+ s left)?|compiling kernels \(first run only, ~\d+ s\)"
    r"|kernels compiled in \d+ s \(cached for the next runs\))$"
)

LONG = int(os.environ.get("ACTIONFRAMES_FUZZ_EXAMPLES", "0") or 0)


# TOML out (tomllib only reads): the sweeps' writer
dumps = toml_dumps


# ----------------------------------------------------------------------------------------
# the seeds: the shipped scenarios, shortened
# ----------------------------------------------------------------------------------------
def _scale_times(node: Any, factor: float, inside_schedule: bool = False) -> None:
    if isinstance(node, dict):
        for k, v in node.items():
            if (
                inside_schedule
                and k in ("time", "duration")
                and isinstance(v, (int, float))
                and not isinstance(v, bool)
            ):
                node[k] = round(v * factor, 6)
            else:
                _scale_times(v, factor, inside_schedule or k == "schedule")
    elif isinstance(node, list):
        for v in node:
            _scale_times(v, factor, inside_schedule)


def shortened(path: Path) -> dict:
    """The scenario with its run shortened to DURATION and its schedules scaled to fit."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    sim = doc.setdefault("simulation", {})
    factor = DURATION / float(sim.get("duration", 3.0))
    sim["duration"] = DURATION
    _scale_times(doc, factor)
    robot = doc.get("robot", {})
    if "urdf" in robot:  # keep relative URDF paths valid from the temporary folder
        robot["urdf"] = str((path.parent / robot["urdf"]).resolve())
    return doc


SEEDS = {p.name: shortened(p) for p in SOURCES}


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key and index path in the document."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out.extend(_paths(v, prefix + (k,)))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out.extend(_paths(v, prefix + (i,)))
    return out


def _parent(doc: Any, path: tuple) -> Any:
    for p in path[:-1]:
        doc = doc[p]
    return doc


WEIRD_VALUES = st.sampled_from(
    [
        math.nan,
        math.inf,
        -math.inf,
        -1,
        -1.0,
        0,
        0.0,
        1e-12,
        1e308,
        -1e308,
        10**12,
        2**63 - 1,
        -(2**63),
        "",
        "nonsense",
        "r_hnd",
        "position",
        True,
        False,
        [],
        [1.0],
        [1.0, 2.0],
        [0.0, 0.0, 0.0, 0.0],
        [[1.0, 2.0]],
        ["a", "b"],
        {},
        {"x": 1},
    ]
)

MUTATION = st.sampled_from(["delete", "replace", "typo", "unknown key", "negate", "scale", "misspell", "wrap"])


@st.composite
def mutated(draw) -> tuple[str, dict, list]:
    name = draw(st.sampled_from(sorted(SEEDS)))
    doc = json.loads(json.dumps(SEEDS[name]))  # a deep copy (no NaN in the seeds)
    done = []
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _parent(doc, path)
        key = path[-1]
        kind = draw(MUTATION)
        if kind == "delete":
            del parent[key]
        elif kind == "replace":
            parent[key] = copy.deepcopy(draw(WEIRD_VALUES))
        elif kind == "typo" and isinstance(key, str):
            at = draw(st.integers(0, len(key)))
            parent[key[:at] + draw(st.sampled_from("xz_")) + key[at:]] = parent.pop(key)
        elif kind == "unknown key" and isinstance(parent[key], dict):
            parent[key]["surely_unknown"] = copy.deepcopy(draw(WEIRD_VALUES))
        elif (
            kind in ("negate", "scale") and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool)
        ):
            parent[key] = -parent[key] if kind == "negate" else parent[key] * draw(st.sampled_from([0, 1e-3, 1e3, 1e9]))
        elif kind == "misspell" and isinstance(parent[key], str):  # an unknown name: body, joint, type, ...
            parent[key] = parent[key][:-1] + draw(st.sampled_from("xz_")) if parent[key] else "x"
        elif kind == "wrap":  # a value of another shape: x → [x], [x] → x
            value = parent[key]
            parent[key] = value[0] if isinstance(value, list) and value else [value]
        else:
            continue
        done.append((kind, path))
    return name, doc, done


def check_contract(name: str, doc: dict, done: list) -> int:
    """Run the scenario and assert the contract; returns the exit status."""
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        scenario = folder / name
        scenario.write_text(dumps(doc), encoding="utf-8")
        report = folder / "report.json"
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(["run", str(scenario), "--no-physics", "--report", str(report)])
        out, err = out.getvalue(), err.getvalue()
        context = f"{name} after {done}: exit {code}\n{err}"
        assert code in (0, 1, 2), context  # without physics only the goals are checked (1: one missed); never 3
        assert "Traceback" not in out + err, context
        messages = [line for line in err.splitlines() if not PROGRESS.match(line)]
        if code == 2:  # one line (after the progress lines when the trouble shows only during the run)
            assert out == "" and len(messages) == 1 and messages[0].startswith("actionframes: error: "), context
            assert err.endswith(messages[0] + "\n"), context
            assert not report.exists(), context
        else:
            data = json.loads(report.read_text(encoding="utf-8"))  # a whole report
            assert (code == 1) == (data["passed"] is False), context  # 1 only for a goal the report says missed
        leftovers = [p.name for p in folder.iterdir() if p.name not in (name, "report.json")]
        assert leftovers == [], context
    return code


def test_the_seeds_run_as_they_are():
    for name, doc in SEEDS.items():
        check_contract(name, doc, [])


@settings(
    max_examples=LONG or 60,
    deadline=None,
    derandomize=not LONG,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(mutated())
def test_mutated_scenarios_keep_the_exit_status_contract(case):
    event(f"exit {check_contract(*case)}")
