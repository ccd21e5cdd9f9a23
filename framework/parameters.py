"""Validation of parameters: numbers, bodies, joints, components, axes, vectors.

Every helper takes the parameter's name and its owner (e.g. ``"PositionTask"``) so that
the error names both, and unknown names list the valid (or the closest) alternatives:
``body_index(robot, "l_hnd", "effector", "PositionTask")`` raises "unknown body 'l_hnd'
in parameter 'effector' of PositionTask (robot 'humanoid'); did you mean 'l_hand', ...?".

Part of the plugin API (docs/plugin_guide.md, "Parameter checks"): third-party task,
criterion and frame constructors use these checks to give the same messages as the built-ins.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError, UnknownNameError

#: Unit axes by name, for ``axis="x"``, ``"-z"``, ...
AXES: dict[str, tuple[float, float, float]] = {
    "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
    "+x": (1.0, 0.0, 0.0), "+y": (0.0, 1.0, 0.0), "+z": (0.0, 0.0, 1.0),
    "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0),
}  # fmt: skip


def read_only(a: NDArray) -> NDArray:
    """Mark an array read-only (precomputed and shared arrays) and return it."""
    a.flags.writeable = False
    return a


def read_only_view(a: NDArray) -> NDArray:
    """``a`` itself when read-only, else a read-only view of it (the caller's array stays
    writable). A compiled kernel is compiled once per combination of its array arguments'
    write flags: passing every input read-only keeps it to one signature."""
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


def number(
    value: object,
    param: str,
    owner: str,
    *,
    low: float | None = None,
    high: float | None = None,
    open_low: bool = False,
    unit: str = "",
) -> float:
    """A finite float in [low, high] (or (low, high] with ``open_low``); None: unbounded.

    The error names the owner, the parameter, the admissible range and the unit, e.g.
    "Solver: damping must be finite and >= 0, got -1". Booleans are refused.
    """
    unit_text = f" [{unit}]" if unit else ""
    if isinstance(value, (bool, np.bool_)):  # float(True) is 1.0: a flag given for a number
        raise ParameterError(f"{owner}: {param} must be a number{unit_text}, got {value!r}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{owner}: {param} must be a number{unit_text}, got {value!r}") from exc
    below = low is not None and (x < low or (open_low and x == low))
    above = high is not None and x > high
    if not math.isfinite(x) or below or above:
        if low is not None and high is not None:
            rng = f"in {'(' if open_low else '['}{low:g}, {high:g}]"
        elif low is not None:
            rng = f"{'>' if open_low else '>='} {low:g}"
        elif high is not None:
            rng = f"<= {high:g}"
        else:
            rng = ""
        raise ParameterError(f"{owner}: {param} must be finite{' and ' + rng if rng else ''}{unit_text}, got {value!r}")
    return x


class _RobotNames(Protocol):
    """What the body and joint checks read of a robot (a :class:`~actionframes.model.robot.Robot`,
    typed by what it offers so that these checks sit beneath the model they check)."""

    @property
    def name(self) -> str: ...

    @property
    def dof(self) -> int: ...

    @property
    def body_names(self) -> list[str]: ...

    @property
    def joint_names(self) -> list[str]: ...

    def body_index(self, body: str | int) -> int: ...

    def joint_index(self, joint: str | int) -> int: ...


def _where(param: str, owner: str, robot: _RobotNames | None = None) -> str:
    text = f"parameter {param!r} of {owner}"
    return f"{text} (robot {robot.name!r})" if robot is not None else text


def body_index(robot: _RobotNames, value: object, param: str, owner: str) -> int:
    """Index of the body named ``value`` (or given by index).

    Raises:
        UnknownNameError: no such body; lists the close matches.
        ParameterError: ``value`` is neither a name nor an index.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (str, int, np.integer)):
        raise ParameterError(f"{owner}: parameter {param!r} must be a body name, got {value!r}")
    names = robot.body_names
    if isinstance(value, str):
        if value not in names:
            raise UnknownNameError("body", value, names, where=_where(param, owner, robot))
        return robot.body_index(value)
    if not 0 <= int(value) < len(names):
        raise ParameterError(
            f"{owner}: parameter {param!r}: body index {int(value)} is outside "
            f"[0, {len(names)}) of robot {robot.name!r}"
        )
    return int(value)


