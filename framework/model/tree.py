"""The robot's tree as flat read-only arrays: :class:`RobotTree`, the contract of the compiled
kernels and of every module that evaluates the tree. A leaf of its own, so that the kinematics
reads it without importing the robot that makes it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class RobotTree:
    """The robot's tree as flat read-only arrays, the contract of the compiled kernels and
    of every module that evaluates the tree (:class:`~actionframes.model.kinematics.Kinematics`,
    the tick, the collision potential). A node is a body's frame or a joint's frame of the
    tree, parents before children; ``Robot.tree`` is made again when objects are added, so
    read it per set-up, not once for the robot's life.

    Attributes:
        parent: every node's parent node, −1 at the root, (nodes,) int.
        joint_type: every node's joint type (``FIXED``, ``REVOLUTE``, ``PRISMATIC`` of
            :mod:`actionframes.model._kernels`), (nodes,) int.
        node_dof: every node's dof index into q, −1 for a fixed node, (nodes,) int.
        body_node: every body's node, (bodies,) int.
        body_nodes: the same as Python ints (for indexing from Python, faster than the array).
        body_by_name: body name → body index (read-only mapping).
        joint_by_name: dof name → index into q (read-only mapping).
        rotation_dof: the first rotational dof of every floating body, (floating,) int.
        rotation_node: the node of every floating body, (floating,) int.
        forward: the two packed arrays the forward pass takes (``_kernels.forward_packed``):
            the ints (parent, joint type, node dof, rotation dof, rotation node) and the floats
            (fixed rotations, fixed offsets [m], joint axes), concatenated.
        mass: every body's mass [kg], (bodies,).
        com_local: every body's centre of mass in its own frame [m], (bodies, 3).
        inertia_local: every body's inertia about its centre of mass in its own axes
            [kg m²], (bodies, 3, 3).
        robot_bodies: the indices of the robot's own bodies (objects excluded), (k,) int.
    """

    parent: NDArray[np.int64]
    joint_type: NDArray[np.int64]
    node_dof: NDArray[np.int64]
    body_node: NDArray[np.int64]
    body_nodes: tuple[int, ...]
    body_by_name: Mapping[str, int]
    joint_by_name: Mapping[str, int]
    rotation_dof: NDArray[np.int64]
    rotation_node: NDArray[np.int64]
    forward: tuple[NDArray[np.int64], NDArray[np.float64]]
    mass: NDArray[np.float64]
    com_local: NDArray[np.float64]
    inertia_local: NDArray[np.float64]
    robot_bodies: NDArray[np.int64]


__all__ = ["RobotTree"]
