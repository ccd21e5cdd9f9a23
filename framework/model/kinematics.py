"""Kinematics of one configuration: computed once per tick, read by everything else.

One forward pass from the root gives every body's world rotation and position and
every joint's world axis and anchor. Jacobians, the COM and the momentum Jacobians
reuse those results (paper §2): nothing recomputes forward kinematics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError
from actionframes.model import _kernels as K
from actionframes.model.tree import RobotTree
from actionframes.parameters import read_only, read_only_view, vector


class KinematicRobot(Protocol):
    """What the kinematics reads of a robot (:class:`actionframes.model.robot.Robot` is one): a
    protocol, so that the robot, which makes its kinematics, and the kinematics need not
    import each other. ``Kinematics.robot`` is the robot itself."""

    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def tree(self) -> RobotTree: ...
    @property
    def bodies(self) -> Sequence[Any]: ...  # Body records: .index, .name, .mass, ...
    def body_index(self, body: str | int) -> int: ...
    def check_q(self, q: ArrayLike, name: str = "q") -> NDArray[np.float64]: ...


_ORIGIN = read_only(np.zeros(3))
_ZERO_CACHE: dict[int, NDArray[np.float64]] = {}  # read-only q̇ = 0 per dof count


class Kinematics:
    """World poses, Jacobians and mass quantities of a robot at one configuration.

    Args:
        robot: the kinematic tree.
        q: joint vector (dof,) [rad or m].
        qd: joint velocities (dof,) [rad/s or m/s]; zero when not given.
        base_velocity: the meaning of a floating body's three rotational columns
            (``<name>_rx, _ry, _rz``, and of their entries of qd). ``"coordinates"``
            (default): the rates of the x-y'-z'' angles, J = ∂x/∂q, singular at pitch
            ±π/2 (the x and z'' axes align). ``"body"``: the body-frame angular velocity
            ω about the body's own x, y, z axes, never singular; the controller solves in
            this convention and integrates with :meth:`Robot.integrate`. Poses are the same
            in both; only those three columns (and :attr:`joint_axes`) differ.

    Bodies are given by name or by index in ``robot.bodies`` (0 ≤ index < n_bodies;
    negative indices are refused, not counted from the end). Jacobians are world-frame,
    (·, dof), with the translational rows first; a ``point`` is in the body's own
    coordinates [m], 3 finite numbers. Returned arrays of poses are read-only views;
    Jacobians are fresh arrays.

    Attributes:
        robot: the robot it was computed for; q, qd: its joint positions and velocities
            (dof,), read-only.
        base_velocity: as given.
        node_rotations: the world rotation of every tree node (``robot.tree``), (nodes, 3, 3).
        node_positions: the world position of every tree node [m], (nodes, 3).
        joint_axes: the world axis of every dof, (dof, 3) (in the ``"body"`` convention a
            floating body's own axes for its three rotational dofs).
        joint_anchors: the world anchor (a point on the axis) of every dof [m], (dof, 3).

    The four arrays are what the compiled kernels read (with ``robot.tree``); all are
    read-only and never change after construction: read them, don't assign them.

    Raises (every method):
        UnknownNameError: an unknown body name or an index out of range.
        ParameterError: a point that is not 3 finite numbers.
    """

    __slots__ = (
        "robot",
        "q",
        "qd",
        "base_velocity",
        "_block",
        "_nn",
        "_R",
        "_p",
        "_axes",
        "_anchors",
        "_com_w",
        "_inertia_w",
        "_com",
    )
    _block: NDArray[np.float64]
    _R: NDArray[np.float64] | None
    _p: NDArray[np.float64] | None
    _axes: NDArray[np.float64] | None
    _anchors: NDArray[np.float64] | None
    _com_w: NDArray[np.float64] | None  # made when first asked for
    _inertia_w: NDArray[np.float64] | None
    _com: NDArray[np.float64] | None

    def __init__(
        self, robot: KinematicRobot, q: ArrayLike, qd: ArrayLike | None = None, *, base_velocity: str = "coordinates"
    ):
        if base_velocity not in ("coordinates", "body"):
            raise ParameterError(f"Kinematics: base_velocity must be 'coordinates' or 'body', got {base_velocity!r}")
        qd_ = None if qd is None else robot.check_q(qd, "qd")
        self._compute(robot, robot.check_q(q), qd_, base_velocity)  # copies, so freezing them leaves the caller's alone

    @classmethod
    def of_checked(
        cls, robot: KinematicRobot, q: NDArray[np.float64], qd: NDArray[np.float64] | None, base_velocity: str
    ) -> Kinematics:
        """The Kinematics of a q (and q̇) the caller has checked already (the controller's
        own state, each tick): the same as the constructor without its checks; q and q̇
        are copied."""
        kin = cls.__new__(cls)
        kin._compute(robot, q.copy(), None if qd is None else qd.copy(), base_velocity)
        return kin

    @classmethod
    def of_forward_pass(
        cls,
        robot: KinematicRobot,
        q: NDArray[np.float64],
        qd: NDArray[np.float64],
        base_velocity: str,
        block: NDArray[np.float64],
    ) -> Kinematics:
        """The Kinematics of a forward pass made already (the compiled tick's, of the q after
        it): ``block`` (nodes·12 + dof·6,) holds the node rotations and positions, joint axes
        and anchors in that order, and becomes its arrays as views, as q and q̇ do (not
        copied: their owner never changes them in place, and made all three read-only)."""
        kin = cls.__new__(cls)
        kin._of_block(robot, q, qd, base_velocity, block)
        return kin

    def _of_block(
        self,
        robot: KinematicRobot,
        q: NDArray[np.float64],
        qd: NDArray[np.float64],
        base_velocity: str,
        block: NDArray[np.float64],
    ) -> None:
        """:meth:`of_forward_pass`'s state (each tick a Python task is evaluated: the least it
        can cost; the arrays are made when first read)."""
        self.robot, self.q, self.qd, self.base_velocity = robot, q, qd, base_velocity
        self._block, self._nn = block, (block.shape[0] - 6 * q.shape[0]) // 12
        self._R = self._p = self._axes = self._anchors = None
        self._com_w = self._inertia_w = self._com = None

    def _compute(
        self, robot: KinematicRobot, q: NDArray[np.float64], qd: NDArray[np.float64] | None, base_velocity: str
    ) -> None:
        """The forward pass at q."""
        self.robot = robot
        self.q = q
        if qd is None:
            qd = _ZERO_CACHE.get(robot.dof)
            if qd is None:
                qd = _ZERO_CACHE.setdefault(robot.dof, read_only(np.zeros(robot.dof)))
        self.qd = qd
        nn, n = robot.tree.parent.shape[0], q.shape[0]
        block = np.empty(12 * nn + 6 * n)  # laid out as of_forward_pass's
        self.q.setflags(write=False)  # (before the pass: the compiled tick passes q read-only too, one version)
        self.qd.setflags(write=False)
        # with "body", a floating body's own axes; its anchors are its origin already
        R, p = block[: 9 * nn].reshape((nn, 3, 3)), block[9 * nn : 12 * nn].reshape((nn, 3))
        axes, anchors = block[12 * nn : 12 * nn + 3 * n].reshape((n, 3)), block[12 * nn + 3 * n :].reshape((n, 3))
        K.forward_packed(*robot.tree.forward, self.q, R, p, axes, anchors, base_velocity == "body")
        for a in (block, R, p, axes, anchors):
            a.setflags(write=False)  # (half the time of flags.writeable)
        self._block, self._nn = block, nn
        self._R, self._p, self._axes, self._anchors = R, p, axes, anchors
        self.base_velocity = base_velocity
        self._com_w = self._inertia_w = self._com = None

    # -- the forward pass's arrays: views of one block, each made when first read (a tick's
    # Python task reads one or two of them; the Jacobians pass the block whole) ----------
    @property
    def node_rotations(self) -> NDArray[np.float64]:
        """The world rotation of every tree node, (nodes, 3, 3), read-only."""
        R = self._R
        if R is None:
            nn = self._nn
            R = self._R = self._block[: 9 * nn].reshape((nn, 3, 3))
        return R

    @property
    def node_positions(self) -> NDArray[np.float64]:
        """The world position of every tree node [m], (nodes, 3), read-only."""
        p = self._p
        if p is None:
            nn = self._nn
            p = self._p = self._block[9 * nn : 12 * nn].reshape((nn, 3))
        return p

    @property
    def joint_axes(self) -> NDArray[np.float64]:
        """The world axis of every dof, (dof, 3), read-only."""
        a = self._axes
        if a is None:
            o, n = 12 * self._nn, self.q.shape[0]
            a = self._axes = self._block[o : o + 3 * n].reshape((n, 3))
        return a

    @property
    def joint_anchors(self) -> NDArray[np.float64]:
        """The world anchor (a point on the axis) of every dof [m], (dof, 3), read-only."""
        a = self._anchors
        if a is None:
            o, n = 12 * self._nn + 3 * self.q.shape[0], self.q.shape[0]
            a = self._anchors = self._block[o : o + 3 * n].reshape((n, 3))
        return a

    # -- poses ---------------------------------------------------------------------------
    def _node(self, body: str | int) -> int:
        tree = self.robot.tree
        nodes = tree.body_nodes
        if type(body) is int and 0 <= body < len(nodes):  # the fast paths of the inner loops
            return nodes[body]
        if type(body) is str:
            i = tree.body_by_name.get(body)
            if i is not None:
                return nodes[i]
        return nodes[self.robot.body_index(body)]

    def _point(self, point: ArrayLike, param: str, method: str) -> NDArray[np.float64]:
        if point is _ORIGIN:
            return _ORIGIN
        if (
            type(point) is np.ndarray
            and point.shape == (3,)
            and point.dtype == np.float64
            and math.isfinite(point[0] + point[1] + point[2])
        ):  # the inner loops' case, in 0.4 µs
            return point
        return vector(point, 3, param, f"Kinematics.{method}")

    def rotation(self, body: str | int) -> NDArray[np.float64]:
        """Rotation A_0b from the body's frame to the world, (3, 3), read-only."""
        return self.node_rotations[self._node(body)]

    def position(self, body: str | int, point: ArrayLike | None = None) -> NDArray[np.float64]:
        """World position [m] of the body's origin, or of a ``point`` on it, (3,)."""
        i = self._node(body)
        if point is None:  # one slice of the block (a Python task's inner loop: the least it can cost)
            o = 9 * self._nn + 3 * i
            return self._block[o : o + 3]
        return self.node_positions[i] + self.node_rotations[i] @ self._point(point, "point", "position")

    def transform(self, body: str | int) -> NDArray[np.float64]:
        """Homogeneous transform body→world, (4, 4)."""
        i = self._node(body)
        T = np.eye(4)
        T[:3, :3] = self.node_rotations[i]
        T[:3, 3] = self.node_positions[i]
        return T

    # -- Jacobians -------------------------------------------------------------------------
    def jacobian(self, body: str | int, point: ArrayLike = _ORIGIN) -> NDArray[np.float64]:
        """Jacobian of a point on a body: rows (ṙ [m/s], ω [rad/s]) = J·q̇, (6, dof)."""
        return self._jacobian(body, point, 6)

    def _jacobian(self, body: str | int, point: ArrayLike, rows: int) -> NDArray[np.float64]:
        """The first ``rows`` rows of :meth:`jacobian` (of a fresh array)."""
        i = self._node(body)
        t = self.robot.tree
        if point is _ORIGIN:  # one compiled call of two arrays (a plugin's task in Python calls it each tick)
            out = np.zeros((rows, self.q.shape[0]))
            _origin_jacobian(t.forward[0], self._block, i, out)
            return out
        r = read_only(self.node_positions[i] + self.node_rotations[i] @ self._point(point, "point", "jacobian"))
        out = np.zeros((rows, self.q.shape[0]))
        K.point_jacobian(t.parent, t.joint_type, t.node_dof, self.joint_axes, self.joint_anchors, i, r, out)
        return out

    def jacobian_world_point(self, body: str | int, point_w: ArrayLike) -> NDArray[np.float64]:
        """Like :meth:`jacobian`, for a point given in world coordinates that moves with the body."""
        out = np.zeros((6, self.robot.dof))
        r_ = self.robot
        t = r_.tree
        K.point_jacobian(
            t.parent,
            t.joint_type,
            t.node_dof,
            self.joint_axes,
            self.joint_anchors,
            self._node(body),
            read_only_view(self._point(point_w, "point_w", "jacobian_world_point")),
            out,
        )
        return out

    def body_jacobians(self) -> NDArray[np.float64]:
        """Jacobians of every body's origin in one pass, (n_bodies, 6, dof)."""
        r_ = self.robot
        t = r_.tree
        out = np.zeros((len(r_.bodies), 6, r_.dof))
        K.body_jacobians(
            t.parent,
            t.joint_type,
            t.node_dof,
            self.joint_axes,
            self.joint_anchors,
            t.body_node,
            self.node_positions,
            out,
        )
        return out

    def translational_jacobian(self, body: str | int, point: ArrayLike = _ORIGIN) -> NDArray[np.float64]:
        """J_T of a point on a body, (3, dof)."""
        if point is _ORIGIN:  # (:meth:`_jacobian`'s first case, without its call: a Python task's inner loop)
            out = np.zeros((3, self.q.shape[0]))
            _origin_jacobian(self.robot.tree.forward[0], self._block, self._node(body), out)
            return out
        return self._jacobian(body, point, 3)

    def rotational_jacobian(self, body: str | int) -> NDArray[np.float64]:
        """J_R of a body, (3, dof)."""
        return self.jacobian(body)[3:]

    def points_jacobians(self, bodies: Sequence[int] | NDArray[np.int64], points_w: ArrayLike) -> NDArray[np.float64]:
        """Translational Jacobians of k world points, point k moving with body bodies[k]:
        (k, 3, dof). One call for many points (collision pairs).

        Raises:
            ParameterError: bodies not k indices in range, points not (k, 3) finite numbers
                (checked here: the compiled kernel does not check its bounds).
        """
        r_ = self.robot
        t = r_.tree
        try:
            idx = np.asarray(bodies)
            pts = np.ascontiguousarray(points_w, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(
                f"Kinematics.points_jacobians: bodies must be body indices and points_w (k, 3) numbers: {exc}"
            ) from None
        if pts.ndim == 1 and pts.size == 3:
            pts = pts.reshape(1, 3)
        idx = idx.reshape(-1) if idx.ndim == 0 else idx
        if idx.size == 0:
            idx = idx.astype(np.int64)  # np.asarray([]) is float
        if idx.ndim != 1 or (idx.size and idx.dtype.kind not in "iu"):
            raise ParameterError(
                f"Kinematics.points_jacobians: bodies must be a sequence of body indices, got {bodies!r}"
            )
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] != idx.size:
            raise ParameterError(
                f"Kinematics.points_jacobians: points_w must have shape ({idx.size}, 3), one point "
                f"per body, got {pts.shape}"
            )
        n = len(r_.bodies)
        try:
            if idx.size and idx.min() < 0:  # numpy would count it from the end
                raise IndexError
            nodes = t.body_node[idx]  # IndexError above the range
        except IndexError:
            raise ParameterError(
                f"Kinematics.points_jacobians: body indices must lie in [0, {n}) "
                f"of robot {r_.name!r}, got {idx.min()} .. {idx.max()}"
            ) from None
        if not math.isfinite(pts.sum()) and not np.isfinite(pts).all():  # the sum: 3x faster when all is well
            raise ParameterError("Kinematics.points_jacobians: points_w must be finite")
        out = np.zeros((pts.shape[0], 3, r_.dof))
        nodes, pts = read_only(nodes), read_only_view(pts)  # (the tick's version of the kernel)
        K.points_jacobians(t.parent, t.joint_type, t.node_dof, self.joint_axes, self.joint_anchors, nodes, pts, out)
        return out

    # -- mass quantities ---------------------------------------------------------------------
    def _bodies(self, bodies: Sequence[str | int] | None) -> NDArray[np.int64]:
        if bodies is None:
            return self.robot.tree.robot_bodies
        if isinstance(bodies, (str, bytes, int, np.integer)) or not isinstance(bodies, (Sequence, np.ndarray)):
            raise ParameterError(
                f"Kinematics: bodies must be a list of body names or indices (or None for the "
                f"whole robot), got {bodies!r}"
            )
        return read_only(np.array([self.robot.body_index(b) for b in bodies], dtype=np.int64))

    @property
    def body_coms(self) -> NDArray[np.float64]:
        """World centre of mass of every body [m], (n_bodies, 3), read-only."""
        if self._com_w is None:
            r_ = self.robot
            t = r_.tree
            com_w = np.empty((len(r_.bodies), 3))
            K.body_coms(t.body_node, self.node_rotations, self.node_positions, t.com_local, com_w)
            com_w.flags.writeable = False
            self._com_w = com_w
        return self._com_w

    def com(self, bodies: Sequence[str | int] | None = None) -> NDArray[np.float64]:
        """Centre of mass [m] of the robot (objects excluded), or of the listed bodies, (3,)."""
        if bodies is None and self._com is not None:
            return self._com
        idx = self._bodies(bodies)
        if self.robot.tree.mass[idx].sum() <= 0:
            raise ParameterError(
                f"the bodies {[self.robot.bodies[i].name for i in idx][:6]} have no mass: no centre of mass"
            )
        c = K.mass_center(self.robot.tree.mass, self.body_coms, idx)
        if bodies is None:
            c.flags.writeable = False
            self._com = c
        return c

    def com_jacobian(self, bodies: Sequence[str | int] | None = None) -> NDArray[np.float64]:
        """Jacobian of :meth:`com` [m/s per unit q̇], (3, dof)."""
        idx = self._bodies(bodies)
        r_ = self.robot
        t = r_.tree
        out = np.zeros((3, r_.dof))
        K.com_jacobian(
            t.parent,
            t.joint_type,
            t.node_dof,
            self.joint_axes,
            self.joint_anchors,
            t.body_node,
            t.mass,
            self.body_coms,
            idx,
            out,
        )
        out /= t.mass[idx].sum()
        return out

    def linear_momentum_jacobian(self, bodies: Sequence[str | int] | None = None) -> NDArray[np.float64]:
        """Jacobian of the linear momentum P = J·q̇ [kg m/s], (3, dof)."""
        idx = self._bodies(bodies)
        return self.com_jacobian(bodies) * self.robot.tree.mass[idx].sum()

    @property
    def body_inertias(self) -> NDArray[np.float64]:
        """World-axes inertia tensor of every body about its COM [kg m²], (n_bodies, 3, 3)."""
        if self._inertia_w is None:
            r_ = self.robot
            t = r_.tree
            Rb = self.node_rotations[t.body_node]
            I = Rb @ t.inertia_local @ Rb.transpose(0, 2, 1)
            I.flags.writeable = False
            self._inertia_w = I
        return self._inertia_w

    def angular_momentum_jacobian(self, bodies: Sequence[str | int] | None = None) -> NDArray[np.float64]:
        """Jacobian of the angular momentum about the COM, L = J·q̇ [kg m²/s], (3, dof)."""
        idx = self._bodies(bodies)
        r_ = self.robot
        t = r_.tree
        out = np.zeros((3, r_.dof))
        c = self.com(bodies)
        K.angular_momentum_jacobian(
            t.parent,
            t.joint_type,
            t.node_dof,
            self.joint_axes,
            self.joint_anchors,
            t.body_node,
            t.mass,
            self.body_coms,
            self.body_inertias,
            idx,
            read_only_view(c),
            out,
        )
        return out

    def linear_momentum(self) -> NDArray[np.float64]:
        """Linear momentum of the robot at (q, q̇) [kg m/s], (3,)."""
        return self.linear_momentum_jacobian() @ self.qd

    def angular_momentum(self) -> NDArray[np.float64]:
        """Angular momentum of the robot about its COM at (q, q̇) [kg m²/s], (3,)."""
        return self.angular_momentum_jacobian() @ self.qd

    def __repr__(self) -> str:
        return f"Kinematics({self.robot.name!r}, dof={self.robot.dof})"


@njit(cache=True, nogil=True)
def _origin_jacobian(tree, block, node, out):
    """The Jacobian of tree node ``node``'s origin into ``out`` (6 or 3 rows, dof; zeros), of the packed
    tree (``RobotTree.forward[0]``) and a forward pass's block (see
    :meth:`Kinematics.of_forward_pass`): two arrays and no array returned, since each costs
    on every call from Python."""
    n = out.shape[1]
    nn = (block.shape[0] - 6 * n) // 12
    p = block[9 * nn : 12 * nn].reshape((nn, 3))
    axes, anchors = (
        block[12 * nn : 12 * nn + 3 * n].reshape((n, 3)),
        block[12 * nn + 3 * n : 12 * nn + 6 * n].reshape((n, 3)),
    )
    K.point_jacobian(tree[:nn], tree[nn : 2 * nn], tree[2 * nn : 3 * nn], axes, anchors, node, p[node], out)


__all__ = ["Kinematics"]
