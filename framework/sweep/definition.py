"""Sweep files (TOML): many variants of one scenario, for maps of where a motion works.

A sweep names a scenario and one or more *axes*; each axis sets one dotted key of the
scenario to a list of values. The axes combine as a full grid (or, with ``combine =
"zip"``, element by element); each combination is a *variant*, a complete scenario run
headless (:mod:`actionframes.sweep.execution` runs them, in-process or on Dask). Like a
scenario, the file is data only::

    [sweep]
    scenario = "demo.toml"       # relative to this file, or a shipped scenario's name ("demo")
    seed = 0                     # of the random axes
    combine = "grid"             # grid (every combination, the first axis slowest) or zip
    timeout = 600.0              # [s] of wall time per variant; a slower one is recorded as timed out
    map = ["balance.min_cop_margin", "tasks.reach.final_error"]   # figures mapped in map.png

    [[sweep.axes]]
    key = "tasks.reach.schedule.1.target.0"   # [[tasks]] entries by name, list entries by index
    name = "x"                   # the column in results.csv (default: the key)
    grid = { start = 0.2, stop = 0.5, num = 7 }   # evenly spaced, both ends included

    [[sweep.axes]]
    key = "simulation.control_rate"
    values = [240, 1000]         # any TOML values ...
    # ... or random = { low = 0.7, high = 1.2, num = 10 }: uniform samples (seeded by seed)
    # grid and random also take arrays as start/stop or low/high: vectors, element-wise

A key walks the scenario's tables: ``tasks.reach`` is the ``[[tasks]]`` entry named
``reach`` (an index also works, ``criteria.0``), ``schedule.1`` the second waypoint,
``target.0`` a target's first element. Every table on the way must exist in the scenario;
the last key may be new when it is a valid key there (a task's ``gain``, say).

Every variant is checked before anything runs: each axis value is applied alone to the
scenario, which is then parsed and built (so a wrong type, range, target length or
parameter names the axis, the value and the first variant with it), and every full
variant is parsed. Errors are :class:`SweepError`, one line naming the file, the axis or
variant and the key.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
import json
import math
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from actionframes.errors import ActionFramesError, suggest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

SWEEP_KEYS = ("scenario", "seed", "combine", "timeout", "map", "axes")
AXIS_KEYS = ("key", "name", "values", "grid", "random")
COMBINE = ("grid", "zip")
#: Most variants a sweep may have (and values an axis may have): beyond, the variants
#: alone would not fit in memory, let alone run (at ~1 s each, 10⁶ take 12 days on 1 core).
MAX_VARIANTS = 1_000_000
#: Grid values are rounded to this many decimals, so that 0.1 steps print as 0.3, not 0.30000000000000004.
GRID_DECIMALS = 12


class SweepError(ActionFramesError):
    """A sweep file is malformed or one of its variants is not a valid scenario; the
    message names the file, the axis or variant, and the key."""


@dataclass(frozen=True)
class Axis:
    """One ``[[sweep.axes]]`` entry: the scenario ``key`` it sets, its column ``name``
    and its ``values`` (plain TOML data)."""

    key: str
    name: str
    values: tuple[Any, ...]
    where: str


@dataclass(frozen=True)
class Variant:
    """One combination of axis values.

    Attributes:
        id: ``v0000``, ``v0001``, ... in grid order (the first axis slowest).
        index: the index of each axis' value.
        values: axis name → value.
        text: the variant's scenario as TOML text.
    """

    id: str
    index: tuple[int, ...]
    values: Mapping[str, Any]
    text: str


@dataclass(frozen=True)
class Sweep:
    """A validated sweep file.

    Attributes:
        path: the sweep file; scenario_path: the scenario it varies.
        data: the scenario's TOML document, before any axis is applied.
        timeout: [s] of wall time allowed to one variant.
        map: CSV columns mapped in ``map.png`` (empty: the default figure).
    """

    path: Path
    text: str
    scenario_path: Path
    data: Mapping[str, Any]
    seed: int
    combine: str
    timeout: float
    map: tuple[str, ...]
    axes: tuple[Axis, ...]
    variants: tuple[Variant, ...]

    @property
    def label(self) -> str:
        return str(self.path)

    @property
    def shape(self) -> tuple[int, ...]:
        """Values per axis (a grid), or (number of variants,) when zipped."""
        return tuple(len(a.values) for a in self.axes) if self.combine == "grid" else (len(self.variants),)


# ----------------------------------------------------------------------------------------
# TOML out: the variants' scenarios are parsed by the scenario validator, which reads text
# ----------------------------------------------------------------------------------------
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else json.dumps(key, ensure_ascii=False)


def toml_value(value: Any) -> str:
    """A TOML inline value (one line) for plain data: tables, arrays, strings, numbers, booleans."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # JSON's escapes are all valid in TOML basic strings
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{_toml_key(str(k))} = {toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as TOML")


def toml_dumps(data: Mapping[str, Any]) -> str:
    """A TOML document of ``key = inline value`` lines; ``tomllib.loads`` gives ``data`` back."""
    return "".join(f"{_toml_key(str(k))} = {toml_value(v)}\n" for k, v in data.items())


# ----------------------------------------------------------------------------------------
# dotted keys into the scenario
# ----------------------------------------------------------------------------------------
def _child(node: Any, part: str, path: str) -> Any:
    """The entry ``part`` of a table (by key) or of an array (by index, or by ``name``)."""
    if isinstance(node, dict):
        if part not in node:
            raise KeyError(f"'{path}' has no key '{part}'{suggest(part, list(node))}")
        return node[part]
    if isinstance(node, list):
        if re.fullmatch(r"\d+", part):
            i = int(part)
            if i >= len(node):
                raise KeyError(f"'{path}' has {len(node)} entries (index 0 to {len(node) - 1}), not index {i}")
            return node[i]
        names = [e["name"] for e in node if isinstance(e, dict) and isinstance(e.get("name"), str)]
        if part in names:
            return node[names.index(part)]
        raise KeyError(f"'{path}' has no entry named '{part}'{suggest(part, names)} (or give an index)")
    raise KeyError(f"'{path}' is {_kind(node)}, not a table or an array")


def _kind(v: Any) -> str:
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        dict: "a table",
        list: "an array",
    }.get(type(v), type(v).__name__)


