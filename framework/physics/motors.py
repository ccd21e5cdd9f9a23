"""Motor force limits of the simulated joints.

The URDF's effort limits where it gives them. A joint without one (no ``effort``, or 0) gets
what holding the robot needs, derived from its mass and geometry, not a fixed number that is
too weak for a full-size humanoid's knee and absurd for a finger: :data:`MARGIN` times the
robot's whole weight at the distance from the joint to the farthest centre of mass it moves
(revolute) or the weight itself (prismatic), at the home pose.

PyBullet's position control is a velocity constraint solved for whatever force it takes up
to this limit, so the gains themselves need no scaling with mass (docs/design.md §7): the G1 (33 kg)
and Talos (93 kg) stand with the same stiffness as the shipped 47 kg humanoid.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot

#: Holding torque margin over the whole weight at the lever of the moved subtree.
MARGIN = 2.0
#: Least lever [m] (a joint whose subtree's mass sits on its axis still gets a torque).
MIN_LEVER = 0.05
GRAVITY = 9.81  # [m/s²]


def holding_forces(robot: Robot, joints: ArrayLike) -> NDArray[np.float64]:
    """The derived force limit [N·m or N] of each joint in ``joints`` (indices into q)."""
    joints = np.asarray(joints, dtype=np.int64)
    kin = robot.kinematics(robot.q_home)
    weight = robot.mass * GRAVITY
    out = np.empty(len(joints))
    for k, i in enumerate(joints):
        joint = robot.joints[int(i)]
        if joint.type == "prismatic":
            out[k] = MARGIN * weight
            continue
        anchor = kin.position(joint.body)
        lever = MIN_LEVER
        for b in robot.subtree(joint.body):
            body = robot.bodies[b]
            if body.mass > 0 and not body.is_object:
                com = kin.position(b) + kin.rotation(b) @ body.com
                lever = max(lever, float(np.linalg.norm(com - anchor)))
        out[k] = MARGIN * weight * lever
    return out


def motor_forces(robot: Robot, joints: ArrayLike) -> NDArray[np.float64]:
    """Force limits [N·m or N] of ``joints`` (indices into q): the URDF's effort limits, and
    :func:`holding_forces` where it gives none (no limit or 0)."""
    joints = np.asarray(joints, dtype=np.int64)
    effort = np.array([robot.effort_limits[i] for i in joints], dtype=float)
    given = np.isfinite(effort) & (effort > 0)
    if not given.all():
        effort[~given] = holding_forces(robot, joints[~given])
    return effort


__all__ = ["motor_forces", "holding_forces", "MARGIN", "MIN_LEVER"]
