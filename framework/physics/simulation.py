"""The robot and its scene in PyBullet (DIRECT mode), driven by joint targets.

The same URDF is loaded with the settings under which the humanoid stands (docs/design.md §7):
gravity −9.81 m/s², ``numSolverIterations`` 50, position control with velocity gain 1.0
and a position gain scaled to the time step (:class:`Gains`), motor forces up to the URDF
effort limits, friction 1.0 on the
floor and the soles, inertias from the file. PyBullet's default joint motors are switched
off before control starts, so an uncommanded robot falls.

State goes in and out as our joint vector q (docs/design.md §4): a floating base is the root
*link frame* (not PyBullet's base COM frame) as ``base_x, base_y, base_z`` [m] and the
intrinsic x-y'-z'' angles ``base_rx, base_ry, base_rz`` [rad].

Environment objects of the robot's tree (``Robot.add_object``) become PyBullet bodies built
from their collision shapes:

* fixed in the world: static bodies;
* free (six virtual dofs, not controlled): static bodies moved kinematically to the pose in
  the commanded q at every :meth:`Simulation.command` (``resetBasePositionAndOrientation``);
* held (parent is a robot body): dynamic bodies attached to that link by a fixed constraint,
  not colliding with the link that holds them.

The URDF PyBullet loads is a copy (:mod:`.urdf_copy`) naming every mesh by its absolute
path (converted where PyBullet would read it differently), with a negligible mass for links
without one (PyBullet would give them 1 kg) and, for links whose inertia PyBullet would set
to zero, the inertia of their collision geometry (:attr:`Simulation.inertia_repairs`).
What PyBullet prints while loading it is kept in :attr:`Simulation.pybullet_messages`.

Self-collision is on, except for the pairs of :mod:`.self_collision` (``setCollisionFilterPair``,
:attr:`Simulation.exclusions` with the reasons): adjacent links (across the shapeless links
of multi-axis joints), links fixed to the same body, the robot's ``collision_exclusions``
(an SRDF's), and pairs that overlap at the first :meth:`Simulation.reset` pose. Pairs asked
for explicitly (:meth:`Simulation.keep_colliding`) collide all the same.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pybullet_data
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError, UnknownNameError
from actionframes.model.geometry import Box, Capsule, Cylinder, Mesh, Sphere
from actionframes.physics._pybullet import captured_output, pb
from actionframes.physics.inertia import InertiaRepair
from actionframes.physics.joint_damping import DampingCap, damping_caps
from actionframes.physics.motors import motor_forces
from actionframes.physics.self_collision import (
    DEFAULT,
    RANGE_DEPTH,
    RANGE_SAMPLES,
    RangeOverlap,
    listed_exclusions,
    pair,
    sibling_pairs,
    structural_exclusions,
)
from actionframes.physics.urdf_copy import PyBulletURDF
from actionframes.spatial import matrix_to_quaternion, matrix_to_xyz_euler, quaternion_to_matrix, xyz_euler_to_matrix

if TYPE_CHECKING:
    from actionframes.model.robot import Robot

#: Name of the ground plane in contacts and allowed pairs.
FLOOR = "floor"

#: The most links PyBullet reports the state of in one body (its shared-memory message size).
MAX_LINKS = 128

#: Default position stiffness [1/s]: PyBullet's position gain divided by the time step.
STIFFNESS = 24.0


@dataclass(frozen=True)
class Gains:
    """PyBullet position-control gains (``positionGains``, ``velocityGains``).

    PyBullet applies the position gain once per physics step, so a fixed gain is stiffer
    at a finer step. Measured on the humanoid: 0.05–0.3 hold a quiet stand at 240 Hz and
    1 kHz, but in a slow lateral weight shift at 1 kHz any gain above ≈ 0.04 makes the
    stiff closed chain of the two legs rock from one sole edge to the other. The default
    is therefore a stiffness of :data:`STIFFNESS` per second: 0.024 at 1 kHz, 0.1 at 240 Hz
    (:meth:`for_time_step`). With the velocity feed-forward of the commanded q̇, tracking
    errors stay below 0.01 rad in the tests.

    The gain needs no scaling with the robot's mass: PyBullet's position control is a
    velocity constraint solved for whatever force it takes up to the motor's limit
    (:mod:`.motors`). Measured standing 3 s at 1 kHz: the 33 kg Unitree G1 stands at every
    stiffness from 3 to 96/s (joint error 15 to 0.5 mrad), Talos (93 kg) from 12 to 48/s at
    240 Hz; the steady joint error grows as time_step / stiffness.

    Attributes:
        position: ``positionGains`` (dimensionless, per step), > 0.
        velocity: ``velocityGains`` (dimensionless), ≥ 0.
    """

    position: float = 0.1
    velocity: float = 1.0

    @classmethod
    def for_time_step(cls, time_step: float, stiffness: float = STIFFNESS, velocity: float = 1.0) -> Gains:
        """Gains with ``position = stiffness · time_step`` (capped at 1)."""
        return cls(min(1.0, float(stiffness) * float(time_step)), float(velocity))


@dataclass(frozen=True)
class Contact:
    """One contact point (PyBullet's ``getContactPoints``), named by our body names.

    Attributes:
        body_a, body_b: body names (robot links, object names, or ``"floor"``).
        position_a, position_b: the contact points on A and B, world [m], 3 floats.
        normal: contact normal on B pointing towards A, 3 floats.
        distance: signed distance [m]; negative is penetration.
        normal_force: [N].
    """

    body_a: str
    body_b: str
    position_a: tuple[float, float, float]
    position_b: tuple[float, float, float]
    normal: tuple[float, float, float]
    distance: float
    normal_force: float

    @property
    def depth(self) -> float:
        """Penetration depth [m] (≥ 0 when the bodies overlap)."""
        return -self.distance


@dataclass(frozen=True)
class SimState:
    """The simulated state as our vectors.

    Attributes:
        t: simulated time [s].
        q: joint vector (dof,) [rad or m]; free objects' dofs are their commanded values.
        qd: joint velocities (dof,) [rad/s or m/s].
    """

    t: float
    q: NDArray[np.float64]
    qd: NDArray[np.float64]


def _euler_rate_matrix(angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """E with ω = E·(ȧ, ḃ, ċ) for intrinsic x-y'-z'' angles (world axes), (3, 3)."""
    a, b, _ = angles
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    return np.array([[1.0, 0.0, sb], [0.0, ca, -sa * cb], [0.0, sa, ca * cb]])


def _euler_rates(angles: NDArray[np.float64], omega: Sequence[float]) -> list[float]:
    """(ȧ, ḃ, ċ) from the angular velocity ω (world axes): the inverse of the matrix above."""
    a, b, _ = angles
    ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
    wx, wy, wz = omega
    bd = ca * wy + sa * wz
    cd = (-sa * wy + ca * wz) / cb
    return [wx - sb * cd, bd, cd]


def _messages(lines: Sequence[str]) -> tuple[str, ...]:
    """PyBullet's printed lines as messages: a ``b3Warning[file,line]:`` location line joined
    with the text after it (the location dropped), repeats left out."""
    out: list[str] = []
    pending = ""
    for line in lines:
        if line.startswith("b3") and line.endswith("]:"):
            pending = line.split("[", 1)[0] + ": "
            continue
        text = pending + line
        pending = ""
        if text not in out:
            out.append(text)
    return tuple(out)


def _mimic_joints(text: str) -> set[str]:
    """The joints of a URDF text that mimic another, and those they mimic."""
    import xml.etree.ElementTree as ET

    out: set[str] = set()
    for joint in ET.fromstring(text).iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None:
            out.update((joint.get("name", ""), mimic.get("joint", "")))
    return out


def _cross(u: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


def _shape_args(shape) -> dict:
    if isinstance(shape, Box):
        return {"shapeType": pb.GEOM_BOX, "halfExtents": [0.5 * float(s) for s in shape.size]}
    if isinstance(shape, Sphere):
        return {"shapeType": pb.GEOM_SPHERE, "radius": float(shape.radius)}
    if isinstance(shape, Cylinder):
        return {"shapeType": pb.GEOM_CYLINDER, "radius": float(shape.radius), "height": float(shape.length)}
    if isinstance(shape, Capsule):
        return {"shapeType": pb.GEOM_CAPSULE, "radius": float(shape.radius), "height": float(shape.length)}
    if isinstance(shape, Mesh):
        return {"shapeType": pb.GEOM_MESH, "fileName": shape.filename, "meshScale": list(map(float, shape.scale))}
    raise ParameterError(f"unsupported collision shape {shape!r}")


class Simulation:
    """A robot (and the objects of its tree) in a PyBullet DIRECT client.

    Args:
        robot: the kinematic tree; ``robot.urdf_path`` is loaded.
        time_step: physics step [s] (1/240 and 1/1000 are tested).
        solver_iterations: PyBullet ``numSolverIterations`` (≥ 50 keeps the humanoid standing).
        solver_residual: PyBullet ``solverResidualThreshold``: the solver stops iterating once
            its residual is below this. PyBullet's default 1e-7 costs ≈ 0.46 ms a step for the
            standing humanoid, 1e-4 ≈ 0.28 ms with the same verdicts in the tests.
        gains: position-control gains (:class:`Gains`, or a (position, velocity) pair);
            default :meth:`Gains.for_time_step`.
        gravity: vertical acceleration [m/s²].
        friction: lateral friction of the floor and of every robot link.
        floor: load a ground plane at z = 0 (named ``"floor"``).
        self_collision: let the robot's links collide with each other.
        max_forces: motor force limits per actuated joint [N·m or N] (default: the URDF
            effort limits, derived from the robot's weight where it gives none:
            :mod:`.motors`), a scalar or (n_actuated,) in the order of :attr:`actuated`.
        object_colors: RGBA of the objects' visuals.
        inertia: ``"repair"`` (default): links whose inertia PyBullet would set to zero, or
            that have none for their mass, get the inertia of their collision geometry
            (their mass and COM kept), listed in :attr:`inertia_repairs`; ``"strict"``:
            such links are refused (a :class:`~actionframes.errors.URDFError` naming them).
        visuals: load the robot's visual shapes (needed for pictures only; without them a
            large robot loads many times faster).

    Attributes:
        inertia_repairs: the links simulated with the inertia of their geometry.
        damping_caps: the joints simulated with less damping than the URDF gives, because
            PyBullet's explicit step would blow up with it (:mod:`.joint_damping`).
        range_overlaps: after the first :meth:`reset` (with self-collision), the links hanging
            from the same body whose shapes overlap within their two joints' ranges.
        pybullet_messages: what PyBullet printed while loading the robot (its warnings),
            one line each, in order, without repeats.

    The client is released by :meth:`close` (or use the simulation as a context manager).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        time_step: float = 1.0 / 1000.0,
        solver_iterations: int = 50,
        solver_residual: float = 1e-4,
        gains: Gains | Sequence[float] | None = None,
        gravity: float = -9.81,
        friction: float = 1.0,
        floor: bool = True,
        self_collision: bool = True,
        max_forces: ArrayLike | None = None,
        object_colors: Sequence[float] = (0.9, 0.6, 0.1, 1.0),
        inertia: str = "repair",
        visuals: bool = True,
    ):
        if robot.urdf_path is None:
            raise ParameterError(f"robot {robot.name!r} has no urdf_path: the simulation loads the URDF file")
        if not (math.isfinite(time_step) and 0.0 < time_step <= 0.05):
            raise ParameterError(f"time_step must be in (0, 0.05] s, got {time_step!r}")
        if int(solver_iterations) < 1:
            raise ParameterError(f"solver_iterations must be ≥ 1, got {solver_iterations!r}")
        if gains is None:
            gains = Gains.for_time_step(time_step)
        elif not isinstance(gains, Gains):
            gains = Gains(*map(float, gains))
        if not (gains.position > 0 and gains.velocity >= 0):
            raise ParameterError(f"gains must be position > 0 and velocity ≥ 0, got {gains}")
        self.robot = robot
        self.time_step = float(time_step)
        self.solver_iterations = int(solver_iterations)
        self.solver_residual = float(solver_residual)
        if not (self.solver_residual > 0 and math.isfinite(self.solver_residual)):
            raise ParameterError(f"solver_residual must be a finite number > 0, got {solver_residual!r}")
        self.gains = gains
        self.friction = float(friction)
        self.t = 0.0
        self.steps = 0
        self.motors_enabled = True
        self._cache: dict = {}
        self._inertial_frames: dict[tuple[int, int], tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
        self.inertia_mode = inertia
        self.visuals = bool(visuals)
        self.inertia_repairs: tuple[InertiaRepair, ...] = ()
        self.damping_caps: tuple[DampingCap, ...] = ()
        self.range_overlaps: tuple[RangeOverlap, ...] = ()
        self.pybullet_messages: tuple[str, ...] = ()
        self.client = pb.connect(pb.DIRECT)
        try:
            self._setup(gravity, floor, self_collision, max_forces, object_colors)
        except BaseException:
            self.close()
            raise

    # -- set-up --------------------------------------------------------------------------
    def _setup(self, gravity, floor, self_collision, max_forces, object_colors) -> None:
        c = self.client
        robot = self.robot
        pb.setGravity(0.0, 0.0, float(gravity), physicsClientId=c)
        pb.setTimeStep(self.time_step, physicsClientId=c)
        pb.setPhysicsEngineParameter(
            numSolverIterations=self.solver_iterations,
            deterministicOverlappingPairs=1,
            solverResidualThreshold=self.solver_residual,
            physicsClientId=c,
        )
        self.floor_id = -1
        if floor:
            self.floor_id = pb.loadURDF(f"{pybullet_data.getDataPath()}/plane.urdf", physicsClientId=c)
            pb.changeDynamics(self.floor_id, -1, lateralFriction=self.friction, physicsClientId=c)
        flags = pb.URDF_USE_INERTIA_FROM_FILE | (pb.URDF_USE_SELF_COLLISION if self_collision else 0)
        self.floating = bool(robot.floating_base)
        with PyBulletURDF(robot, self.inertia_mode, self.visuals) as urdf, captured_output() as printed:
            self.light_links = urdf.light_links
            self._mimic = _mimic_joints(urdf.text)
            self.inertia_repairs = tuple(urdf.inertia_repairs)
            self.uid = pb.loadURDF(str(urdf.path), useFixedBase=not self.floating, flags=flags, physicsClientId=c)
        self.pybullet_messages = _messages(printed)
        n = pb.getNumJoints(self.uid, physicsClientId=c)
        try:
            pb.getBasePositionAndOrientation(self.uid, physicsClientId=c)
        except pb.error:  # its state no longer fits PyBullet's messages: every query would fail
            raise ParameterError(
                f"{robot.urdf_path}: PyBullet loads the robot's {n + 1} links but returns no state "
                f"for a body of more than {MAX_LINKS} links; simulate a reduced model "
                "(fewer links, e.g. without the hands' fixed frames)"
            ) from None
        infos = [pb.getJointInfo(self.uid, j, physicsClientId=c) for j in range(n)]
        root = pb.getBodyInfo(self.uid, physicsClientId=c)[0].decode()
        #: body name → (PyBullet body id, link index) for every robot link and object.
        self.links: dict[str, tuple[int, int]] = {root: (self.uid, -1)}
        self._link_parent = {-1: -2}
        for info in infos:
            self.links[info[12].decode()] = (self.uid, info[0])
            self._link_parent[info[0]] = info[16]
        robot_bodies = [b for b in robot.bodies if not b.is_object]
        missing = [b.name for b in robot_bodies if b.name not in self.links]
        if missing:
            raise ParameterError(f"the URDF {robot.urdf_path} lacks the robot's bodies {missing[:5]}")
        self.root = root
        self._root_body = robot.body_index(root)
        movable = [info for info in infos if info[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)]
        #: PyBullet joint indices of the actuated joints, and their indices in q.
        self.actuated = [info[0] for info in movable]
        self.q_index = np.array([robot.joint_index(info[1].decode()) for info in movable], dtype=np.int64)
        effort = motor_forces(robot, self.q_index)
        if max_forces is not None:
            effort = np.broadcast_to(np.asarray(max_forces, dtype=float), effort.shape).copy()
        self.max_forces = effort
        self._forces_list = effort.tolist()
        self._cap_damping(infos)
        self._kp = [self.gains.position] * len(self.actuated)
        self._kd = [self.gains.velocity] * len(self.actuated)
        self.base_dofs = (
            np.array([robot.joint_index(f"base_{s}") for s in ("x", "y", "z", "rx", "ry", "rz")], dtype=np.int64)
            if self.floating
            else np.zeros(0, dtype=np.int64)
        )
        dyn = pb.getDynamicsInfo(self.uid, -1, physicsClientId=c)
        self._base_local = (np.array(dyn[3]), quaternion_to_matrix(dyn[4]))
        # link masses and local inertial offsets (index 0 = base, k+1 = link k)
        self._masses = np.array([pb.getDynamicsInfo(self.uid, j, physicsClientId=c)[0] for j in range(-1, n)])
        for name in self.light_links:  # their negligible mass is PyBullet's, not the robot's
            self._masses[self.links[name][1] + 1] = 0.0
        self._n_links = n
        for j in range(-1, n):
            pb.changeDynamics(self.uid, j, lateralFriction=self.friction, physicsClientId=c)
        #: sorted link-name pair → why the simulation does not collide it (:mod:`.self_collision`).
        self.exclusions: dict[tuple[str, str], str] = {}
        #: pairs asked to collide although they would be excluded → the reason they would be.
        self.kept_pairs: dict[tuple[str, str], str] = {}
        self._asked: set[tuple[str, str]] = set()
        self._start_checked = not self_collision
        if self_collision:
            self._exclude_structural_pairs(infos)
        # disable PyBullet's default velocity motors before anything else
        pb.setJointMotorControlArray(
            self.uid, self.actuated, pb.VELOCITY_CONTROL, forces=[0.0] * len(self.actuated), physicsClientId=c
        )
        self._name_of = {v: k for k, v in self.links.items()}
        if self.floor_id >= 0:
            self._name_of[(self.floor_id, -1)] = FLOOR
        self._objects: list[tuple[int, int, list[int]]] = []  # (uid, body index, its six dofs or [])
        self.held: dict[str, str] = {}  # object name → holding link name
        self._build_objects(object_colors)
        self._free_dofs = np.array([d for _, _, dofs in self._objects for d in dofs], dtype=np.int64)
        self._q_cmd = robot.q_home.copy()
        self._qd_cmd = np.zeros(robot.dof)

    def _cap_damping(self, infos) -> None:
        """Lower the URDF damping that PyBullet's explicit step cannot integrate (:mod:`.joint_damping`)."""
        c = self.client
        movable = [info for info in infos if info[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)]
        damping = [float(info[6]) for info in movable]
        if not any(d > 0.0 for d in damping):
            return
        home = [float(v) for v in self.robot.q_home[self.q_index]]
        M = pb.calculateMassMatrix(self.uid, home, physicsClientId=c)
        self.damping_caps = tuple(damping_caps([info[1].decode() for info in movable], damping, M, self.time_step))
        index = {info[1].decode(): info[0] for info in movable}
        for cap in self.damping_caps:
            pb.changeDynamics(self.uid, index[cap.joint], jointDamping=cap.capped, physicsClientId=c)

    def _exclude(self, pairs: dict[tuple[str, str], str]) -> None:
        for (a, b), reason in pairs.items():
            if (a, b) in self.exclusions or (a, b) in self.kept_pairs:
                continue
            if (a, b) in self._asked:
                self.kept_pairs[(a, b)] = reason
                continue
            pb.setCollisionFilterPair(
                self.uid, self.uid, self.links[a][1], self.links[b][1], 0, physicsClientId=self.client
            )
            self.exclusions[(a, b)] = reason

    def _exclude_structural_pairs(self, infos) -> None:
        c = self.client
        shaped = {j for j in range(-1, self._n_links) if pb.getCollisionShapeData(self.uid, j, physicsClientId=c)}
        names = {v[1]: k for k, v in self.links.items()}
        fixed = {info[0]: info[2] == pb.JOINT_FIXED for info in infos}
        self._shaped = shaped
        self._fixed = fixed
        self._joint_infos = {info[0]: info for info in infos}
        self._exclude(structural_exclusions(self._link_parent, fixed, shaped, names))
        listed = getattr(self.robot, "collision_exclusions", None) or {}
        self._exclude(listed_exclusions(listed, [names[j] for j in shaped]))

    def _exclude_overlapping_pairs(self) -> None:
        """Exclude the pairs of links that overlap at the first reset pose (MoveIt's "Default")."""
        c = self.client
        names = {v[1]: k for k, v in self.links.items() if v[0] == self.uid}
        shaped = sorted(self._shaped)
        overlapping = {}
        for i, a in enumerate(shaped):
            for b in shaped[i + 1 :]:
                key = pair(names[a], names[b])
                if key in self.exclusions:
                    continue
                points = pb.getClosestPoints(self.uid, self.uid, 0.0, a, b, physicsClientId=c)
                if any(p[8] < 0.0 for p in points):
                    overlapping[key] = DEFAULT
        self._exclude(overlapping)

    def _scan_ranges(self) -> None:
        """Find the sibling links (:func:`.self_collision.sibling_pairs`) whose shapes overlap
        within their two joints' ranges, the others at the pose just set (:attr:`range_overlaps`)."""
        c, uid = self.client, self.uid
        names = {v[1]: k for k, v in self.links.items() if v[0] == uid}
        found: dict[tuple[str, str], RangeOverlap] = {}
        for a, b, ja, jb in sibling_pairs(self._link_parent, self._fixed, self._shaped, self.exclusions, names):
            if {self._joint_infos[j][1].decode() for j in (ja, jb)} & self._mimic:
                continue  # a linkage (a gripper's): its joints move together, not across their ranges
            start = {j: pb.getJointState(uid, j, physicsClientId=c)[0] for j in (ja, jb)}
            values = {j: self._range(j) for j in (ja, jb)}
            deepest = (0.0, 0.0, 0.0)
            for va in values[ja]:
                pb.resetJointState(uid, ja, va, 0.0, physicsClientId=c)
                for vb in values[jb]:
                    pb.resetJointState(uid, jb, vb, 0.0, physicsClientId=c)
                    points = pb.getClosestPoints(uid, uid, 0.0, a, b, physicsClientId=c)
                    depth = max((-p[8] for p in points), default=0.0)
                    if depth > deepest[0]:
                        deepest = (depth, va, vb)
            for j, v in start.items():
                pb.resetJointState(uid, j, v, 0.0, physicsClientId=c)
            key = pair(names[a], names[b])
            if deepest[0] > RANGE_DEPTH and (key not in found or deepest[0] > found[key].depth):
                at = ((self._joint_infos[ja][1].decode(), deepest[1]), (self._joint_infos[jb][1].decode(), deepest[2]))
                found[key] = RangeOverlap(key, float(deepest[0]), at)
        self.range_overlaps = tuple(found[k] for k in sorted(found))

    def _range(self, joint: int) -> list[float]:
        lo, hi = float(self._joint_infos[joint][8]), float(self._joint_infos[joint][9])
        if not (lo <= hi and math.isfinite(lo) and math.isfinite(hi)):  # continuous
            lo, hi = -math.pi, math.pi
        return [float(v) for v in np.linspace(lo, hi, RANGE_SAMPLES)]

    def keep_colliding(self, pairs: Iterable[Sequence[str]]) -> dict[tuple[str, str], str]:
        """Let pairs of robot links collide even where they would be excluded (a scenario
        asks for them explicitly); returns those that were excluded, with the reason.

        PyBullet never collides a link with its parent: such a pair stays excluded, and
        is returned with the reason ``"Adjacent (PyBullet: parent and child, still excluded)"``.
        """
        kept = {}
        for a, b in pairs:
            key = pair(str(a), str(b))
            self._asked.add(key)
            reason = self.exclusions.pop(key, None)
            if reason is None:
                continue
            la, lb = self.links[key[0]][1], self.links[key[1]][1]
            if self._link_parent.get(la) == lb or self._link_parent.get(lb) == la:
                reason = f"{reason} (PyBullet: parent and child, still excluded)"
                self.exclusions[key] = reason
            else:
                pb.setCollisionFilterPair(self.uid, self.uid, la, lb, 1, physicsClientId=self.client)
            self.kept_pairs[key] = reason
            kept[key] = reason
        return kept

    @property
    def excluded_pairs(self) -> list[tuple[str, str]]:
        """The sorted pairs of robot links that do not collide (see :attr:`exclusions`)."""
        return sorted(self.exclusions)

    def _build_objects(self, colors) -> None:
        robot, c = self.robot, self.client
        q_home = robot.q_home
        kin = robot.kinematics(q_home)
        for body in robot.bodies:
            if not body.is_object:
                continue
            cols = [_shape_args(col.shape) for col in body.collisions]
            poses = [(col.p.tolist(), matrix_to_quaternion(col.R).tolist()) for col in body.collisions]
            if cols:
                shape = pb.createCollisionShapeArray(
                    [a["shapeType"] for a in cols],
                    radii=[a.get("radius", 0.0) for a in cols],
                    halfExtents=[a.get("halfExtents", [0.0] * 3) for a in cols],
                    lengths=[a.get("height", 0.0) for a in cols],
                    fileNames=[a.get("fileName", "") for a in cols],
                    meshScales=[a.get("meshScale", [1.0] * 3) for a in cols],
                    collisionFramePositions=[p for p, _ in poses],
                    collisionFrameOrientations=[o for _, o in poses],
                    physicsClientId=c,
                )
                visual = pb.createVisualShapeArray(
                    [a["shapeType"] for a in cols],
                    radii=[a.get("radius", 0.0) for a in cols],
                    halfExtents=[a.get("halfExtents", [0.0] * 3) for a in cols],
                    lengths=[a.get("height", 0.0) for a in cols],
                    fileNames=[a.get("fileName", "") for a in cols],
                    meshScales=[a.get("meshScale", [1.0] * 3) for a in cols],
                    rgbaColors=[list(colors)] * len(cols),
                    visualFramePositions=[p for p, _ in poses],
                    visualFrameOrientations=[o for _, o in poses],
                    physicsClientId=c,
                )
            else:
                shape, visual = -1, -1
            holder = self._holder(body)
            R, p = kin.rotation(body.index), kin.position(body.index)
            mass = 0.0
            if holder is not None:
                mass = body.mass if body.mass > 0 else 0.05
            uid = pb.createMultiBody(
                mass, shape, visual, p.tolist(), matrix_to_quaternion(R).tolist(), physicsClientId=c
            )
            pb.changeDynamics(uid, -1, lateralFriction=self.friction, physicsClientId=c)
            self.links[body.name] = (uid, -1)
            self._name_of[(uid, -1)] = body.name
            dofs = [j.index for j in robot.joints if j.body == body.index and j.virtual]
            if holder is not None:
                hb = robot.bodies[holder]
                huid, hlink = self.links[hb.name]
                # the object's pose in the holder link's COM frame (constraint frames are COM frames)
                if hlink == -1:
                    loc, Rloc = self._base_local
                else:
                    dyn = pb.getDynamicsInfo(huid, hlink, physicsClientId=c)
                    loc, Rloc = np.array(dyn[3]), quaternion_to_matrix(dyn[4])
                Rh, ph = kin.rotation(holder), kin.position(holder)
                R_rel, p_rel = Rh.T @ R, Rh.T @ (p - ph)
                p_com = Rloc.T @ (p_rel - loc)
                R_com = Rloc.T @ R_rel
                pb.createConstraint(
                    huid,
                    hlink,
                    uid,
                    -1,
                    pb.JOINT_FIXED,
                    [0.0, 0.0, 0.0],
                    p_com.tolist(),
                    [0.0, 0.0, 0.0],
                    matrix_to_quaternion(R_com).tolist(),
                    physicsClientId=c,
                )
                for link in self._holding_links(hlink):
                    pb.setCollisionFilterPair(uid, huid, -1, link, 0, physicsClientId=c)
                self.held[body.name] = hb.name
            self._objects.append((uid, body.index, dofs))

    def _holder(self, body) -> int | None:
        """The nearest robot body above an object, None if it hangs from the world."""
        b = body.parent
        while b >= 0:
            if not self.robot.bodies[b].is_object:
                return b
            b = self.robot.bodies[b].parent
        return None

    def _holding_links(self, link: int) -> list[int]:
        """The link and its ancestors up to the first one with collision shapes."""
        out = [link]
        while link != -1 and not pb.getCollisionShapeData(self.uid, link, physicsClientId=self.client):
            link = self._link_parent[link]
            out.append(link)
        return out

    # -- life cycle ------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the PyBullet client (idempotent)."""
        if getattr(self, "client", None) is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        return (
            f"Simulation({self.robot.name!r}, time_step={self.time_step:g}, "
            f"solver_iterations={self.solver_iterations}, gains={self.gains}, t={self.t:.4f})"
        )

    # -- state -----------------------------------------------------------------------------
    def reset(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Put the robot (and the objects) at q with velocities qd (default zero); t = 0.

        The commanded targets become q (motors hold the pose until the next command).
        """
        robot, c = self.robot, self.client
        q_ = robot.check_q(q)
        qd_ = np.zeros(robot.dof) if qd is None else robot.check_q(qd, "qd")
        for j, i in zip(self.actuated, self.q_index):
            pb.resetJointState(self.uid, j, float(q_[i]), float(qd_[i]), physicsClientId=c)
        if self.floating:
            b = self.base_dofs
            pos, ang = q_[b[:3]], q_[b[3:]]
            R = xyz_euler_to_matrix(ang)
            loc, Rloc = self._base_local
            com = pos + R @ loc
            pb.resetBasePositionAndOrientation(
                self.uid, com.tolist(), matrix_to_quaternion(R @ Rloc).tolist(), physicsClientId=c
            )
            omega = _euler_rate_matrix(ang) @ qd_[b[3:]]
            v_com = qd_[b[:3]] + _cross(omega, R @ loc)
            pb.resetBaseVelocity(self.uid, v_com.tolist(), omega.tolist(), physicsClientId=c)
        else:
            kin = robot.kinematics(q_)
            R, p = kin.rotation(self._root_body), kin.position(self._root_body)
            loc, Rloc = self._base_local
            pb.resetBasePositionAndOrientation(
                self.uid, (p + R @ loc).tolist(), matrix_to_quaternion(R @ Rloc).tolist(), physicsClientId=c
            )
        self._q_cmd = q_.copy()
        self._qd_cmd = np.zeros(robot.dof)
        self._cache.clear()
        self._place_objects(q_, held_too=True)
        self.t = 0.0
        self.steps = 0
        self._cache.clear()
        if not self._start_checked:
            self._start_checked = True
            self._exclude_overlapping_pairs()
            self._scan_ranges()
        if self.motors_enabled:
            self._send(q, None)

    def _place_objects(self, q: NDArray[np.float64], held_too: bool = False) -> None:
        """Move the free objects (and on a reset every object) to their pose at q."""
        movers = [(uid, b) for uid, b, dofs in self._objects if dofs or held_too]
        if not movers:
            return
        kin = self.robot.kinematics(q)
        for uid, b in movers:
            R, p = kin.rotation(b), kin.position(b)
            pb.resetBasePositionAndOrientation(
                uid, p.tolist(), matrix_to_quaternion(R).tolist(), physicsClientId=self.client
            )
            pb.resetBaseVelocity(uid, [0.0] * 3, [0.0] * 3, physicsClientId=self.client)

    def state(self) -> SimState:
        """The simulated q and q̇ (free objects' dofs: their commanded values)."""
        c = self.client
        key = ("state", self.steps)
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        q = self._q_cmd.copy()
        qd = self._qd_cmd.copy()
        states = pb.getJointStates(self.uid, self.actuated, physicsClientId=c)
        q[self.q_index] = [s[0] for s in states]
        qd[self.q_index] = [s[1] for s in states]
        if self.floating:
            R, p = self.link_pose(self.root)
            ang = matrix_to_xyz_euler(R)
            v_com, omega = pb.getBaseVelocity(self.uid, physicsClientId=c)
            loc, _ = self._base_local
            b = self.base_dofs
            q[b[:3]], q[b[3:]] = p, ang
            qd[b[:3]] = np.subtract(v_com, _cross(omega, (R @ loc).tolist()))
            qd[b[3:]] = _euler_rates(ang, omega)
        out = SimState(self.t, q, qd)
        self._cache[key] = out
        return out

    @property
    def commanded(self) -> SimState:
        """The last commanded q and q̇ (after :meth:`reset`: the reset pose, zero speed)."""
        return SimState(self.t, self._q_cmd, self._qd_cmd)

    # -- control ---------------------------------------------------------------------------
    def command(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> None:
        """Send joint targets: position control of every actuated joint toward q_target
        (with the velocity feed-forward qd_target when given); free objects jump to their
        pose in q_target. The floating base's entries are not actuated (they are kept as
        the commanded reference for the validators)."""
        q = np.asarray(q_target, dtype=float)
        if q.shape != (self.robot.dof,) or not np.all(np.isfinite(q)):
            q = self.robot.check_q(q_target, "q_target")
        qd = None
        if qd_target is not None:
            qd = np.asarray(qd_target, dtype=float)
            if qd.shape != (self.robot.dof,) or not np.all(np.isfinite(qd)):
                qd = self.robot.check_q(qd_target, "qd_target")
        moved = self._free_dofs.size and not np.array_equal(q[self._free_dofs], self._q_cmd[self._free_dofs])
        self._q_cmd = q.copy()
        self._qd_cmd = np.zeros(self.robot.dof) if qd is None else qd.copy()
        if self.motors_enabled:
            self._send(q, qd)
        if moved:
            self._place_objects(q)

    def _send(self, q, qd) -> None:
        kwargs = {}
        if qd is not None:
            kwargs["targetVelocities"] = qd[self.q_index].tolist()
        pb.setJointMotorControlArray(
            self.uid,
            self.actuated,
            pb.POSITION_CONTROL,
            targetPositions=q[self.q_index].tolist(),
            positionGains=self._kp,
            velocityGains=self._kd,
            forces=self._forces_list,
            physicsClientId=self.client,
            **kwargs,
        )

    def disable_motors(self) -> None:
        """Make every joint limp (zero motor force); later commands are recorded, not sent."""
        self.motors_enabled = False
        pb.setJointMotorControlArray(
            self.uid, self.actuated, pb.VELOCITY_CONTROL, forces=[0.0] * len(self.actuated), physicsClientId=self.client
        )

    def step(self, n: int = 1) -> None:
        """Advance the physics by n time steps."""
        for _ in range(int(n)):
            pb.stepSimulation(physicsClientId=self.client)
            self.steps += 1
        self.t = self.steps * self.time_step
        self._cache.clear()

    # -- queries for validators ------------------------------------------------------------
    def _lookup(self, body: str) -> tuple[int, int]:
        try:
            return self.links[body]
        except KeyError:
            choices = list(self.links) + ([FLOOR] if self.floor_id >= 0 else [])
            if body == FLOOR and self.floor_id >= 0:
                return self.floor_id, -1
            raise UnknownNameError("body", body, choices, where="the simulation") from None

    def link_pose(self, body: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(R (3, 3), p (3,)) of a body's link frame in the world, rebuilt in float64 from
        PyBullet's COM frame and the local inertial offset."""
        cached = self._cache.get(("pose", body))
        if cached is not None:
            return cached
        out = self._link_pose(body)
        self._cache[("pose", body)] = out
        return out

    def _link_pose(self, body: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        uid, link = self._lookup(body)
        c = self.client
        if link == -1:
            p, quat = pb.getBasePositionAndOrientation(uid, physicsClientId=c)
            if uid != self.uid:
                return quaternion_to_matrix(quat), np.array(p)
            loc, Rloc = self._base_local
            R = quaternion_to_matrix(quat) @ Rloc.T
            return R, np.array(p) - R @ loc
        ls = pb.getLinkState(uid, link, computeForwardKinematics=True, physicsClientId=c)
        inertial = self._inertial_frames.get((uid, link))
        if inertial is None:  # the link's COM frame in its link frame: fixed from the load on
            inertial = self._inertial_frames[uid, link] = (quaternion_to_matrix(ls[3]).T, np.array(ls[2]))
        R = quaternion_to_matrix(ls[1]) @ inertial[0]
        return R, np.array(ls[0]) - R @ inertial[1]

    def link_coms(self) -> NDArray[np.float64]:
        """World COM of the base and every link [m], (1 + n_links, 3)."""
        key = ("coms", self.steps)
        out = self._cache.get(key)
        if out is None:
            c = self.client
            out = np.empty((self._n_links + 1, 3))
            out[0] = pb.getBasePositionAndOrientation(self.uid, physicsClientId=c)[0]
            if self._n_links:
                states = pb.getLinkStates(
                    self.uid, list(range(self._n_links)), computeForwardKinematics=True, physicsClientId=c
                )
                out[1:] = [s[0] for s in states]
            self._cache[key] = out
        return out

    def com(self) -> NDArray[np.float64]:
        """The robot's centre of mass in the simulation [m], (3,)."""
        return self._masses @ self.link_coms() / self._masses.sum()

    @property
    def mass(self) -> float:
        """The robot's mass as PyBullet has it [kg], without the negligible masses given to
        links without one (:mod:`.urdf_copy`)."""
        return float(self._masses.sum())

    def contacts(self, body: str | None = None) -> list[Contact]:
        """Contact points of the last step: all of them, or those of one body (then
        ``body_a`` is that body). Cached until the next step."""
        out = self._cache.get(("contacts", body))
        if out is not None:
            return out
        if body is None:
            name = self._name_of
            out = [
                Contact(
                    name.get((r[1], r[3]), f"body{r[1]}:{r[3]}"),
                    name.get((r[2], r[4]), f"body{r[2]}:{r[4]}"),
                    r[5],
                    r[6],
                    r[7],
                    r[8],
                    r[9],
                )
                for r in pb.getContactPoints(physicsClientId=self.client)
            ]
        else:
            self._lookup(body)
            out = []
            for c in self.contacts():
                if c.body_a == body:
                    out.append(c)
                elif c.body_b == body:
                    n = c.normal
                    out.append(
                        Contact(
                            c.body_b,
                            c.body_a,
                            c.position_b,
                            c.position_a,
                            (-n[0], -n[1], -n[2]),
                            c.distance,
                            c.normal_force,
                        )
                    )
        self._cache[("contacts", body)] = out
        return out

    def closest_distance(self, body_a: str, body_b: str, max_distance: float = 1.0) -> float:
        """Signed distance [m] between two bodies' collision shapes (negative: penetration),
        ``inf`` when farther than ``max_distance``. Ignores collision filters."""
        ua, la = self._lookup(body_a)
        ub, lb = self._lookup(body_b)
        pts = pb.getClosestPoints(ua, ub, float(max_distance), la, lb, physicsClientId=self.client)
        return min((p[8] for p in pts), default=math.inf)

    def body_names(self, robot_only: bool = False) -> list[str]:
        """Names of the simulated bodies (robot links, then objects; no floor)."""
        return [n for n, (uid, _) in self.links.items() if not robot_only or uid == self.uid]


__all__ = ["Simulation", "SimState", "Gains", "Contact", "FLOOR", "STIFFNESS", "MAX_LINKS"]