#: Top-level tables a key may address although the scenario leaves them out (all defaults).
_OPTIONAL_TABLES = ("simulation", "solver", "validators", "report", "render")


def resolve(data: dict[str, Any], key: str) -> tuple[Any, str | int]:
    """The table or array holding a dotted ``key``'s last part, and that part (a key or an index).

    An optional top-level table the scenario leaves out (``[simulation]``, ...) is added
    to ``data`` empty.

    Raises:
        KeyError: a table or entry on the way does not exist (the message says which).
    """
    parts = key.split(".")
    if not key or any(p == "" for p in parts):
        raise KeyError(f"'{key}' is not a dotted key (e.g. tasks.reach.target)")
    node: Any = data
    for n, part in enumerate(parts[:-1]):
        if n == 0 and part not in data:
            from actionframes.scenario.definition import TABLES

            if part not in _OPTIONAL_TABLES:
                raise KeyError(f"the scenario has no table [{part}]{suggest(part, TABLES)}")
            data[part] = {}  # an optional table the scenario leaves at its defaults
        node = _child(node, part, ".".join(parts[:n]) or "the scenario")
    last = parts[-1]
    where = ".".join(parts[:-1]) or "the scenario"
    if isinstance(node, list):
        if not re.fullmatch(r"\d+", last):
            _child(node, last, where)  # raises, naming the entries
            raise KeyError(f"'{where}' is an array: address its entries by index")  # pragma: no cover
        _child(node, last, where)
        return node, int(last)
    if not isinstance(node, dict):
        raise KeyError(f"'{where}' is {_kind(node)}, not a table or an array")
    if not parts[:-1] and last not in node:  # a whole table the scenario does not have
        from actionframes.scenario.definition import TABLES

        if last not in TABLES:
            raise KeyError(f"the scenario has no table [{last}]{suggest(last, TABLES)}")
    return node, last


