"""A derived frame in a form the compiled tick evaluates itself (:class:`FrameForm`).

A :class:`~actionframes.descriptors.frame.DerivedFrame` that gives its :meth:`form
<actionframes.descriptors.frame.DerivedFrame.form>` needs no ``compute_blocks`` of its own: its
blocks are computed from the form, by :func:`form_blocks` in Python and inside the
controller's compiled tick, which then needs no Kinematics made in Python (see
:mod:`actionframes.control._tick`). The support and COM frames are such frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from actionframes.errors import ConfigurationError, ParameterError
from actionframes.model._kernels import FIXED, REVOLUTE
from actionframes.parameters import read_only_view

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot

#: the axes a form's frame can have
FORM_AXES = ("world", "heading", "pair")


@dataclass(frozen=True)
class FrameForm:
    """A frame whose origin is the weighted mean of points on bodies, with the world's axes
    or turned about the world z by the bodies' weighted mean heading::

        r_0F = Σ_i w_i (r_0b_i + A_0b_i p_i),       J_T = Σ_i w_i J_T(p_i on b_i)
        "world":    A_0F = I,                       J_R = 0
        "heading":  A_0F = Rz(ψ),  ψ = ψ_k + Σ_i w_i wrap(ψ_i − ψ_k),
                    J_R = (0, 0, Σ_i w_i ψ̇_i)

    with ψ_i = atan2(X_i,y, X_i,x) the yaw of body i's x axis X_i, k the last body, wrap
    into (−π, π] (so that the mean is taken across ±π) and ψ̇_i = ω_i,z − X_i,z (X_i,x ω_i,x
    + X_i,y ω_i,y) / (X_i,x² + X_i,y²), the exact derivative [rad/s per unit q̇]. "heading"
    is undefined while a body's x axis is vertical.

    Attributes:
        bodies: (k,) int64 indices into ``robot.bodies``, k ≥ 1 (a frame resolves its
            names with :func:`actionframes.parameters.body_index`).
        points: (k, 3) p_i in the coordinates of body i [m].
        weights: (k,) w_i ≥ 0, summing to 1.
        axes: one of ``FORM_AXES`` ("pair" needs two or more bodies).
    """

    bodies: NDArray[np.int64]
    points: NDArray[np.float64]
    weights: NDArray[np.float64]
    axes: str = "world"

    def __post_init__(self) -> None:
        """Read-only arrays of the right kinds, or a ParameterError naming the field."""
        try:
            b = np.array(self.bodies).reshape(-1)
            p = np.array(self.points, dtype=float)
            w = np.array(self.weights, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"FrameForm: bodies, points and weights must be numbers: {exc}") from None
        if b.size == 0 or b.dtype.kind not in "iu" or b.min() < 0:
            raise ParameterError(f"FrameForm: bodies must be one or more body indices >= 0, got {b.tolist()[:5]}")
        b = b.astype(np.int64)
        if p.shape != (b.size, 3) or w.shape != b.shape:
            raise ParameterError(
                f"FrameForm: points must have shape ({b.size}, 3) and weights ({b.size},), one per "
                f"body; got {p.shape} and {w.shape}"
            )
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(w)) and np.all(w >= 0.0) and abs(w.sum() - 1.0) <= 1e-9):
            raise ParameterError(
                f"FrameForm: points must be finite and weights finite, >= 0 and summing to 1; got weights {w.tolist()}"
            )
        if self.axes not in FORM_AXES:
            raise ParameterError(f"FrameForm: axes must be one of {', '.join(FORM_AXES)}; got {self.axes!r}")
        if self.axes == "pair" and b.size < 2:
            raise ParameterError(f"FrameForm: axes 'pair' turns with the first two bodies; got {b.size} body")
        for name, a in (("bodies", b), ("points", p), ("weights", w)):
            a.flags.writeable = False
            object.__setattr__(self, name, a)


def form_arrays(
    forms: Sequence[FrameForm], robot: Robot, owners: Sequence[str], slots: Sequence[int] | None = None
) -> tuple[list, list]:
    """The forms packed for :func:`forms_kernel`: the int arrays [body ranges (g+1,),
    heading flags (g,), nodes (K,), chain ranges (K+1,), chains ((dof, type) pairs), the
    slots of the blocks each form writes (g,), by default 0, 1, ...] and the float arrays
    [points (K·3,), weights (K,)]. ``owners`` name the frames in the ConfigurationError of
    a body the robot does not have."""
    body_off, heading, nodes, chain_off, chain, points, weights = [0], [], [], [0], [], [], []
    nb = len(robot.bodies)
    for form, owner in zip(forms, owners):
        if form.bodies.max() >= nb:
            raise ConfigurationError(
                f"{owner}: form names body {int(form.bodies.max())}; robot {robot.name!r} has {nb} bodies"
            )
        for b in form.bodies.tolist():
            i = robot.tree.body_nodes[b]
            nodes.append(i)
            while i >= 0:  # the joints between the world and the body
                t = int(robot.tree.joint_type[i])
                if t != FIXED:
                    chain += [int(robot.tree.node_dof[i]), t]
                i = int(robot.tree.parent[i])
            chain_off.append(len(chain) // 2)
        body_off.append(len(nodes))
        heading.append(FORM_AXES.index(form.axes))
        points.append(form.points.reshape(-1))
        weights.append(form.weights)
    slots = range(len(forms)) if slots is None else slots
    ints = [np.array(a, dtype=np.int64) for a in (body_off, heading, nodes, chain_off, chain, list(slots))]
    floats = [np.concatenate(points) if points else np.zeros(0), np.concatenate(weights) if weights else np.zeros(0)]
    return ints, floats


@njit(cache=True, nogil=True)
def _world_point(Rn, pn, nd, point, i):
    """Body node nd's point i (point[3i:3i+3], body coordinates) in the world [m]."""
    x, y, z = point[3 * i], point[3 * i + 1], point[3 * i + 2]
    return (
        pn[nd, 0] + Rn[nd, 0, 0] * x + Rn[nd, 0, 1] * y + Rn[nd, 0, 2] * z,
        pn[nd, 1] + Rn[nd, 1, 0] * x + Rn[nd, 1, 1] * y + Rn[nd, 1, 2] * z,
        pn[nd, 2] + Rn[nd, 2, 0] * x + Rn[nd, 2, 1] * y + Rn[nd, 2, 2] * z,
    )


