"""Joint angles (``joint``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from actionframes import parameters as par
from actionframes.model.base_rotation import angle_rates
from actionframes.plugin_api import Evaluation, TaskForm

from ._common import EvaluatedTask

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


class JointTask(EvaluatedTask):
    """One or several joint values, by name.

    x = (q_i for the named joints) [rad, or m for prismatic joints]; J (m, dof) selects
    them: J[k, i_k] = 1, zero elsewhere. The error is the plain difference. Typical use:
    the head's pan angle (paper §4.2), or a posture for some joints.

    A floating body's rotational dofs (``base_rz``...) are x-y'-z'' angles; in the
    controller's ``"body"`` convention their columns are body-frame rotations, so their rows
    are those of :func:`~actionframes.model.base_rotation.angle_rates` (J·q̇ is still the rate
    of the angle).

    Args:
        robot: the kinematic tree.
        joints: a joint name, or a list of joint names (the rows, in order).
        target: desired values, one per joint [rad or m].
        weight: weight of the rows, scalar or one per joint.
    """

    def __init__(self, robot: Robot, *, joints: Any, target: ArrayLike | None = None, weight: ArrayLike = 1.0):
        owner = type(self).__name__
        index = par.joint_indices(robot, joints, "joints", owner)
        self.joints = tuple(robot.joints[i].name for i in index)
        self.dim = len(index)
        self.component_names = self.joints
        super().__init__(robot, target=target, weight=weight)
        self._index = np.array(index, dtype=np.int64)
        self._index.flags.writeable = False
        self._S = self._selection(robot.dof)
        # rows naming a floating body's angle: (row, first rotational dof, which angle)
        self._angles = tuple((k, d, i - d) for k, i in enumerate(index) for d in robot.rotation_dofs if d <= i < d + 3)

    def _selection(self, n: int) -> np.ndarray:
        S = np.zeros((self.dim, n))
        S[np.arange(self.dim), self._index] = 1.0
        S.flags.writeable = False
        return S

    def compiled_form(self) -> TaskForm | None:
        """x = q[joints], J the selection; None when a row names a floating body's angle
        (its row depends on the angles, see the class docstring)."""
        return None if self._angles else TaskForm("joint", dofs=self._index)

    def evaluate(self, kin: Kinematics) -> Evaluation:
        S = self._S
        if S.shape[1] != kin.q.shape[0]:  # the robot grew (a free object was added)
            S = self._S = self._selection(kin.q.shape[0])
        if self._angles and kin.base_velocity == "body":
            S = S.copy()
            for k, d, c in self._angles:
                S[k, d : d + 3] = angle_rates(kin.q[d : d + 3])[c]
        return Evaluation(kin.q[self._index], S)

    def __repr__(self) -> str:
        return self._repr(joints=self.joints[0] if self.dim == 1 else self.joints)


__all__ = ["JointTask"]
