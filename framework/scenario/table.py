"""Typed getters over one TOML table of a scenario or sweep file: :class:`Table`.

Every error names the file, the table and the key, and an unknown key or value the closest
valid ones. A leaf of its own, so that the tables read elsewhere (the ``[walk]`` table) use
the same getters as the scenario's without importing it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal, overload

from actionframes.errors import ScenarioError, suggest

#: Largest magnitude of a coordinate in a scenario's arrays (targets, positions, angles).
MAX_MAGNITUDE = 1e6


def type_name(v: Any) -> str:
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        list: "an array",
        dict: "a table",
    }.get(type(v), type(v).__name__)


class Table:
    """Typed getters over one TOML table; errors name the file, the table and the key."""

    def __init__(self, file: str, where: str, data: Any, keys: Sequence[str] | None = None):
        self.file = file
        self.where = where
        if not isinstance(data, dict):
            raise self.error(None, f"must be a table, got {type_name(data)}")
        self.data = data
        self.keys = keys
        self.used: set[str] = set()
        if keys is not None:  # a misspelt key is named as such, before any value is judged
            unknown = [k for k in data if k not in keys]
            if unknown:
                raise self.error(unknown[0], f"unknown key{suggest(unknown[0], keys)}")

    def error(self, key: str | None, message: str) -> ScenarioError:
        at = f"{self.where}" + (f" key '{key}'" if key else "")
        return ScenarioError(f"{self.file}: {at}: {message}")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = None) -> Any:
        self.used.add(key)
        return self.data.get(key, default)

    @overload
    def number(
        self,
        key: str,
        default: float,
        *,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        required: bool = False,
    ) -> float: ...
    @overload
    def number(
        self,
        key: str,
        default: None = None,
        *,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        required: Literal[True],
    ) -> float: ...
    @overload
    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        required: bool = False,
    ) -> float | None: ...

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        required: bool = False,
    ) -> float | None:
        self.used.add(key)
        if key not in self.data:
            if required:
                raise self.error(key, "is required")
            return default
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(key, f"must be a number, got {type_name(v)} {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise self.error(key, f"must be a finite number, got {v}")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.error(key, f"must be {'>' if lo_open else '≥'} {lo:g}, got {v:g}")
        if hi is not None and v > hi:
            raise self.error(key, f"must be ≤ {hi:g}, got {v:g}")
        return v

    def integer(self, key: str, default: int, *, lo: int = 1, hi: int = 2**31 - 1) -> int:
        """An integer in [lo, hi] (the default ``hi`` is the largest C int, which PyBullet takes)."""
        self.used.add(key)
        if key not in self.data:
            return default
        v = self.data[key]
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(key, f"must be an integer, got {type_name(v)} {v!r}")
        if not lo <= v <= hi:
            raise self.error(key, f"must be an integer in [{lo}, {hi}], got {v}")
        return int(v)

    def boolean(self, key: str, default: bool) -> bool:
        self.used.add(key)
        if key not in self.data:
            return default
        v = self.data[key]
        if not isinstance(v, bool):
            raise self.error(key, f"must be true or false, got {type_name(v)} {v!r}")
        return v

    @overload
    def string(
        self, key: str, default: str, *, choices: Sequence[str] | None = None, required: bool = False
    ) -> str: ...
    @overload
    def string(
        self, key: str, default: None = None, *, choices: Sequence[str] | None = None, required: Literal[True]
    ) -> str: ...
    @overload
    def string(
        self, key: str, default: str | None = None, *, choices: Sequence[str] | None = None, required: bool = False
    ) -> str | None: ...

    def string(
        self, key: str, default: str | None = None, *, choices: Sequence[str] | None = None, required: bool = False
    ) -> str | None:
        self.used.add(key)
        if key not in self.data:
            if required:
                extra = f" (one of {', '.join(choices)})" if choices else ""
                raise self.error(key, f"is required{extra}")
            return default
        v = self.data[key]
        if not isinstance(v, str):
            raise self.error(key, f"must be a string, got {type_name(v)} {v!r}")
        if choices is not None and v not in choices:
            raise self.error(key, f"unknown value {v!r}{suggest(v, choices)}")
        return v

    @overload
    def vector(
        self,
        key: str,
        n: Literal[3],
        default: tuple[float, float, float],
        *,
        required: bool = False,
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, float, float]: ...
    @overload
    def vector(
        self,
        key: str,
        n: Literal[3],
        default: None = None,
        *,
        required: Literal[True],
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, float, float]: ...
    @overload
    def vector(
        self,
        key: str,
        n: Literal[3],
        default: None = None,
        *,
        required: Literal[False] = False,
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, float, float] | None: ...
    @overload
    def vector(
        self,
        key: str,
        n: int | None,
        default: tuple[float, ...],
        *,
        required: bool = False,
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, ...]: ...
    @overload
    def vector(
        self,
        key: str,
        n: int | None = None,
        default: None = None,
        *,
        required: Literal[True],
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, ...]: ...
    @overload
    def vector(
        self,
        key: str,
        n: int | None = None,
        default: Any = None,
        *,
        required: bool = False,
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, ...] | None: ...

    def vector(
        self,
        key: str,
        n: int | None = None,
        default: Any = None,
        *,
        required: bool = False,
        value: Any = None,
        label: str | None = None,
    ) -> tuple[float, ...] | None:
        """A list of finite numbers (of length n when given)."""
        label = label or key
        if value is None:
            self.used.add(key)
            if key not in self.data:
                if required:
                    raise self.error(label, "is required")
                return default
            value = self.data[key]
        if isinstance(value, bool) or isinstance(value, (int, float)):
            value = [value]
        if not isinstance(value, list):
            raise self.error(label, f"must be an array of numbers, got {type_name(value)} {value!r}")
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise self.error(label, f"must be an array of numbers, got {v!r} in it")
            if not math.isfinite(v):
                raise self.error(label, f"must hold finite numbers, got {v}")
            if abs(v) > MAX_MAGNITUDE:  # a typo: such a target overflows the trajectory to NaN mid-run
                raise self.error(label, f"must hold numbers of magnitude ≤ {MAX_MAGNITUDE:g}, got {v:g}")
        if n is not None and len(value) != n:
            raise self.error(label, f"must have {n} elements, got {len(value)}")
        return tuple(float(v) for v in value)

    def finish(self) -> None:
        """Refuse keys nobody read (when the table has a fixed set of keys)."""
        if self.keys is None:
            return
        unknown = [k for k in self.data if k not in self.used and k not in self.keys]
        if unknown:
            raise self.error(unknown[0], f"unknown key{suggest(unknown[0], self.keys)}")


__all__ = ["Table", "type_name", "MAX_MAGNITUDE"]
