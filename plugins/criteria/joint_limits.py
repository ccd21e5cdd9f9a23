"""Joint-limit avoidance, paper eq. (6)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from actionframes.plugin_api import Criterion, CriterionValue, JointQuadratic, ParameterError

from ._joints import in_body_rates, joint_list, per_joint, ranges, readonly, touched_angles

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class JointLimits(Criterion):
    r"""Joint-limit avoidance: squared distance from a preferred value, normalised by the range.

    Paper eq. (6), after Marchand, Chaumette and Rizzo::

        H(q) = ½ Σ_i ((q_i − q0_i) / (q_max,i − q_min,i))²
        ∂H/∂q_i = (q_i − q0_i) / (q_max,i − q_min,i)²

    dimensionless; q in [rad] (or [m] for prismatic joints). With q0 at the centre of the
    range, H is smallest at the centre and every joint counts in proportion to how far it
    has travelled toward a limit, whatever its range. Moving down the gradient in the
    null space of the tasks drives the joints toward the middle of their ranges.

    Args:
        robot: the robot.
        joints: names of the joints to include. Default: every controlled joint with a
            finite range that is not virtual (the floating base's six dofs, the dofs of
            free objects and continuous joints are left out).
        q0: preferred values: None for the centres of the ranges, ``"home"`` for the
            robot's home pose, or a mapping joint name → value [rad or m] that overrides
            the centre for the listed joints.
        weight: factor (> 0) on H and its gradient.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        joints: Iterable[str] | None = None,
        q0: Mapping[str, float] | str | None = None,
        weight: float = 1.0,
    ):
        super().__init__(robot, weight=weight)
        owner = type(self).__name__
        self.joints = joint_list(robot, joints, owner, bounded=True)
        centre = 0.5 * (robot.q_min[self.joints] + robot.q_max[self.joints])
        if isinstance(q0, str):
            if q0 != "home":
                raise ParameterError(
                    f"{owner}: parameter 'q0' must be None, 'home' or a mapping joint → value, got {q0!r}"
                )
            self.q0 = readonly(np.array(robot.q_home[self.joints]))
        else:
            self.q0 = per_joint(robot, q0, self.joints, centre, "q0", owner)
        self.ranges = ranges(robot, self.joints)
        self._inv_r2 = readonly(self.weight / self.ranges**2)
        self._angles = touched_angles(robot, self.joints)

    def evaluate(self, kin: Kinematics) -> CriterionValue:
        """H and ∂H/∂q (dof,) at ``kin`` (weight applied)."""
        d = kin.q[self.joints] - self.q0
        gd = d * self._inv_r2
        g = np.zeros(kin.q.shape[0])  # the robot's dofs now (objects may have been added since)
        g[self.joints] = gd
        if self._angles:  # a floating body's angles: the controller steps body rates
            in_body_rates(kin, g, self._angles)
        return CriterionValue(0.5 * float(d @ gd), g)

    def joint_quadratic(self) -> JointQuadratic | None:
        """H as ½ Σ k_i (q_i − q0_i)² with k_i = weight / r_i² (None with a floating body's
        angles, whose gradient :meth:`evaluate` turns into body rates)."""
        return None if self._angles else JointQuadratic(self.joints, self.q0, self._inv_r2)

    def __repr__(self) -> str:
        w = f", weight={self.weight:g}" if self.weight != 1.0 else ""
        return f"JointLimits({len(self.joints)} joints{w})"


__all__ = ["JointLimits"]
