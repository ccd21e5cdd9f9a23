"""Joint selection shared by the joint-space criteria (not a plugin)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.model.base_rotation import angle_rates
from actionframes.model.robot import UNBOUNDED_RANGE
from actionframes.plugin_api import ParameterError, UnknownNameError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


def readonly(a: NDArray) -> NDArray:
    a.flags.writeable = False
    return a


def joint_list(robot: Robot, joints: Iterable[str] | None, owner: str, *, bounded: bool) -> NDArray[np.int64]:
    """Indices of the named joints, or by default every controlled, non-virtual joint
    (and, with ``bounded``, only those with a finite range)."""
    if joints is None:
        idx = [
            j.index
            for j in robot.joints
            if j.controlled and not j.virtual and (not bounded or math.isfinite(j.upper - j.lower))
        ]
        if not idx:
            raise ParameterError(f"{owner}: robot {robot.name!r} has no joint this criterion applies to")
        return readonly(np.array(idx, dtype=np.int64))
    if isinstance(joints, str):
        joints = [joints]
    out: list[int] = []
    for name in joints:
        if not isinstance(name, str):
            raise ParameterError(f"{owner}: parameter 'joints' must be joint names, got {name!r}")
        try:
            i = robot.joint_index(name)
        except UnknownNameError as exc:
            raise UnknownNameError("joint", name, robot.joint_names, where=f"parameter 'joints' of {owner}") from exc
        if i in out:
            raise ParameterError(f"{owner}: parameter 'joints' names {name!r} twice")
        if bounded and not math.isfinite(robot.joints[i].upper - robot.joints[i].lower):
            raise ParameterError(f"{owner}: joint {name!r} in parameter 'joints' has no finite range")
        out.append(i)
    if not out:
        raise ParameterError(f"{owner}: parameter 'joints' is empty")
    return readonly(np.array(out, dtype=np.int64))


def per_joint(
    robot: Robot,
    values: Mapping[str, float] | None,
    idx: NDArray[np.int64],
    default: NDArray[np.float64],
    param: str,
    owner: str,
) -> NDArray[np.float64]:
    """``default`` (aligned with idx) with the entries of a name → value mapping replaced."""
    out = np.array(default, dtype=float)
    if values is None:
        return readonly(out)
    if not isinstance(values, Mapping):
        raise ParameterError(f"{owner}: parameter {param!r} must map joint names to numbers, got {values!r}")
    pos = {int(i): k for k, i in enumerate(idx)}
    for name, v in values.items():
        try:
            i = robot.joint_index(name)
        except UnknownNameError as exc:
            raise UnknownNameError(
                "joint", name, [robot.joints[j].name for j in idx], where=f"parameter {param!r} of {owner}"
            ) from exc
        if i not in pos:
            raise ParameterError(
                f"{owner}: joint {name!r} in parameter {param!r} is not one of the criterion's joints "
                f"(see parameter 'joints')"
            )
        try:
            x = float(v)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{owner}: parameter {param!r}[{name!r}] must be a number, got {v!r}") from exc
        if not math.isfinite(x):
            raise ParameterError(f"{owner}: parameter {param!r}[{name!r}] must be finite, got {v!r}")
        out[pos[i]] = x
    return readonly(out)


def ranges(robot: Robot, idx: NDArray[np.int64], unbounded: float = UNBOUNDED_RANGE) -> NDArray[np.float64]:
    """q_max − q_min of the joints (``unbounded`` for joints without a finite range)."""
    r = robot.q_max[idx] - robot.q_min[idx]
    r = np.where(np.isfinite(r), r, unbounded)
    if np.any(r <= 0):
        bad = robot.joints[int(idx[np.flatnonzero(r <= 0)[0]])].name
        raise ParameterError(f"joint {bad!r} has an empty range")
    return readonly(r)


def touched_angles(robot: Robot, idx: NDArray[np.int64]) -> tuple[int, ...]:
    """The first rotational dofs of the floating bodies whose angles are among the joints."""
    chosen = set(idx.tolist())
    return tuple(d for d in robot.rotation_dofs if chosen & {d, d + 1, d + 2})


def in_body_rates(kin: Kinematics, g: NDArray[np.float64], angles: tuple[int, ...]) -> None:
    """Turn the gradient's entries for floating bodies' angles (∂H/∂(a, b, c)) into the
    controller's body-rate convention, ∂H/∂ω = Tᵀ ∂H/∂(a, b, c) (T of
    :func:`~actionframes.model.base_rotation.angle_rates`), in place; nothing for a
    ``"coordinates"`` Kinematics."""
    if kin.base_velocity == "body":
        for d in angles:
            g[d : d + 3] = angle_rates(kin.q[d : d + 3]).T @ g[d : d + 3]
