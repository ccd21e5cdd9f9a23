r"""Relative kinematics (paper eq. 1–3): the one place every task descriptor uses.

A task relates an *effector* (body 2: a point on a body, or a moving point such as the
centre of mass) to a *reference* frame (1), and expresses the result in a frame F
(default: the reference). Subscript 0 is the world; A_F0 = R_Fᵀ maps world coordinates
to F's; J_T, J_R are world-frame translational and rotational Jacobians; r_12 = r_2 − r_1.

**Position** (eq. 1–2)::

    x = A_F0 r_12
    ẋ = A_F0 (J_T2 − J_T1 + r̃_12 J_RF) q̇

Derivation: ẋ = A_F0 ṙ_12 + Ȧ_F0 r_12 and Ȧ_F0 = −A_F0 ω̃_F, so
ẋ = A_F0 (ṙ_2 − ṙ_1 − ω_F × r_12) = A_F0 (J_T2 − J_T1 + r̃_12 J_RF) q̇. The vector is the
difference of both points' world velocities; the cross-product term belongs to the frame
the vector is *expressed* in. For F = 1 this is the paper's eq. 2, and then
J_T1 − r̃_12 J_R1 is the Jacobian of the point of body 1 that coincides with r_2: joints
that move both bodies cancel exactly and are skipped.

**Orientation** (eq. 3): the relative rotation A_12 = A_10 A_02 = R_1ᵀ R_2 obeys
Ȧ_12 = ω̃_12 A_12 with the relative angular velocity, in frame-1 coordinates::

    ω_12 = A_10 (J_R2 − J_R1) q̇

so for a small step Δq, log(A_12(q + Δq)·A_12(q)ᵀ) ≈ A_10 (J_R2 − J_R1) Δq (a rotation vector).
A direction d fixed in body 2 moves in frame 1 as ḋ = ω_12 × d.

**Orientation in F's axes**: the same relative rotation written in F's axes (as eq. 1
writes r_12 in F's axes) is M = A_F1 A_12 A_1F = R_Fᵀ N R_F with N = R_2 R_1ᵀ. From
Ṅ = ω̃_2 N − N ω̃_1 and Ṙ_F = ω̃_F R_F, Ṁ = Ω̃ M with::

    Ω = A_F0 (ω_2 − ω_F − N (ω_1 − ω_F)) = A_F0 (J_R2 − J_R1 + (I − N)(J_R1 − J_RF)) q̇

which is A_10 (J_R2 − J_R1) q̇ again for F = 1 (``euler`` with ``expressed_in``).

Frames with ``fixed = True`` contribute no Jacobian terms. A frame rigidly attached to a
body (or to the world) says so with an ``attachment`` attribute (:class:`Attachment`);
its Jacobian columns are then computed along the tree in the same compiled pass.
Any other :class:`~actionframes.descriptors.frame.Frame` is evaluated through its ``pose`` and
``jacobians`` methods, or, faster, through an optional ``blocks(kin)`` method returning
P (4, 3) = [R; p] and G (6, dof) = [J_T; J_R] (see :func:`frame_blocks`).

:class:`RelativeKinematics` precomputes, in its constructor, everything q does not
change (node indices, the joints on each path, offsets) and evaluates one descriptor
flavour (position rows, Euler angles, pose, polar angles, inclination, the whole relative
transform) with a single compiled call; the kernels are in ``_relative_kernels``.

This is the public building block of task descriptors, the plugin guide's recommended way
to write one: make it once in the task's constructor, evaluate it per Kinematics::

    rel = RelativeKinematics(robot, "l_hand", reference="head", owner="MyTask")
    x, J = rel.position(kin)         # (3,), (3, dof)
    R, JR = rel.rotation(kin)        # A_12 (3, 3), (3, dof)
    run = rel.evaluator("position")  # the same, with the least Python per call
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes import parameters as par
from actionframes.descriptors._relative_kernels import (
    _FLAVOURS,
    _NO_G,
    _NO_P,
    BODY,
    COM,
    GENERIC,
    GENERIC_FIXED,
    HEADER,
    WORLD,
    _k_com_position,
    _k_transform,
    _kb_com_position,
    _kb_position,
    _kb_transform,
)
from actionframes.descriptors.frame import Frame
from actionframes.errors import ParameterError
from actionframes.model import _kernels as _K
from actionframes.model._kernels import FIXED

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot


@dataclass(frozen=True)
class Attachment:
    """How a frame is fixed to the tree: to one body with a constant offset, or to the world.

    A :class:`~actionframes.descriptors.frame.Frame` that exposes one as its ``attachment`` attribute
    is evaluated inside the compiled relative kinematics (no ``pose``/``jacobians`` calls).

    Attributes:
        body: index of the body, or None for the world.
        R: rotation from the frame to the body (or world), (3, 3).
        p: the frame's origin in body (or world) coordinates [m], (3,).
    """

    body: int | None
    R: NDArray[np.float64]
    p: NDArray[np.float64]


class Evaluation(NamedTuple):
    """A task value and its Jacobian at one configuration.

    Attributes:
        x: value, (m,).
        J: Jacobian, (m, dof).
    """

    x: NDArray[np.float64]
    J: NDArray[np.float64]


class Rotation(NamedTuple):
    """A relative rotation and its angular Jacobian at one configuration.

    Attributes:
        R: the relative rotation A_12 = R_1ᵀ R_2 (effector to reference coordinates), (3, 3).
        J: the relative angular velocity ω_2 − ω_1 in the axes of F, A_F0 (J_R2 − J_R1)
            [rad/s per unit q̇], (3, dof).
    """

    R: NDArray[np.float64]
    J: NDArray[np.float64]


class RelativeTransform(NamedTuple):
    """The effector's whole relative transform and its Jacobians at one configuration.

    Attributes:
        R: relative rotation A_12, (3, 3).
        p: position A_F0 r_12 [m], (3,).
        JT: A_F0 (J_T2 − J_T1 + r̃_12 J_RF), (3, dof).
        JR: A_F0 (J_R2 − J_R1), (3, dof).
    """

    R: NDArray[np.float64]
    p: NDArray[np.float64]
    JT: NDArray[np.float64]
    JR: NDArray[np.float64]


def _path(robot: Robot, body: int) -> list[tuple[int, int]]:
    """(dof, joint type) of every joint between the world and ``body``, body first."""
    out = []
    i = robot.tree.body_nodes[body]
    while i >= 0:
        t = int(robot.tree.joint_type[i])
        if t != FIXED:
            out.append((int(robot.tree.node_dof[i]), t))
        i = int(robot.tree.parent[i])
    return out


def frame_blocks(frame: Frame, kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A frame's pose and Jacobians as two arrays: P (4, 3) = [R; p], G (6, dof) = [J_T; J_R].

    Uses the frame's own ``blocks(kin)`` when it has one (the built-in derived frames do:
    no copies), else its ``pose`` and ``jacobians`` (G is zero for a fixed frame).
    """
    blocks = getattr(frame, "blocks", None)
    if blocks is not None:
        P, G = blocks(kin)
        return par.read_only_view(P), par.read_only_view(G)  # (read-only: one signature per kernel)
    pose = frame.pose(kin)
    P = np.empty((4, 3))
    P[:3] = pose.R
    P[3] = pose.p
    G = np.zeros((6, kin.joint_axes.shape[0]))
    if not frame.fixed:
        jac = frame.jacobians(kin)
        G[:3] = jac.JT
        G[3:] = jac.JR
    return par.read_only(P), par.read_only(G)