def joint_indices(robot: _RobotNames, value: object, param: str, owner: str) -> tuple[int, ...]:
    """Indices into q of one joint name (a string) or a sequence of names, unique, in order.

    Raises:
        UnknownNameError: an unknown joint name (lists the close matches).
        ParameterError: empty, repeated, or not names.
    """
    names = [value] if isinstance(value, (str, int, np.integer)) else value
    if isinstance(names, (bytes, dict)) or not isinstance(names, Sequence) or len(names) == 0:
        raise ParameterError(
            f"{owner}: parameter {param!r} must be a joint name or a non-empty list of joint names, got {value!r}"
        )
    out: list[int] = []
    joint_names = robot.joint_names
    for name in names:
        if isinstance(name, (bool, np.bool_)):
            raise ParameterError(f"{owner}: parameter {param!r} holds {name!r}, not a joint name")
        if isinstance(name, str):
            if name not in joint_names:
                raise UnknownNameError("joint", name, joint_names, where=_where(param, owner, robot))
            index = robot.joint_index(name)
        elif isinstance(name, (int, np.integer)) and 0 <= int(name) < robot.dof:
            index = int(name)
        else:
            raise ParameterError(
                f"{owner}: parameter {param!r} holds {name!r}, not a joint name of robot {robot.name!r}"
            )
        if index in out:
            raise ParameterError(f"{owner}: parameter {param!r} names joint {joint_names[index]!r} twice")
        out.append(index)
    return tuple(out)


def components(value: object, param: str, owner: str, allowed: str = "xyz") -> tuple[str, tuple[int, ...]]:
    """Parse a component selection such as ``"xz"``: (the string, row indices into ``allowed``).

    Order is kept (``"zx"`` gives rows (2, 0)); each letter at most once.

    Raises:
        ParameterError: not a string, empty, an unknown or a repeated letter.
    """
    if not isinstance(value, str) or not value:
        raise ParameterError(
            f"{owner}: parameter {param!r} must be a non-empty string of letters from "
            f"{allowed!r} (e.g. {allowed[-2:]!r}), got {value!r}"
        )
    rows: list[int] = []
    for ch in value:
        if ch not in allowed:
            raise ParameterError(f"{owner}: parameter {param!r} = {value!r}: {ch!r} is not one of {', '.join(allowed)}")
        if allowed.index(ch) in rows:
            raise ParameterError(f"{owner}: parameter {param!r} = {value!r} names {ch!r} twice")
        rows.append(allowed.index(ch))
    return value, tuple(rows)


def vector(value: ArrayLike, size: int, param: str, owner: str) -> NDArray[np.float64]:
    """A finite float vector of ``size`` elements, read-only.

    Raises:
        ParameterError: not numeric, wrong length, NaN or infinite.
    """
    try:
        a = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{owner}: parameter {param!r} must be {size} numbers, got {value!r}") from exc
    if np.ndim(value) > 1 or a.shape != (size,):
        raise ParameterError(
            f"{owner}: parameter {param!r} must have {size} element(s), got {np.size(value)} ({value!r})"
        )
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{owner}: parameter {param!r} must be finite, got {a.tolist()}")
    return read_only(a)


def axis(value: str | ArrayLike, param: str, owner: str) -> NDArray[np.float64]:
    """A unit axis from a name (``"x"``, ``"-z"``, ...) or a nonzero 3-vector (normalised), read-only.

    Raises:
        ParameterError: an unknown name, a zero or non-finite vector.
    """
    if isinstance(value, str):
        key = value.strip().lower()
        if key not in AXES:
            raise ParameterError(
                f"{owner}: parameter {param!r} = {value!r} is not an axis; give one of "
                f"x, y, z, -x, -y, -z or a 3-vector"
            )
        return read_only(np.array(AXES[key]))
    a = np.array(vector(value, 3, param, owner))
    norm = math.sqrt(float(a @ a))
    if norm < 1e-9:
        raise ParameterError(f"{owner}: parameter {param!r} must be a nonzero vector, got {a.tolist()}")
    return read_only(a / norm)


def axis_text(a: NDArray[np.float64]) -> str:
    """The short name of a unit axis ('z', '-x') or its rounded components, for reprs."""
    for name, v in AXES.items():
        if not name.startswith("+") and np.allclose(a, v, atol=1e-12):
            return name
    return repr(tuple(round(float(c), 6) for c in a))


__all__ = ["AXES", "body_index", "joint_indices", "components", "vector", "axis", "axis_text"]
