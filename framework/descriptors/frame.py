"""The reference frame contract (plugin group ``actionframes.frames``).

A reference frame gives, from a Kinematics, the pose of its origin (rotation A_0F
from frame to world, position r_0F) and the Jacobians of that origin (J_T, J_R), so
that a task can be expressed relative to it (paper eq. 1–3) whether the frame is a
body of the tree or derived from several bodies (the support frame, the COM frame).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from actionframes.descriptors.frame_form import FrameForm, as_form, form_arrays, form_blocks

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot


@dataclass(frozen=True, slots=True)
class Pose:
    """A frame's pose in the world.

    Attributes:
        R: rotation from the frame's coordinates to world coordinates, (3, 3).
        p: position of the frame's origin in world coordinates [m], (3,).
    """

    R: NDArray[np.float64]
    p: NDArray[np.float64]

    def matrix(self) -> NDArray[np.float64]:
        """The homogeneous transform frame→world, (4, 4)."""
        T = np.eye(4)
        T[:3, :3] = self.R
        T[:3, 3] = self.p
        return T


@dataclass(frozen=True, slots=True)
class FrameJacobians:
    """Jacobians of a frame's origin, world coordinates.

    Attributes:
        JT: translational Jacobian, ṙ_0F = JT·q̇ [m/s], (3, dof).
        JR: rotational Jacobian, ω_F = JR·q̇ [rad/s], (3, dof).
    """

    JT: NDArray[np.float64]
    JR: NDArray[np.float64]


class Frame(ABC):
    """Base class of every reference frame.

    Args:
        robot: the kinematic tree the frame is defined on.
    """

    #: True when the frame never moves with q (e.g. the world): tasks skip its Jacobians.
    fixed: bool = False

    def __init__(self, robot: Robot):
        self.robot = robot

    @abstractmethod
    def pose(self, kin: Kinematics) -> Pose:
        """The frame's pose at the configuration of ``kin``."""

    @abstractmethod
    def jacobians(self, kin: Kinematics) -> FrameJacobians:
        """The Jacobians (JT, JR) of the frame's origin at ``kin``, each (3, dof)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class DerivedFrame(Frame):
    """A frame computed from several bodies (the support frame, the COM frame).

    Subclasses give the frame's :meth:`form` (a :class:`~actionframes.descriptors.frame_form.FrameForm`,
    the weighted mean of points on bodies) or implement :meth:`compute_blocks`; with a
    form, the controller's compiled tick computes the frame inside its call. The blocks are
    computed once per Kinematics and shared by every task in this frame (the relative
    kinematics read them directly, see ``actionframes.descriptors.relative.frame_blocks``).
    """

    def __init__(self, robot: Robot):
        super().__init__(robot)
        self._cache: tuple | None = None
        self._form_arrays: tuple | None = None

    def form(self) -> FrameForm | None:
        """The frame as a :class:`~actionframes.descriptors.frame_form.FrameForm`, or None (the
        default: :meth:`compute_blocks` gives its blocks)."""
        return None

    def compute_blocks(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """P (4, 3) = [R; p] (rotation frame→world, origin [m]) and G (6, dof) = [J_T; J_R];
        by default those of :meth:`form`."""
        if self._form_arrays is None:
            name = type(self).__name__
            form = as_form(self.form(), name)
            if form is None:
                raise NotImplementedError(f"{name}: a DerivedFrame gives its form() or implements compute_blocks")
            self._form_arrays = form_arrays([form], self.robot, [name])
        return form_blocks(self._form_arrays, kin)

    def blocks(self, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`compute_blocks` at ``kin``, cached for that Kinematics, read-only."""
        c = self._cache
        if c is None or c[0] is not kin:
            P, G = self.compute_blocks(kin)
            P.flags.writeable = False
            G.flags.writeable = False
            c = self._cache = (kin, P, G)
        return c[1], c[2]

    def pose(self, kin: Kinematics) -> Pose:
        P, _ = self.blocks(kin)
        return Pose(P[:3], P[3])

    def jacobians(self, kin: Kinematics) -> FrameJacobians:
        _, G = self.blocks(kin)
        return FrameJacobians(G[:3], G[3:])


__all__ = ["Frame", "DerivedFrame", "FrameForm", "Pose", "FrameJacobians"]