def _reference_blocks(ref: Frame | None, ff: Frame | None, kin: Kinematics) -> tuple[NDArray[np.float64], ...]:
    """:func:`frame_blocks` of the reference and the expressed-in frame (empty placeholders
    where a frame is the world, which the kernels read as such): P1, G1, PF, GF."""
    P1, G1 = (_NO_P, _NO_G) if ref is None else frame_blocks(ref, kin)
    PF, GF = (_NO_P, _NO_G) if ff is None else frame_blocks(ff, kin)
    return P1, G1, PF, GF


def _rotation(frame: Frame) -> tuple[int | None, NDArray[np.float64]] | None:
    """(body, R offset) when ``frame`` is attached, else None (for comparing rotations)."""
    att = getattr(frame, "attachment", None)
    return (att.body, np.asarray(att.R)) if isinstance(att, Attachment) else None


def same_rotation(a: Frame, b: Frame) -> bool:
    """True when two frames certainly have the same rotation at every q."""
    if a is b:
        return True
    ra, rb = _rotation(a), _rotation(b)
    return ra is not None and rb is not None and ra[0] == rb[0] and bool(np.array_equal(ra[1], rb[1]))


class AlgebraInputs(NamedTuple):
    """What a :class:`RelativeKinematics` hands the compiled plan (:class:`~actionframes.control._plan.DescriptorPlan`):
    its precomputed kernel inputs and the frames the kernels cannot evaluate. Read-only
    arrays, made once in the constructor."""

    #: the typed header, a one-element structured array of dtype :data:`HEADER`
    header: NDArray[np.void]
    #: the joint paths, rows and COM table, (k,) int
    ints: NDArray[np.int64]
    #: the COM table's body masses, normalised, (m,)
    weights: NDArray[np.float64]
    #: whether the reference and F turn alike (F is the reference or fixed to it)
    same_rotation: bool
    #: the reference when it is a frame evaluated through its methods (else None)
    reference_frame: Frame | None
    #: F when it turns otherwise than the reference and is evaluated through its methods (else None)
    expressed_frame: Frame | None


