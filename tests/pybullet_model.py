"""Reference kinematics from PyBullet, for cross-checks (test helper, not a test module).

Facts used here (measured with pybullet 3.2.7):
- getLinkState [0],[1] are the link's COM frame, [2],[3] the inertial offset in the link
  frame; the URDF link frame is rebuilt from them (its own [4],[5] are float32).
- calculateJacobian's localPosition is in the URDF link frame, and its result in the axes
  of the base's COM frame (not the world), for a fixed base.
- The base pose PyBullet takes and reports is the base's COM frame.
"""

from __future__ import annotations

import numpy as np
import pybullet as pb

from actionframes.spatial import matrix_to_quaternion, quaternion_to_matrix


class PyBulletModel:
    """A robot loaded in a DIRECT PyBullet client with joints addressed by our names."""

    def __init__(self, robot, fixed_base: bool = True):
        self.robot = robot
        self.client = pb.connect(pb.DIRECT)
        self.uid = pb.loadURDF(
            str(robot.urdf_path),
            useFixedBase=fixed_base,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self.client,
        )
        n = pb.getNumJoints(self.uid, physicsClientId=self.client)
        self.links = {}  # link name -> pybullet link index
        self.movable = []  # (pybullet joint index, our dof index)
        for j in range(n):
            info = pb.getJointInfo(self.uid, j, physicsClientId=self.client)
            self.links[info[12].decode()] = j
            if info[2] != pb.JOINT_FIXED:
                self.movable.append((j, robot.joint_index(info[1].decode())))
        self.base_link = pb.getBodyInfo(self.uid, physicsClientId=self.client)[0].decode()
        self.fixed_base = fixed_base
        dyn = pb.getDynamicsInfo(self.uid, -1, physicsClientId=self.client)
        self.base_inertial = (np.array(dyn[3]), quaternion_to_matrix(dyn[4]))

    def close(self):
        pb.disconnect(self.client)

    def set_q(self, q, base_R=None, base_p=None):
        """Joint values from our q; the base (link frame) pose if given."""
        for j, i in self.movable:
            pb.resetJointState(self.uid, j, q[i], physicsClientId=self.client)
        if base_R is not None:
            loc, Rloc = self.base_inertial
            com = base_p + base_R @ loc
            pb.resetBasePositionAndOrientation(
                self.uid, com.tolist(), matrix_to_quaternion(base_R @ Rloc).tolist(), physicsClientId=self.client
            )

    def link_frame(self, link):
        """(R, p) of the URDF link frame in the world."""
        if link == self.base_link:
            p, quat = pb.getBasePositionAndOrientation(self.uid, physicsClientId=self.client)
            loc, Rloc = self.base_inertial
            R = quaternion_to_matrix(quat) @ Rloc.T
            return R, np.array(p) - R @ loc
        ls = pb.getLinkState(self.uid, self.links[link], computeForwardKinematics=True, physicsClientId=self.client)
        Rcom = quaternion_to_matrix(ls[1])
        Rloc = quaternion_to_matrix(ls[3])
        R = Rcom @ Rloc.T
        return R, np.array(ls[0]) - R @ np.array(ls[2])

    def com(self):
        """Whole-body centre of mass [m] from PyBullet's link COM frames and masses."""
        total, acc = 0.0, np.zeros(3)
        m = pb.getDynamicsInfo(self.uid, -1, physicsClientId=self.client)[0]
        if self.fixed_base:  # PyBullet zeroes a fixed base's mass; take the file's
            m = self.robot.body(self.base_link).mass
        p, _ = pb.getBasePositionAndOrientation(self.uid, physicsClientId=self.client)
        total += m
        acc += m * np.array(p)
        for j in self.links.values():
            m = pb.getDynamicsInfo(self.uid, j, physicsClientId=self.client)[0]
            ls = pb.getLinkState(self.uid, j, computeForwardKinematics=True, physicsClientId=self.client)
            total += m
            acc += m * np.array(ls[0])
        return acc / total

    def jacobian(self, link, point, q):
        """(J_T, J_R) of a point (link frame) over our dof columns, in world axes.

        PyBullet gives them in the axes of the base's COM frame; fixed base only."""
        qs = [float(q[i]) for _, i in self.movable]
        zeros = [0.0] * len(qs)
        JT, JR = pb.calculateJacobian(
            self.uid, self.links[link], list(map(float, point)), qs, zeros, zeros, physicsClientId=self.client
        )
        out = np.zeros((6, self.robot.dof))
        cols = [i for _, i in self.movable]
        _, quat = pb.getBasePositionAndOrientation(self.uid, physicsClientId=self.client)
        R_base_com = quaternion_to_matrix(quat)
        out[:3, cols] = R_base_com @ np.array(JT)
        out[3:, cols] = R_base_com @ np.array(JR)
        return out