def apply(data: Mapping[str, Any], assignments: Sequence[tuple[str, Any]]) -> dict[str, Any]:
    """A deep copy of a scenario document with each ``(dotted key, value)`` set."""
    out = copy.deepcopy(dict(data))
    for key, value in assignments:
        node, part = resolve(out, key)
        node[part] = copy.deepcopy(value)
    return out


# ----------------------------------------------------------------------------------------
# reading the sweep file
# ----------------------------------------------------------------------------------------
def shipped_scenarios() -> list[str]:
    """Names of the scenarios shipped in ``actionframes/scenarios`` (without ``.toml``)."""
    folder = resources.files("actionframes") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _scenario_path(file: str, base: Path, name: str) -> Path:
    path = (base / name).resolve()
    if path.is_file():
        return path
    stem = name[:-5] if name.endswith(".toml") else name
    if "/" not in name and stem in shipped_scenarios():
        return Path(str(resources.files("actionframes") / "scenarios" / f"{stem}.toml"))
    raise SweepError(
        f"{file}: [sweep] key 'scenario': no such file {str(path)!r} and no shipped scenario {stem!r}"
        f"{suggest(stem, shipped_scenarios())}"
    )


def _plain(v: Any) -> Any:
    """numpy scalars and arrays as plain Python data."""
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def _range_ends(file: str, where: str, table: Mapping, a: str, b: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """The two ends of a grid or random range (numbers or equal-length arrays of numbers)."""
    ends = []
    for k in (a, b):
        if k not in table:
            raise SweepError(f"{file}: {where}: key '{k}' is required")
        v = table[k]
        flat = v if isinstance(v, list) else [v]
        if not flat or any(
            isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in flat
        ):
            raise SweepError(f"{file}: {where}: key '{k}' must be a finite number or an array of them, got {v!r}")
        ends.append(np.asarray(flat, dtype=float))
    if ends[0].shape != ends[1].shape:
        raise SweepError(
            f"{file}: {where}: '{a}' and '{b}' must have the same length, got {len(ends[0])} and {len(ends[1])}"
        )
    return ends[0], ends[1], isinstance(table[a], list)


def _count(file: str, where: str, table: Mapping) -> int:
    n = table.get("num")
    if n is None:
        raise SweepError(f"{file}: {where}: key 'num' is required (the number of values)")
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_VARIANTS:
        raise SweepError(f"{file}: {where}: key 'num' must be an integer ≥ 1 (and ≤ {MAX_VARIANTS}), got {n!r}")
    return n


def _axis_values(file: str, where: str, raw: Mapping, seed: int, index: int) -> tuple[Any, ...]:
    given = [k for k in ("values", "grid", "random") if k in raw]
    if len(given) != 1:
        raise SweepError(
            f"{file}: {where}: give exactly one of values, grid or random"
            + (f", not {' and '.join(given)}" if given else "")
        )
    kind = given[0]
    spec = raw[kind]
    if kind == "values":
        if not isinstance(spec, list):
            raise SweepError(f"{file}: {where} key 'values': must be an array of values, got {_kind(spec)} {spec!r}")
        if not spec:
            raise SweepError(f"{file}: {where} key 'values': the axis is empty (give at least one value)")
        return tuple(spec)
    label = f"{where} key '{kind}'"
    if not isinstance(spec, dict):
        raise SweepError(f"{file}: {label}: must be a table, got {_kind(spec)} {spec!r}")
    keys = ("start", "stop", "num") if kind == "grid" else ("low", "high", "num")
    unknown = [k for k in spec if k not in keys]
    if unknown:
        raise SweepError(f"{file}: {label}: unknown key '{unknown[0]}'{suggest(unknown[0], keys)}")
    lo, hi, vector = _range_ends(file, label, spec, keys[0], keys[1])
    n = _count(file, label, spec)
    if kind == "grid":
        points = np.round(np.linspace(lo, hi, n), GRID_DECIMALS) + 0.0  # + 0.0: no negative zeros
    else:
        if np.any(hi < lo):
            raise SweepError(f"{file}: {label}: 'high' must not be below 'low'")
        points = np.random.default_rng([seed, index]).uniform(lo, hi, size=(n, lo.size))
    return tuple(_plain(p) if vector else float(p[0]) for p in points)


def load(path: str | Path) -> Sweep:
    """Read and validate a sweep file, its scenario and every variant.

    Raises:
        SweepError: the file is missing or malformed, an axis addresses a key the scenario
            does not have, or a variant is not a valid scenario; the message names the
            file, the axis (or variant) and the key.
    """
    path = Path(path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(f"{file}: no such sweep file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{file}: cannot read the sweep file: {exc}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"{file}: not valid TOML: {exc}") from None
    unknown = [k for k in doc if k != "sweep"]
    if unknown:
        raise SweepError(f"{file}: unknown table [{unknown[0]}] (a sweep file holds one [sweep] table)")
    raw = doc.get("sweep")
    if not isinstance(raw, dict):
        raise SweepError(f"{file}: the [sweep] table is required (scenario = ..., and [[sweep.axes]])")
    unknown = [k for k in raw if k not in SWEEP_KEYS]
    if unknown:
        raise SweepError(f"{file}: [sweep] key '{unknown[0]}': unknown key{suggest(unknown[0], SWEEP_KEYS)}")
    scenario = raw.get("scenario")
    if not isinstance(scenario, str):
        raise SweepError(
            f"{file}: [sweep] key 'scenario': is required, a scenario file or a shipped scenario's "
            f"name ({', '.join(shipped_scenarios())})"
        )
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SweepError(f"{file}: [sweep] key 'seed': must be an integer ≥ 0, got {seed!r}")
    combine = raw.get("combine", "grid")
    if combine not in COMBINE:
        raise SweepError(f"{file}: [sweep] key 'combine': unknown value {combine!r}{suggest(combine, COMBINE)}")
    timeout = raw.get("timeout", 600.0)
    if (
        isinstance(timeout, bool)
        or not isinstance(timeout, (int, float))
        or not timeout > 0
        or not math.isfinite(timeout)
    ):
        raise SweepError(f"{file}: [sweep] key 'timeout': must be a number > 0 [s], got {timeout!r}")
    mapped = raw.get("map", [])
    if isinstance(mapped, str):
        mapped = [mapped]
    if not isinstance(mapped, list) or not all(isinstance(m, str) for m in mapped):
        raise SweepError(f"{file}: [sweep] key 'map': must be an array of results.csv columns, got {mapped!r}")

    from actionframes.scenario.definition import load as load_scenario

    scenario_path = _scenario_path(file, path.parent, scenario)
    base = load_scenario(scenario_path)  # a bad scenario names its own file
    axes = _axes(file, raw.get("axes"), seed, base.data)
    if combine == "zip" and len({len(a.values) for a in axes}) > 1:
        lengths = ", ".join(f"{a.name} {len(a.values)}" for a in axes)
        raise SweepError(f'{file}: [sweep] combine = "zip" needs axes of equal length, got {lengths}')
    count = math.prod(len(a.values) for a in axes) if combine == "grid" else len(axes[0].values)
    if count > MAX_VARIANTS:
        raise SweepError(
            f"{file}: [[sweep.axes]]: {count} variants ({' × '.join(str(len(a.values)) for a in axes)}), "
            f"more than {MAX_VARIANTS}; split the sweep"
        )
    sweep = Sweep(
        path,
        text,
        scenario_path,
        base.data,
        seed,
        combine,
        float(timeout),
        tuple(mapped),
        axes,
        _variants(axes, combine),
    )
    return dataclasses.replace(sweep, variants=_validate(sweep))


def _axes(file: str, raw: Any, seed: int, data: Mapping[str, Any]) -> tuple[Axis, ...]:
    if not isinstance(raw, list) or not raw or not all(isinstance(a, dict) for a in raw):
        raise SweepError(f"{file}: [[sweep.axes]]: give at least one axis (a table with key and values)")
    axes = []
    for i, a in enumerate(raw):
        key = a.get("key")
        where = f"[[sweep.axes]] #{i + 1}" + (f" ({key!r})" if isinstance(key, str) else "")
        unknown = [k for k in a if k not in AXIS_KEYS]
        if unknown:
            raise SweepError(f"{file}: {where} key '{unknown[0]}': unknown key{suggest(unknown[0], AXIS_KEYS)}")
        if not isinstance(key, str) or not key:
            raise SweepError(
                f"{file}: {where} key 'key': is required, a dotted key into the scenario (e.g. tasks.reach.target)"
            )
        name = a.get("name", key)
        if not isinstance(name, str) or not name:
            raise SweepError(f"{file}: {where} key 'name': must be a non-empty string, got {name!r}")
        try:
            resolve(copy.deepcopy(dict(data)), key)
        except KeyError as exc:
            raise SweepError(f"{file}: {where} key 'key': {exc.args[0]}") from None
        axes.append(Axis(key, name, _axis_values(file, where, a, seed, i), where))
    for what in ("key", "name"):
        seen = [getattr(a, what) for a in axes]
        dup = next((s for s in seen if seen.count(s) > 1), None)
        if dup is not None:
            raise SweepError(f"{file}: [[sweep.axes]]: two axes have the {what} {dup!r}")
    return tuple(axes)


def _variants(axes: Sequence[Axis], combine: str) -> tuple[Variant, ...]:
    if combine == "grid":
        indices = list(itertools.product(*(range(len(a.values)) for a in axes)))
    else:
        indices = [(k,) * len(axes) for k in range(len(axes[0].values))]
    width = max(4, len(str(len(indices) - 1)))
    return tuple(
        Variant(f"v{n:0{width}d}", idx, {a.name: a.values[k] for a, k in zip(axes, idx)}, "")
        for n, idx in enumerate(indices)
    )


def _validate(sweep: Sweep) -> tuple[Variant, ...]:
    """Each axis value alone, parsed and built; then every full variant, parsed.

    Returns the variants with their scenario text."""
    from actionframes.scenario.definition import build, parse

    file = sweep.label
    for i, axis in enumerate(sweep.axes):
        for k, value in enumerate(axis.values):
            first = next(v for v in sweep.variants if v.index[i] == k)
            text = toml_dumps(apply(sweep.data, [(axis.key, value)]))
            try:
                build(parse(text, path=sweep.scenario_path))
            except ActionFramesError as exc:
                raise SweepError(
                    f"{file}: {axis.where} value {_short(value)} (variant {first.id}): {one_line(exc)}"
                ) from None
    out = []
    for variant in sweep.variants:
        assignments = [(a.key, a.values[k]) for a, k in zip(sweep.axes, variant.index)]
        text = toml_dumps(apply(sweep.data, assignments))
        try:
            parse(text, path=sweep.scenario_path)
        except ActionFramesError as exc:
            values = ", ".join(f"{n} = {_short(v)}" for n, v in variant.values.items())
            raise SweepError(f"{file}: variant {variant.id} ({values}): {one_line(exc)}") from None
        out.append(dataclasses.replace(variant, text=text))
    return tuple(out)


def _short(value: Any) -> str:
    text = toml_value(value)
    return text if len(text) <= 60 else text[:57] + "..."


def one_line(message: object) -> str:
    """A message on one line: its non-empty lines stripped and joined by "; " (for a table cell)."""
    return "; ".join(part.strip() for part in str(message).splitlines() if part.strip())


__all__ = [
    "Sweep",
    "Axis",
    "Variant",
    "SweepError",
    "load",
    "apply",
    "resolve",
    "toml_dumps",
    "toml_value",
    "shipped_scenarios",
    "SWEEP_KEYS",
    "AXIS_KEYS",
    "COMBINE",
]