class RelativeKinematics:
    """An effector relative to a reference frame, expressed in a frame F (paper eq. 1–3).

    Made once (in a task's constructor: it validates its parameters and precomputes
    everything q does not change), evaluated once per Kinematics.

    Args:
        robot: the kinematic tree.
        effector: the effector (body 2): a body name or index, or None for the centre of
            mass of ``com_bodies``.
        reference: the reference frame (1): anything :func:`~actionframes.descriptors.frame_resolver.resolve_frame`
            accepts - ``"world"``, a body name, a frame plugin name (``"support"``), a table
            ``{"frame": ..., **parameters}`` or a :class:`~actionframes.descriptors.frame.Frame`
            (a third-party one too).
        expressed_in: the frame F whose axes give the components; None: the reference.
        point: a point on the effector body, in its coordinates [m], (3,).
        com_bodies: with ``effector=None``: the bodies (names or indices, with mass) whose
            centre of mass is the effector point.
        effector_axis: a unit direction fixed in the effector (polar, inclination), (3,).
        reference_axis: a unit direction fixed in the reference (inclination), (3,).
        rows: which components of the position (0 = x, 1 = y, 2 = z) ``position`` returns.
        owner: who builds it, for error messages (e.g. ``"MidpointTask"``).

    Raises:
        UnknownNameError: an unknown body or frame (the message names the parameter and
            the owner, and lists the closest names).
        ParameterError: a malformed value (a frame of another robot, bodies without mass...).

    The methods evaluate at a :class:`~actionframes.model.kinematics.Kinematics` and return
    named records of fresh arrays (:class:`Evaluation`, :class:`Rotation`,
    :class:`RelativeTransform`); :meth:`evaluator` gives (x, J) as a fast function
    returning a plain tuple.
    """

    def __init__(
        self,
        robot: Robot,
        effector: str | int | None,
        reference: Any = "world",
        expressed_in: Any = None,
        *,
        point: ArrayLike | None = None,
        com_bodies: ArrayLike | None = None,
        effector_axis: ArrayLike | None = None,
        reference_axis: ArrayLike | None = None,
        rows: tuple[int, ...] = (0, 1, 2),
        owner: str = "RelativeKinematics",
    ):
        from actionframes.descriptors.frame_resolver import resolve_frame
        from actionframes.model.robot import Robot

        if not isinstance(robot, Robot):
            raise ParameterError(
                f"{owner}: robot must be a Robot (actionframes.load_robot), got {type(robot).__name__}"
            )
        self.robot = robot
        reference = resolve_frame(robot, reference, parameter="reference", owner=owner)
        self.reference = reference
        self.expressed_in = (
            reference
            if expressed_in is None
            else resolve_frame(robot, expressed_in, parameter="expressed_in", owner=owner)
        )
        if effector is not None:
            effector = par.body_index(robot, effector, "effector", owner)
        if point is not None:
            point = par.vector(point, 3, "point", owner)
        rows = _rows(rows, owner)
        if effector is not None and com_bodies is not None:
            raise ParameterError(f"{owner}: give an effector body or com_bodies, not both")
        if effector_axis is not None:
            effector_axis = par.axis(effector_axis, "effector_axis", owner)
        if reference_axis is not None:
            reference_axis = par.axis(reference_axis, "reference_axis", owner)
        self.owner = owner
        same = self._same = same_rotation(reference, self.expressed_in)
        H = np.zeros(1, dtype=HEADER)
        h = H[0]
        if point is not None:
            h["point"] = point
        if effector_axis is not None:
            h["ax2"] = np.asarray(effector_axis, dtype=float)
        if reference_axis is not None:
            h["ax1"] = np.asarray(reference_axis, dtype=float)
        com_table: list[int] = []
        com_paths: list[list[tuple[int, int]]] = []
        weights = np.zeros(0)
        # effector
        if effector is None:
            if com_bodies is None:
                raise ParameterError(f"{owner}: give an effector body or com_bodies")
            bodies = [
                par.body_index(robot, b, "com_bodies", owner) for b in np.asarray(com_bodies).reshape(-1).tolist()
            ]
            mass = robot.tree.mass[bodies]
            if not mass.sum() > 0.0:
                raise ParameterError(f"{owner}: the bodies of the centre of mass have no mass")
            weights = mass / mass.sum()
            com_table = bodies
            com_paths = [_path(robot, b) for b in bodies]
            h["k2"], h["n2"] = COM, -1
            path2: list[tuple[int, int]] = []
        else:
            h["k2"], h["n2"] = BODY, robot.tree.body_nodes[effector]
            path2 = _path(robot, effector)
        self.is_com = effector is None

        def participant(frame: Frame, kind: str, node: str, rotation: str, with_p: bool):
            att = getattr(frame, "attachment", None)
            if isinstance(att, Attachment):
                h[rotation] = np.asarray(att.R, dtype=float)
                if with_p:
                    h["p1"] = np.asarray(att.p, dtype=float)
                if att.body is None:
                    h[kind], h[node] = WORLD, -1
                    return []
                h[kind], h[node] = BODY, robot.tree.body_nodes[att.body]
                return _path(robot, att.body)
            h[kind], h[node] = (GENERIC_FIXED if frame.fixed else GENERIC), -1
            return None

        path1 = participant(reference, "k1", "n1", "R1", True) or []
        if same:
            h["same"] = 1
            h["kF"], h["nF"] = h["k1"], h["n1"]
            pathF: list[tuple[int, int]] = []
            if h["k1"] == BODY and h["k2"] == BODY:  # joints moving both cancel exactly
                shared = set(path1) & set(path2)
                path1 = [j for j in path1 if j not in shared]
                path2 = [j for j in path2 if j not in shared]
        else:
            pathF = participant(self.expressed_in, "kF", "nF", "RF", False) or []
        self._ref_frame = reference if h["k1"] in (GENERIC, GENERIC_FIXED) else None
        self._f_frame = self.expressed_in if (not same and h["kF"] in (GENERIC, GENERIC_FIXED)) else None
        # the variable-length parts in one int array: the three paths, the rows, the COM table
        body: list[int] = []
        for o, n, path in (("o2", "l2", path2), ("o1", "l1", path1), ("oF", "lF", pathF)):
            h[o], h[n] = len(body), len(path)
            for j, t in path:
                body += [j, t]
        h["orow"], h["nrow"] = len(body), len(rows)
        body += [int(r) for r in rows]
        # COM table: (body, path offset, path length) triplets, then the paths
        h["ocom"], h["ncom"] = len(body), len(com_table)
        base = len(body) + 3 * len(com_table)
        flat: list[int] = []
        for b, path in zip(com_table, com_paths):
            body += [b, base + len(flat), len(path)]
            for j, t in path:
                flat += [j, t]
        body += flat
        self._rows = tuple(int(r) for r in rows)
        I = np.array(body, dtype=np.int64)
        for a in (H, I, weights):
            a.flags.writeable = False
        self._H, self._I, self._w = H, I, weights

    def evaluator(self, flavour: str) -> Callable[[Kinematics], tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """A function kin → (x, J) (a plain tuple of fresh arrays) for one flavour:
        ``"position"``, ``"euler"``, ``"pose"``, ``"polar"``, ``"inclination"`` or
        ``"transform"`` (x = [A_12; A_F0 r_12] (4, 3), J = [J_T; J_R] (6, dof), see
        :meth:`transform`); the COM effector has ``"position"`` only. Precomputes
        everything it can."""
        if flavour not in _PUBLIC_FLAVOURS:
            raise ParameterError(f"{self.owner}: unknown flavour {flavour!r}; valid: {', '.join(_PUBLIC_FLAVOURS)}")
        if flavour == "euler" and not self._same:
            flavour = "euler_in"
        if flavour == "pose" and not self._same:
            raise ParameterError(
                f"{self.owner}: the pose flavour is in the reference's axes; build it without expressed_in"
            )
        if flavour == "transform":
            return self._transform_evaluator()
        kernel, body_kernel, m = _FLAVOURS[flavour]
        m = len(self._rows) if m is None else m
        H, I, w, ref, ff = self._H, self._I, self._w, self._ref_frame, self._f_frame
        empty = np.empty
        if self.is_com:
            if flavour != "position":
                raise ParameterError(f"{self.owner}: the centre of mass has no orientation ({flavour!r})")
            if ref is None and ff is None:

                def run_com_body(kin):
                    x = empty(m)
                    J = empty((m, kin.joint_axes.shape[0]))
                    _kb_com_position(
                        kin.joint_axes,
                        kin.joint_anchors,
                        kin.node_rotations,
                        kin.node_positions,
                        H,
                        I,
                        w,
                        kin.body_coms,
                        x,
                        J,
                    )
                    return x, J

                return run_com_body
            com_kernel = _k_com_position

            def run_com(kin):
                P1, G1, PF, GF = _reference_blocks(ref, ff, kin)
                x = empty(m)
                J = empty((m, kin.joint_axes.shape[0]))
                com_kernel(
                    kin.joint_axes,
                    kin.joint_anchors,
                    kin.node_rotations,
                    kin.node_positions,
                    H,
                    I,
                    w,
                    P1,
                    G1,
                    PF,
                    GF,
                    kin.body_coms,
                    x,
                    J,
                )
                return x, J

            return run_com
        if ref is None and ff is None:

            def run(kin):
                x = empty(m)
                J = empty((m, kin.joint_axes.shape[0]))
                body_kernel(kin.joint_axes, kin.joint_anchors, kin.node_rotations, kin.node_positions, H, I, x, J)
                return x, J

            return run

        def run_generic(kin):
            P1, G1, PF, GF = _reference_blocks(ref, ff, kin)
            x = empty(m)
            J = empty((m, kin.joint_axes.shape[0]))
            kernel(
                kin.joint_axes, kin.joint_anchors, kin.node_rotations, kin.node_positions, H, I, P1, G1, PF, GF, x, J
            )
            return x, J

        return run_generic

    @property
    def algebra_inputs(self) -> AlgebraInputs:
        """Its precomputed kernel inputs and Python-evaluated frames (:class:`AlgebraInputs`)."""
        return AlgebraInputs(self._H, self._I, self._w, self._same, self._ref_frame, self._f_frame)

    @property
    def packs(self) -> tuple[NDArray[np.void], NDArray[np.int64]]:
        """The precomputed inputs (H, I) of the compiled kernels (:data:`position_kernel`,
        :data:`transform_kernel`), read-only: the typed header H (a one-element structured
        array of dtype :data:`HEADER`: kinds, nodes, offsets, the point, axes and frame
        offsets) and the int array I of the joint paths and rows. For a descriptor that
        evaluates the algebra inside its own numba kernel, in one call with its own arithmetic.

        Raises:
            ParameterError: the reference or F is a frame evaluated through its methods
                (not a body, the world or a fixed offset of one): use the methods instead.
        """
        if self._ref_frame is not None or self._f_frame is not None or self.is_com:
            raise ParameterError(
                f"{self.owner}: compiled packs need an effector body and a reference and "
                "expressed_in that are bodies or the world (with fixed offsets)"
            )
        return self._H, self._I

    def _transform_evaluator(self):
        if self.is_com:
            raise ParameterError(f"{self.owner}: the centre of mass has no orientation ('transform')")
        H, I, ref, ff = self._H, self._I, self._ref_frame, self._f_frame
        empty = np.empty
        if ref is None and ff is None:

            def run(kin):
                P = empty((4, 3))
                G = empty((6, kin.joint_axes.shape[0]))
                _kb_transform(kin.joint_axes, kin.joint_anchors, kin.node_rotations, kin.node_positions, H, I, P, G)
                return P, G

            return run

        def run_generic(kin):
            P1, G1, PF, GF = _reference_blocks(ref, ff, kin)
            P = empty((4, 3))
            G = empty((6, kin.joint_axes.shape[0]))
            _k_transform(
                kin.joint_axes, kin.joint_anchors, kin.node_rotations, kin.node_positions, H, I, P1, G1, PF, GF, P, G
            )
            return P, G

        return run_generic

    def _check_kinematics(self, kin: object) -> None:
        # the compiled kernels index the arrays of kin by this robot's nodes: another
        # robot's (or not a Kinematics at all) would read out of bounds or fail deep inside
        from actionframes.model.kinematics import Kinematics

        if not isinstance(kin, Kinematics):
            raise ParameterError(f"{self.owner}: expected a Kinematics (robot.kinematics(q)), got {type(kin).__name__}")
        if kin.robot is not self.robot:
            raise ParameterError(
                f"{self.owner}: the Kinematics is of robot {kin.robot.name!r}, not of the robot "
                f"{self.robot.name!r} this was made for"
            )

    def _evaluate(self, flavour: str, kin: Kinematics) -> Evaluation:
        self._check_kinematics(kin)
        return Evaluation(*self.evaluator(flavour)(kin))

    def position(self, kin: Kinematics) -> Evaluation:
        """The selected rows of x = A_F0 (r_2 − r_1) [m] and J = A_F0 (J_T2 − J_T1 + r̃_12 J_RF)."""
        return self._evaluate("position", kin)

    def euler(self, kin: Kinematics) -> Evaluation:
        """Euler angles (a, b, c) [rad] of the relative rotation in F's axes,
        M = A_F1 A_12 A_1F = Rx(a)·Ry(b)·Rz(c), and its angular Jacobian (3, dof).

        For F = the reference (the default) M = A_12 and J = A_10 (J_R2 − J_R1) (eq. 3);
        otherwise J = A_F0 (J_R2 − J_R1 + (I − N)(J_R1 − J_RF)) with N = R_2 R_1ᵀ, so that
        log(M(q + Δq) M(q)ᵀ) ≈ J Δq in every case."""
        return self._evaluate("euler", kin)

    def transform(self, kin: Kinematics) -> RelativeTransform:
        """The relative rotation A_12, the position A_F0 r_12 [m] and their Jacobians
        JT = A_F0 (J_T2 − J_T1 + r̃_12 J_RF), JR = A_F0 (J_R2 − J_R1), each (3, dof),
        from one compiled call. With reference and F the world: the effector's world
        pose and Jacobians."""
        self._check_kinematics(kin)
        P, G = self._transform_evaluator()(kin)
        return RelativeTransform(P[:3], P[3], G[:3], G[3:])

    def rotation(self, kin: Kinematics) -> Rotation:
        """The relative rotation A_12 = R_1ᵀ R_2, (3, 3), and the relative angular
        velocity's Jacobian A_F0 (J_R2 − J_R1), (3, dof)."""
        self._check_kinematics(kin)
        P, G = self._transform_evaluator()(kin)
        return Rotation(P[:3], G[3:])

    def pose(self, kin: Kinematics) -> Evaluation:
        """Position in the reference frame and Euler angles: x (6,), J (6, dof)."""
        return self._evaluate("pose", kin)

    def polar(self, kin: Kinematics) -> Evaluation:
        """In the reference's axes (F does not enter: a direction has no origin; for
        another frame's axes make the object with that frame as reference).
        Polar angles (θ, φ) of the effector axis in the reference frame; J rows:
        (b_1, b_2)ᵀ A_10 (J_R2 − J_R1) with the basis of :func:`polar_basis`."""
        return self._evaluate("polar", kin)

    def inclination(self, kin: Kinematics) -> Evaluation:
        """An angle, the same in every frame's axes (F does not enter).

        Angle between the effector axis and the reference axis [rad], (1,); J (1, dof)."""
        return self._evaluate("inclination", kin)

    def __repr__(self) -> str:
        return f"RelativeKinematics(reference={self.reference!r}, expressed_in={self.expressed_in!r})"


_PUBLIC_FLAVOURS = ("position", "euler", "pose", "polar", "inclination", "transform")


def _rows(rows: object, owner: str) -> tuple[int, ...]:
    """The position components to keep: distinct integers 0, 1, 2 (x, y, z)."""
    items: list[object] = list(rows) if isinstance(rows, (tuple, list)) else []
    valid = bool(items) and all(
        isinstance(r, (int, np.integer)) and not isinstance(r, (bool, np.bool_)) and r in (0, 1, 2) for r in items
    )
    if not valid or len({int(r) for r in items}) != len(items):  # type: ignore[call-overload]
        raise ParameterError(f"{owner}: rows must be distinct components 0, 1, 2 (x, y, z), as a tuple, got {rows!r}")
    return tuple(int(r) for r in items)  # type: ignore[call-overload]


def kernel_arrays(kin: Kinematics) -> tuple[NDArray[np.float64], ...]:
    """The Kinematics arrays the compiled kernels read: joint axes (dof, 3), joint anchors
    (dof, 3) [m], and the rotation (nodes, 3, 3) and position (nodes, 3) [m] of every tree
    node, all read-only, in the order the kernels take them."""
    return kin.joint_axes, kin.joint_anchors, kin.node_rotations, kin.node_positions


def tree_arrays(robot: Robot) -> tuple[NDArray[np.int64], ...]:
    """The robot's tree as the compiled kernels read it: every node's parent node (−1 at
    the root), joint type and dof index, and every body's node, read-only int arrays in the
    order :data:`points_jacobians_kernel` takes them. They are made again when objects are
    added: take them per evaluation."""
    return robot.tree.parent, robot.tree.joint_type, robot.tree.node_dof, robot.tree.body_node


#: numba kernel ``(parent, jtype, dof, axes, anchors, nodes, points, out)``: the
#: translational Jacobians out (k, 3, dof), zero on entry, of the world points (k, 3) [m]
#: fixed to the tree nodes ``nodes`` (k,) (a body's node: ``tree_arrays(robot)[3][body]``),
#: with the arrays of :func:`tree_arrays` and :func:`kernel_arrays`: what
#: :meth:`Kinematics.points_jacobians` gives, without its checks of the arguments.
points_jacobians_kernel = _K.points_jacobians

#: numba kernel ``(axes, anchors, R, p, H, I, x, J)``: the selected rows of the position
#: (eq. 1–2) into x (m,) and J (m, dof), with (H, I) = :attr:`RelativeKinematics.packs`
#: and the arrays of :func:`kernel_arrays`. Callable from Python and from numba code.
position_kernel = _kb_position
#: numba kernel ``(axes, anchors, R, p, H, I, P, G)``: P (4, 3) = [A_12; A_F0 r_12],
#: G (6, dof) = [J_T; J_R] as :meth:`RelativeKinematics.transform`.
transform_kernel = _kb_transform

__all__ = [
    "RelativeKinematics",
    "AlgebraInputs",
    "Evaluation",
    "Rotation",
    "RelativeTransform",
    "Attachment",
    "frame_blocks",
    "same_rotation",
    "kernel_arrays",
    "tree_arrays",
    "points_jacobians_kernel",
    "HEADER",
    "position_kernel",
    "transform_kernel",
]
