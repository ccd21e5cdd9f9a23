"""Rest posture: a quadratic pull toward a preferred configuration."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from actionframes.plugin_api import Criterion, CriterionValue, JointQuadratic, ParameterError

from ._joints import in_body_rates, joint_list, per_joint, ranges, readonly, touched_angles

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class RestPosture(Criterion):
    r"""Rest posture: weighted squared distance from a preferred configuration.

    ::

        H(q) = ½ Σ_i w_i ((q_i − q_rest,i) / r_i)²
        ∂H/∂q_i = w_i (q_i − q_rest,i) / r_i²

    dimensionless, with r_i = q_max,i − q_min,i the joint's range (2π [rad] for a joint
    without a finite range), so joints count by the fraction of their range they are away
    from rest; ``normalize=False`` sets r_i = 1 (then H is in [rad²]). Use it to keep a
    redundant robot near a natural posture (arms down, knees slightly bent) while its
    tasks leave the choice open.

    Args:
        robot: the robot.
        posture: q_rest: None for the robot's home pose, or a mapping joint name → value
            [rad or m] overriding the home values of the listed joints.
        joints: names of the joints to include. Default: every controlled, non-virtual
            joint (the floating base and free objects are left out).
        joint_weights: mapping joint name → w_i ≥ 0 (default 1 for every joint).
        normalize: divide each joint's offset by its range (default True).
        weight: factor (> 0) on H and its gradient.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        posture: Mapping[str, float] | None = None,
        joints: Iterable[str] | None = None,
        joint_weights: Mapping[str, float] | None = None,
        normalize: bool = True,
        weight: float = 1.0,
    ):
        super().__init__(robot, weight=weight)
        owner = type(self).__name__
        self.joints = joint_list(robot, joints, owner, bounded=False)
        self.posture = per_joint(robot, posture, self.joints, robot.q_home[self.joints], "posture", owner)
        self.joint_weights = per_joint(
            robot, joint_weights, self.joints, np.ones(len(self.joints)), "joint_weights", owner
        )
        if np.any(self.joint_weights < 0):
            raise ParameterError(f"{owner}: parameter 'joint_weights' must be >= 0, got {self.joint_weights.tolist()}")
        if not isinstance(normalize, (bool, np.bool_)):
            raise ParameterError(f"{owner}: parameter 'normalize' must be True or False, got {normalize!r}")
        self.normalize = bool(normalize)
        r = ranges(robot, self.joints) if self.normalize else np.ones(len(self.joints))
        self._k = readonly(self.weight * self.joint_weights / r**2)
        self._angles = touched_angles(robot, self.joints)

    def evaluate(self, kin: Kinematics) -> CriterionValue:
        """H and ∂H/∂q (dof,) at ``kin`` (weight applied)."""
        d = kin.q[self.joints] - self.posture
        gd = d * self._k
        g = np.zeros(kin.q.shape[0])  # the robot's dofs now (objects may have been added since)
        g[self.joints] = gd
        if self._angles:  # a floating body's angles: the controller steps body rates
            in_body_rates(kin, g, self._angles)
        return CriterionValue(0.5 * float(d @ gd), g)

    def joint_quadratic(self) -> JointQuadratic | None:
        """H as ½ Σ k_i (q_i − q_rest,i)² with k_i = weight · w_i / r_i² (None with a floating
        body's angles, whose gradient :meth:`evaluate` turns into body rates)."""
        return None if self._angles else JointQuadratic(self.joints, self.posture, self._k)

    def __repr__(self) -> str:
        w = f", weight={self.weight:g}" if self.weight != 1.0 else ""
        return f"RestPosture({len(self.joints)} joints{w})"


__all__ = ["RestPosture"]