@njit(cache=True, nogil=True)
def forms_kernel(axes, anchors, Rn, pn, body_off, heading, node, chain_off, chain, slot, point, weight, Pg, Gg):
    """The blocks of the forms packed by :func:`form_arrays`: form f's P (4, 3) = [R; p]
    into Pg[slot[f]] and G (6, n) = [J_T; J_R] into Gg[slot[f]]; Kinematics arrays as the
    algebra's kernels take them."""
    for f in range(body_off.shape[0] - 1):
        P, G = Pg[slot[f]], Gg[slot[f]]
        G[:, :] = 0.0
        b0, b1 = body_off[f], body_off[f + 1]
        turn = heading[f] == 1
        pair = heading[f] == 2
        last = node[b1 - 1]
        xk, yk = Rn[last, 0, 0], Rn[last, 1, 0]
        yaw = math.atan2(yk, xk)
        dx = dy = hp = 0.0
        if pair:  # the line from the second point to the first
            u0, u1, _ = _world_point(Rn, pn, node[b0], point, b0)
            v0, v1, _ = _world_point(Rn, pn, node[b0 + 1], point, b0 + 1)
            dx, dy = u0 - v0, u1 - v1
            hp = dx * dx + dy * dy
            yaw = math.atan2(-dx, dy)
        for r in range(3):
            P[3, r] = 0.0
        for i in range(b0, b1):
            nd, w = node[i], weight[i]
            p0, p1, p2 = _world_point(Rn, pn, nd, point, i)
            P[3, 0] += w * p0
            P[3, 1] += w * p1
            P[3, 2] += w * p2
            g0 = g1 = 0.0
            if turn:  # ψ̇_i = g0 ω_x + g1 ω_y + ω_z
                X0, X1, X2 = Rn[nd, 0, 0], Rn[nd, 1, 0], Rn[nd, 2, 0]
                h2 = X0 * X0 + X1 * X1
                g0, g1 = -X2 * X0 / h2, -X2 * X1 / h2
                yaw += w * math.atan2(xk * X1 - yk * X0, xk * X0 + yk * X1)
            sign = 0.0  # ψ̇ = (d_x ḋ_y − d_y ḋ_x) / hp, ḋ = ṙ_first − ṙ_second
            if pair and i == b0:
                sign = 1.0 / hp
            elif pair and i == b0 + 1:
                sign = -1.0 / hp
            for t in range(chain_off[i], chain_off[i + 1]):
                j = chain[2 * t]
                a0, a1, a2 = axes[j, 0], axes[j, 1], axes[j, 2]
                if chain[2 * t + 1] == REVOLUTE:
                    d0, d1, d2 = p0 - anchors[j, 0], p1 - anchors[j, 1], p2 - anchors[j, 2]
                    c0, c1, c2 = a1 * d2 - a2 * d1, a2 * d0 - a0 * d2, a0 * d1 - a1 * d0
                    if turn:
                        G[5, j] += w * (g0 * a0 + g1 * a1 + a2)
                else:  # prismatic: translation only
                    c0, c1, c2 = a0, a1, a2
                G[0, j] += w * c0
                G[1, j] += w * c1
                G[2, j] += w * c2
                if sign != 0.0:
                    G[5, j] += sign * (dx * c1 - dy * c0)
        c, s = (math.cos(yaw), math.sin(yaw)) if turn or pair else (1.0, 0.0)
        P[0, 0], P[0, 1], P[0, 2] = c, -s, 0.0
        P[1, 0], P[1, 1], P[1, 2] = s, c, 0.0
        P[2, 0], P[2, 1], P[2, 2] = 0.0, 0.0, 1.0


def form_blocks(arrays: tuple[list, list], kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """P (4, 3) and G (6, dof) of one form packed by :func:`form_arrays`, at ``kin``."""
    ints, floats = arrays
    # (read-only, as the compiled tick passes them: one compiled version of the kernel)
    body_off, heading, nodes, chain_off, chain, slots = (read_only_view(a) for a in ints)
    points, weights = (read_only_view(a) for a in floats)
    P = np.empty((1, 4, 3))
    G = np.empty((1, 6, kin.joint_axes.shape[0]))
    forms_kernel(
        kin.joint_axes,
        kin.joint_anchors,
        kin.node_rotations,
        kin.node_positions,
        body_off,
        heading,
        nodes,
        chain_off,
        chain,
        slots,
        points,
        weights,
        P,
        G,
    )
    return P[0], G[0]


def as_form(value: object, owner: str) -> FrameForm | None:
    """A frame's ``form()`` checked: a FrameForm or None, else a ConfigurationError."""
    if value is None or isinstance(value, FrameForm):
        return value
    raise ConfigurationError(f"{owner}: form() returned {type(value).__name__}, expected a FrameForm or None")


__all__ = ["FrameForm", "FORM_AXES", "form_arrays", "form_blocks", "forms_kernel"]
