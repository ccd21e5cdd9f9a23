"""The allocentric support frame between the feet (``support``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from actionframes import parameters as par
from actionframes.plugin_api import DerivedFrame, FrameForm, ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Robot


def _names(value: object, key: str, owner: str) -> list[str]:
    """A list of body names (a bare string would be read letter by letter)."""
    if isinstance(value, str) or not isinstance(value, Sequence) or not all(isinstance(v, str) for v in value):
        raise ParameterError(f"{owner}: parameter {key!r} must be a list of body names, got {value!r}")
    return list(value)


class SupportFrame(DerivedFrame):
    """The allocentric support frame: midway between the feet, heading with them, z up.

    Two feet (``left``, ``right``; the default): origin r_0F = (r_left + r_right) / 2 (the
    midpoint of the two sole frames), rotation A_0F = Rz(ψ) with the heading
    ψ = ψ_r + ½·wrap(ψ_l − ψ_r), ψ_i = atan2(X_i,y, X_i,x) the yaw of sole i's x axis X_i,
    the difference wrapped into (−π, π] so that the mean is the bisector of the two headings
    even across ±π. Jacobians: J_T = (J_T,l + J_T,r) / 2; J_R = (0, 0, ψ̇) with
    ψ̇_i = ω_i,z − X_i,z (X_i,x ω_i,x + X_i,y ω_i,y) / (X_i,x² + X_i,y²), the exact
    derivative of ψ [rad/s per unit q̇]. Undefined when a sole's x axis is vertical.

    Any number of feet (``feet = [...]``, two or more, e.g. a quadruped's four): origin at
    the mean of the feet's frame origins, J_T their mean; heading from a named pair
    ``heading = [left, right]`` of them: the frame's y axis points from the right foot of
    the pair to the left one, horizontal (x forward), whatever the feet's own axes — a point
    foot's frame pitches with its leg. J_R = (0, 0, ψ̇), ψ̇ the exact derivative of
    ψ = atan2(−d_x, d_y), d = r_left − r_right. With two feet ``heading`` defaults to
    them in their order; undefined while the pair is one above the other.

    Args:
        robot: the kinematic tree.
        left: the body of the left sole (x forward, z up out of the sole).
        right: the body of the right sole.
        feet: the feet's bodies, two or more (instead of ``left`` and ``right``).
        heading: two of ``feet``, [left, right]: the pair that gives the heading (required
            with more than two feet).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        left: str | None = None,
        right: str | None = None,
        feet: Sequence[str] | None = None,
        heading: Sequence[str] | None = None,
    ):
        super().__init__(robot)
        owner = type(self).__name__
        self.feet: tuple[str, ...] | None = None
        self.heading: tuple[str, ...] | None = None
        if feet is None:
            if heading is not None:
                raise ParameterError(
                    f"{owner}: parameter 'heading' goes with 'feet = [...]'; with 'left' and "
                    f"'right' the heading is the soles' own"
                )
            left, right = left or "l_sole", right or "r_sole"
            self._left = par.body_index(robot, left, "left", owner)
            self._right = par.body_index(robot, right, "right", owner)
            if self._left == self._right:
                raise ParameterError(f"{owner}: parameters 'left' and 'right' name the same body {left!r}")
            self.left, self.right = robot.bodies[self._left].name, robot.bodies[self._right].name
            return
        if left is not None or right is not None:
            raise ParameterError(f"{owner}: give either 'feet = [...]' or 'left' and 'right', not both")
        names = _names(feet, "feet", owner)
        if len(names) < 2:
            raise ParameterError(f"{owner}: parameter 'feet' needs two or more bodies, got {names!r}")
        index = [par.body_index(robot, n, "feet", owner) for n in names]
        if len(set(index)) != len(index):
            raise ParameterError(f"{owner}: parameter 'feet' names a body twice: {names!r}")
        if heading is None:
            if len(names) > 2:
                raise ParameterError(
                    f"{owner}: with {len(names)} feet, name the pair that gives the heading: "
                    f"heading = [left, right], two of {names!r}"
                )
            heading = names
        pair = _names(heading, "heading", owner)
        pair_index = [par.body_index(robot, n, "heading", owner) for n in pair]
        if len(pair) != 2 or pair_index[0] == pair_index[1] or not set(pair_index) <= set(index):
            raise ParameterError(
                f"{owner}: parameter 'heading' must be two different bodies of feet {names!r}, "
                f"[left, right]; got {list(pair)!r}"
            )
        self.feet = tuple(robot.bodies[i].name for i in index)
        self.heading = tuple(robot.bodies[i].name for i in pair_index)
        # the pair first: the form turns with its first two bodies
        self._bodies = pair_index + [i for i in index if i not in pair_index]
        self.left, self.right = self.heading

    def form(self) -> FrameForm:
        """The feet's mean, heading with them: the controller's compiled tick computes it."""
        if self.feet is None:
            return FrameForm(
                bodies=np.array([self._left, self._right]),
                points=np.zeros((2, 3)),
                weights=np.array([0.5, 0.5]),
                axes="heading",
            )
        k = len(self._bodies)
        return FrameForm(
            bodies=np.array(self._bodies), points=np.zeros((k, 3)), weights=np.full(k, 1.0 / k), axes="pair"
        )

    def __repr__(self) -> str:
        if self.feet is None:
            return f"SupportFrame(left={self.left!r}, right={self.right!r})"
        return f"SupportFrame(feet={list(self.feet)!r}, heading={list(self.heading or ())!r})"


__all__ = ["SupportFrame"]
