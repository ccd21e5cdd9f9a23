"""The kinematic tree: robot bodies and environment objects, and its joint vector q.

A Robot is built from a URDF (``Robot.from_urdf`` or ``actionframes.load_robot``).
Every dof is one scalar joint of the flat vector q (so nq == nv). A floating base is six
virtual joints in this fixed order: ``base_x, base_y, base_z`` (prismatic along the world
axes [m]) then ``base_rx, base_ry, base_rz`` (revolute about the moving x, y', z'' axes
[rad]): the root's rotation is Rx(rx)·Ry(ry)·Rz(rz). The three angles have no position
limit: the controller turns a floating body on SO(3) and reads the angles back continuously
(:mod:`actionframes.model.base_rotation`), so yaw runs on past ±π and the pitch through ±π/2.
Environment objects are bodies of the same tree (``add_object``): fixed in the world,
attached to a body (held), or free (six virtual joints of their own, not controlled: the
solver leaves them to the outside).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ConfigurationError, LoadWarning, ParameterError, UnknownNameError, URDFError, suggest
from actionframes.model._kernels import FIXED, PRISMATIC, REVOLUTE
from actionframes.model.base_rotation import integrate_rotations
from actionframes.model.geometry import Collision
from actionframes.model.kinematics import Kinematics
from actionframes.model.packages import package_folders
from actionframes.model.srdf import SRDFModel, parse_srdf
from actionframes.model.tree import RobotTree
from actionframes.model.urdf import INERTIA_KEPT, JointSpec, URDFModel, inertia_problem, issue, parse_urdf
from actionframes.parameters import number, read_only, read_only_view, vector
from actionframes.spatial import matrix_to_rpy, matrix_to_xyz_euler, quaternion_to_matrix, rpy_to_matrix

#: Names of the six virtual joints of a floating body, appended to its prefix.
FLOATING_SUFFIXES = ("x", "y", "z", "rx", "ry", "rz")
#: The range [rad] an unbounded dof (a continuous joint, a floating body's rotation) counts
#: with wherever a range is needed: the solver's metric W and the criteria's normalisation.
UNBOUNDED_RANGE = 2 * math.pi
#: Default range of a floating base: translation [m]; the rotation [rad] is unbounded (continuous).
FLOATING_LIMITS = ((-2.0, 2.0),) * 3 + ((-math.inf, math.inf),) * 3


def _base_pose(base_pose: Sequence[float], where: str) -> NDArray[np.float64]:
    try:
        pose = np.asarray(base_pose, dtype=float)
    except (TypeError, ValueError):
        pose = np.zeros(0)
    if pose.shape != (6,) or not np.all(np.isfinite(pose)):
        raise ParameterError(
            f"{where}: base_pose must be 6 finite numbers (x, y, z, roll, pitch, yaw), got {base_pose!r}"
        )
    return pose


def _load_srdf(srdf: str | Path | SRDFModel | None, model: URDFModel, sink: list[LoadWarning]) -> SRDFModel | None:
    """The SRDF without the entries naming what the URDF lacks (each a warning in ``sink``)."""
    if srdf is None:
        return None
    srdf_model = srdf if isinstance(srdf, SRDFModel) else parse_srdf(srdf)
    movable = [j.name for j in model.joints if j.type not in ("fixed", "floating")]
    fixed = [j.name for j in model.joints if j.type == "fixed"]
    mimic = {j.name: j.mimic for j in model.joints if j.mimic is not None and j.type not in ("fixed", "floating")}
    srdf_model, found = srdf_model.usable([link.name for link in model.links], movable, fixed, mimic)
    for warning in found:
        issue(warning, sink)
    return srdf_model


def _home_values(
    home: Mapping[str, float] | str | None, srdf: SRDFModel | None, where: str
) -> tuple[dict[str, float], tuple[float, ...] | None]:
    """Joint name → home value, and the root pose (x, y, z, roll, pitch, yaw) a group_state gives."""
    if isinstance(home, str):
        if srdf is None:
            raise ParameterError(
                f"{where}: home={home!r} names a group_state: give the SRDF that defines it (srdf=...)"
            )
        state = srdf.group_state(home)
        root = None
        if state.root is not None:
            rpy = matrix_to_rpy(quaternion_to_matrix(state.root.quaternion))
            root = (*state.root.position.tolist(), *rpy.tolist())
        return dict(state.joints), root
    if home is not None and not isinstance(home, Mapping):
        raise ParameterError(
            f"{where}: home must be a table of joint name → value or the name of a group_state "
            f"of the SRDF, got {type(home).__name__} {home!r}"
        )
    values: dict[str, float] = {}
    for joint, value in dict(home or {}).items():
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if isinstance(value, bool) or not math.isfinite(number):
            raise ParameterError(f"{where}: home value of joint {joint!r} must be a finite number, got {value!r}")
        values[joint] = number
    return values, None


@dataclass(frozen=True)
class Body:
    """A body of the tree.

    Attributes:
        name: unique name (URDF link name, or object name).
        index: position in ``Robot.bodies``.
        parent: index of the parent body, −1 for a root (moving relative to the world).
        mass: [kg]; com: local centre of mass [m] (3,); inertia: about the COM, body axes [kg m²] (3, 3).
        collisions: collision shapes in the body frame.
        is_object: True for environment objects added with ``Robot.add_object``.
    """

    name: str
    index: int
    parent: int
    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]
    collisions: tuple[Collision, ...] = ()
    is_object: bool = False


@dataclass(frozen=True)
class Joint:
    """A scalar dof of q.

    Attributes:
        name: unique name; index: position in q; body: index of the body it moves.
        type: "revolute", "prismatic" (continuous joints are revolute with infinite range).
        lower, upper: position limits [rad or m]; velocity: speed limit [rad/s or m/s];
        effort: [N·m or N]; controlled: False for the dofs of free environment objects.
        virtual: True for the six dofs of a floating body.
    """

    name: str
    index: int
    body: int
    type: str
    lower: float
    upper: float
    velocity: float
    effort: float
    controlled: bool = True
    virtual: bool = False


@dataclass
class _Node:
    parent: int
    jtype: int
    dof: int
    R: NDArray[np.float64]
    p: NDArray[np.float64]
    axis: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))


#: How far [m] a free object may be from the world origin along each axis (its virtual dofs' limits).
FREE_OBJECT_REACH = 10.0


def _index_error(kind: str, index: int, n: int, robot: str) -> UnknownNameError:
    err = UnknownNameError(kind, index, ())
    err.args = (
        f"{kind} {index} is out of range for robot {robot!r}: valid indices are 0 .. {n - 1} "
        "(a negative index is not counted from the end)",
    )
    return err


class Robot:
    """A kinematic tree of bodies (robot links and environment objects) and its dofs.

    Build it with :meth:`from_urdf` or :func:`actionframes.load_robot`; add objects with
    :meth:`add_object`; evaluate it with :meth:`kinematics`.

    Attributes:
        name: robot name.
        bodies: the bodies, parents before children; joints: the scalar dofs, in q order.
        urdf_path: the file it was loaded from (None when built otherwise).
        package_dirs: the explicit package folders its ``package://`` URIs were resolved with.
        srdf_path: the SRDF file it was given (None without one).
        floating_base: whether the root floats (six virtual dofs first in q).
        placed_standing: True when the home base pose comes from standing placement (not given).
        collision_exclusions: link pairs never checked for collision, (a, b) sorted
            alphabetically → reason (the SRDF's ``disable_collisions``; empty without one).
        load_warnings: what of the URDF and SRDF was not used as written, and what was
            done instead (:class:`~actionframes.errors.LoadWarning`; empty when all was).
        tree: the tree as flat read-only arrays (:class:`RobotTree`), made again when an
            object is added.
    """

    def __init__(self, name: str):
        self.name = name
        self.bodies: list[Body] = []
        self.joints: list[Joint] = []
        self.urdf_path: Path | None = None
        self.package_dirs: tuple[Path, ...] = ()
        self.srdf_path: Path | None = None
        self.floating_base = False
        self.placed_standing = False
        self.collision_exclusions: dict[tuple[str, str], str] = {}
        self.load_warnings: tuple[LoadWarning, ...] = ()
        self._nodes: list[_Node] = []
        self._body_node: list[int] = []
        self._rotation_dofs: list[int] = []  # the first rotational dof (<name>_rx) of every floating body
        self._home: list[float] = []
        self._body_by_name: dict[str, int] = {}
        self._joint_by_name: dict[str, int] = {}
        self._finalize()

    # -- construction ------------------------------------------------------------------
    @classmethod
    def from_urdf(
        cls,
        source: str | Path | URDFModel,
        *,
        floating_base: bool = False,
        base_pose: Sequence[float] | None = None,
        home: Mapping[str, float] | str | None = None,
        name: str | None = None,
        package_dirs: Sequence[str | Path] = (),
        srdf: str | Path | SRDFModel | None = None,
    ) -> Robot:
        """Build a robot from a URDF file (or a parsed model).

        A floating robot is placed standing (:mod:`actionframes.model.placement`: base level, the
        lowest point of its collision geometry on z = 0, at the home joint values) unless
        ``base_pose`` is given. A home group_state's floating root gives the base's x, y and
        orientation; its height is still the standing one (Talos's "half_sitting" puts the
        sole frames on the floor, its collision meshes 0.45 mm below).

        Args:
            source: URDF path or a parsed :class:`~actionframes.model.urdf.URDFModel`.
            floating_base: give the root link six virtual dofs (``base_x`` … ``base_rz``).
            base_pose: root placement (x, y, z [m], roll, pitch, yaw [rad], URDF rpy): the
                home value of a floating base, the fixed placement of a fixed one.
            home: joint name → home value [rad or m], or the name of a group_state of
                ``srdf``; other joints default to 0 clipped to their limits.
            name: robot name (default: the URDF's).
            package_dirs: folders searched first for the ``package://`` meshes.
            srdf: an SRDF file (or parsed model): its group_states name home poses, its
                ``disable_collisions`` fill :attr:`collision_exclusions`.

        What Pinocchio builds loads: an unphysical inertia, a missing visual mesh, an SRDF
        entry naming a link or joint the URDF lacks (or a fixed joint) are each a
        :class:`~actionframes.errors.LoadWarning` (issued once, collected on
        :attr:`load_warnings`), not an error.

        Raises:
            URDFError: the URDF or SRDF is malformed or inconsistent (names the file and
                culprit): what would make results wrong or undefined (a non-finite number,
                a negative mass, a missing collision mesh, a joint tree that is not a tree).
            ParameterError: a bad base_pose, home, srdf or package_dirs value.
        """
        dirs = package_folders(package_dirs)
        model = source if isinstance(source, URDFModel) else parse_urdf(source, package_dirs=dirs)
        where = str(model.path) if model.path else model.name
        robot = cls(name or model.name)
        robot.urdf_path = model.path
        robot.package_dirs = tuple(dict.fromkeys((*dirs, *model.package_dirs)))
        if srdf is not None and not isinstance(srdf, (str, Path, SRDFModel)):
            raise ParameterError(f"{where}: srdf must be the path of an SRDF file, got {type(srdf).__name__} {srdf!r}")
        robot.srdf_path = None if srdf is None else srdf.path if isinstance(srdf, SRDFModel) else Path(srdf)
        robot.floating_base = floating_base
        links = {link.name: link for link in model.links}
        children: dict[str, list] = {}
        child_of: dict[str, JointSpec] = {}
        for j in model.joints:
            for role, end in (("parent", j.parent), ("child", j.child)):
                if end not in links:
                    raise URDFError(
                        f"{where}: joint {j.name!r} names {role} link {end!r}, which does not exist"
                        f"{suggest(end, links)}"
                    )
            if j.child in child_of:
                raise URDFError(
                    f"{where}: link {j.child!r} is the child of two joints ({child_of[j.child].name!r}, {j.name!r})"
                )
            child_of[j.child] = j
            children.setdefault(j.parent, []).append(j)
        roots = [link.name for link in model.links if link.name not in child_of]
        if len(roots) != 1:
            raise URDFError(f"{where}: the links must form one tree; roots found: {roots or 'none (a cycle)'}")
        found = list(model.warnings)
        warned = {w.element for w in model.warnings}
        for link in model.links:  # a model built by hand has not been through the parser's checks
            problem = inertia_problem(
                link.inertial.mass, link.inertial.inertia, f"{where}: link {link.name!r} <inertia>"
            )
            if problem is not None and f"link {link.name!r}" not in warned:
                issue(LoadWarning(where, f"link {link.name!r}", f"{problem}; {INERTIA_KEPT}"), found)
        if floating_base:
            clash = [j.name for j in model.joints if j.name in {f"base_{s}" for s in FLOATING_SUFFIXES}]
            if clash:
                raise URDFError(
                    f"{where}: joint {clash[0]!r} has the name of a floating-base dof "
                    f"(base_x … base_rz); load it with floating_base=False or rename the joint"
                )

        srdf_model = _load_srdf(srdf, model, found)
        robot.load_warnings = tuple(found)
        home_values, root_pose = _home_values(home, srdf_model, where)
        stand = floating_base and base_pose is None
        if base_pose is None and root_pose is not None:
            base_pose = root_pose  # a fixed base is placed there; a floating one keeps its x, y, orientation
        pose = np.zeros(6) if base_pose is None else _base_pose(base_pose, where)
        R_base = rpy_to_matrix(pose[3:])
        given = set(home_values)

        # Depth first, iteratively (a long serial chain must not exhaust the call stack),
        # children in file order: parents come before children in the body list.
        stack: list[tuple[str, JointSpec | None]] = [(roots[0], None)]
        while stack:
            link_name, joint = stack.pop()
            link = links[link_name]
            inertial = link.inertial
            parent_body = -1 if joint is None else robot._body_by_name[joint.parent]
            body_args = (link.name, parent_body, inertial.mass, inertial.com, inertial.inertia, link.collisions)
            if joint is None:  # the root
                if floating_base:
                    home6 = np.concatenate([pose[:3], matrix_to_xyz_euler(R_base)])
                    robot._add_floating(body_args, "base", home6, FLOATING_LIMITS, controlled=True, is_object=False)
                else:
                    robot._add_body(body_args, _Node(-1, FIXED, -1, R_base, pose[:3].copy()))
            elif joint.type == "fixed":
                robot._add_body(body_args, _Node(robot._body_node[parent_body], FIXED, -1, joint.R, joint.p))
            elif joint.type == "floating":
                T_home = np.zeros(6)
                robot._add_floating(
                    body_args,
                    joint.name,
                    T_home,
                    FLOATING_LIMITS,
                    controlled=True,
                    is_object=False,
                    parent_node=robot._body_node[parent_body],
                    R_off=joint.R,
                    p_off=joint.p,
                )
            else:
                jtype = PRISMATIC if joint.type == "prismatic" else REVOLUTE
                lower, upper = joint.lower, joint.upper
                q0 = home_values.pop(joint.name, 0.0)
                if not lower <= q0 <= upper:
                    if joint.name in given:
                        raise ParameterError(
                            f"{where}: home value {q0} of joint {joint.name!r} is outside [{lower}, {upper}]"
                        )
                    q0 = min(max(q0, lower), upper)
                node = _Node(robot._body_node[parent_body], jtype, len(robot.joints), joint.R, joint.p, joint.axis)
                b = robot._add_body(body_args, node)
                robot._add_joint(
                    Joint(
                        joint.name,
                        len(robot.joints),
                        b,
                        "prismatic" if jtype == PRISMATIC else "revolute",
                        lower,
                        upper,
                        joint.velocity,
                        joint.effort,
                    ),
                    q0,
                )
            stack.extend((j.child, j) for j in reversed(children.get(link_name, ())))

        unreached = [link.name for link in model.links if link.name not in robot._body_by_name]
        if unreached:
            raise URDFError(
                f"{where}: links {unreached} are not connected to the root link {roots[0]!r}: their joints form a cycle"
            )
        if home_values:
            unknown = next(iter(home_values))
            if floating_base and unknown in robot._joint_by_name:  # a base dof: its home is the base pose
                raise ParameterError(
                    f"{where}: home value of {unknown!r}: give the base's home with "
                    f"base_pose=(x, y, z, roll, pitch, yaw)"
                )
            raise UnknownNameError("joint", unknown, robot._joint_by_name, where=f"the home pose of {where}")
        if srdf_model is not None:
            robot.collision_exclusions = dict(srdf_model.collision_exclusions)
        robot._finalize()
        if stand:
            robot.place_standing(level=True if root_pose is None else "soles")  # an SRDF root: its heading kept
        return robot

    def place_standing(self, *, level: bool | str = True) -> None:
        """Make the home pose stand: lowest collision point on z = 0, soles flat (or, with
        ``level="soles"``, turned from its home orientation onto the soles; ``level=False``,
        its home orientation kept).

        See :func:`actionframes.model.placement.standing_configuration`; afterwards
        :attr:`placed_standing` is True.
        """
        from actionframes.model.placement import standing_configuration

        q = standing_configuration(self, self.q_home, level=level)
        self._home[:6] = [float(v) + 0.0 for v in q[:6]]  # no -0.0
        self.placed_standing = True
        self._finalize()

    def _add_body(self, args, node: _Node, is_object: bool = False) -> int:
        name, parent, mass, com, inertia, collisions = args
        if name in self._body_by_name:
            raise ParameterError(f"body name {name!r} is already used in robot {self.name!r}")
        index = len(self.bodies)
        self.bodies.append(
            Body(
                name,
                index,
                parent,
                float(mass),
                np.asarray(com, float),
                np.asarray(inertia, float),
                tuple(collisions),
                is_object,
            )
        )
        self._body_by_name[name] = index
        self._nodes.append(node)
        self._body_node.append(len(self._nodes) - 1)
        return index

    def _add_joint(self, joint: Joint, home: float) -> None:
        if joint.name in self._joint_by_name:
            raise ParameterError(f"joint name {joint.name!r} is already used in robot {self.name!r}")
        self._joint_by_name[joint.name] = joint.index
        self.joints.append(joint)
        self._home.append(home)

    def _add_floating(
        self, body_args, prefix, home6, limits, *, controlled, is_object, parent_node=-1, R_off=None, p_off=None
    ) -> int:
        """Six virtual nodes: three prismatic along the parent's axes, then x, y', z'' rotations."""
        first_dof = len(self.joints)
        parent = parent_node
        for k in range(6):
            axis = np.eye(3)[k % 3]
            R = R_off if (k == 0 and R_off is not None) else np.eye(3)
            p = p_off if (k == 0 and p_off is not None) else np.zeros(3)
            node = _Node(parent, PRISMATIC if k < 3 else REVOLUTE, first_dof + k, R, p, axis)
            if k < 5:
                self._nodes.append(node)
                parent = len(self._nodes) - 1
            else:
                body = self._add_body(body_args, node, is_object)
        self._rotation_dofs.append(first_dof + 3)
        for k, suffix in enumerate(FLOATING_SUFFIXES):
            lower, upper = limits[k]
            self._add_joint(
                Joint(
                    f"{prefix}_{suffix}",
                    first_dof + k,
                    body,
                    "prismatic" if k < 3 else "revolute",
                    lower,
                    upper,
                    math.inf,
                    math.inf,
                    controlled,
                    True,
                ),
                float(home6[k]) + 0.0,
            )  # no -0.0
        return body

    def add_object(
        self,
        name: str,
        collisions: Iterable[Collision] = (),
        *,
        parent: str | None = None,
        position: ArrayLike = (0.0, 0.0, 0.0),
        rpy: ArrayLike = (0.0, 0.0, 0.0),
        free: bool = False,
        mass: float = 0.0,
    ) -> Body:
        """Add an environment object as a body of the tree.

        Args:
            name: unique body name.
            collisions: its collision shapes (body frame).
            parent: None for the world, or the body that holds it (a grasped object).
            position, rpy: its pose relative to the parent [m], [rad] (for a free object,
                its home pose in the world).
            free: give it six virtual dofs ``<name>_x`` … ``<name>_rz`` that the solver does
                not control (the object is moved from outside by setting them in q).
            mass: [kg]; objects do not count in the robot's COM.

        Returns:
            The new body.
        """
        if not isinstance(name, str) or not name:
            raise ParameterError(f"add_object: name must be a non-empty string, got {name!r}")
        owner = f"object {name!r}"
        pos = np.array(vector(position, 3, "position", owner))
        ang = np.array(vector(rpy, 3, "rpy", owner))
        mass = number(mass, "mass", owner, low=0.0, unit="kg")
        collisions = tuple(collisions)
        for c in collisions:
            if not isinstance(c, Collision):
                raise ParameterError(
                    f"{owner}: collisions must be Collision records (e.g. Collision(Sphere(0.05))), got {c!r}"
                )
        if free and parent is not None:
            raise ParameterError(f"object {name!r}: a free object moves in the world; give no parent")
        R = rpy_to_matrix(ang)
        args = (
            name,
            -1 if parent is None else self.body_index(parent),
            mass,
            np.zeros(3),
            np.zeros((3, 3)),
            tuple(collisions),
        )
        if free:
            home6 = np.concatenate([pos, matrix_to_xyz_euler(R)])
            if np.any(np.abs(pos) > FREE_OBJECT_REACH):
                raise ParameterError(
                    f"{owner}: a free object must start within ±{FREE_OBJECT_REACH:g} m of the origin "
                    f"along each axis, got position {pos.tolist()}"
                )
            limits = ((-FREE_OBJECT_REACH, FREE_OBJECT_REACH),) * 3 + ((-math.inf, math.inf),) * 3
            index = self._add_floating(args, name, home6, limits, controlled=False, is_object=True)
        else:
            parent_node = -1 if parent is None else self._body_node[args[1]]
            index = self._add_body(args, _Node(parent_node, FIXED, -1, R, pos), is_object=True)
        self._finalize()
        return self.bodies[index]

    def _finalize(self) -> None:
        """(Re)build the flat read-only arrays the kinematics kernels read."""
        nodes = self._nodes
        self._parent = read_only(np.array([n.parent for n in nodes], dtype=np.int64))
        self._jtype = read_only(np.array([n.jtype for n in nodes], dtype=np.int64))
        self._dof = read_only(np.array([n.dof for n in nodes], dtype=np.int64))
        self._R_off = read_only(np.array([n.R for n in nodes], dtype=float).reshape(-1, 3, 3))
        self._p_off = read_only(np.array([n.p for n in nodes], dtype=float).reshape(-1, 3))
        self._axis = read_only(np.array([n.axis for n in nodes], dtype=float).reshape(-1, 3))
        self._body_node_arr = read_only(np.array(self._body_node, dtype=np.int64))
        self._rot_dof = read_only(np.array(self._rotation_dofs, dtype=np.int64))
        rot_nodes = [self._body_node[self.joints[d].body] for d in self._rotation_dofs]
        self._rot_node = read_only(np.array(rot_nodes, dtype=np.int64))  # the node of each floating body
        # the same, packed for the forward pass (K.forward_packed: fewer arguments per call)
        self._tree = (
            read_only(np.concatenate([self._parent, self._jtype, self._dof, self._rot_dof, self._rot_node])),
            read_only(np.concatenate([self._R_off.reshape(-1), self._p_off.reshape(-1), self._axis.reshape(-1)])),
        )
        self._mass = read_only(np.array([b.mass for b in self.bodies], dtype=float))
        self._com_local = read_only(np.array([b.com for b in self.bodies], dtype=float).reshape(-1, 3))
        self._inertia_local = read_only(np.array([b.inertia for b in self.bodies], dtype=float).reshape(-1, 3, 3))
        self._robot_bodies = read_only(np.array([b.index for b in self.bodies if not b.is_object], dtype=np.int64))
        self.tree = RobotTree(
            self._parent,
            self._jtype,
            self._dof,
            self._body_node_arr,
            tuple(self._body_node),
            MappingProxyType(self._body_by_name),
            MappingProxyType(self._joint_by_name),
            self._rot_dof,
            self._rot_node,
            self._tree,
            self._mass,
            self._com_local,
            self._inertia_local,
            self._robot_bodies,
        )
        self.q_min = read_only(np.array([j.lower for j in self.joints], dtype=float))
        self.q_max = read_only(np.array([j.upper for j in self.joints], dtype=float))
        self.q_home = read_only(np.array(self._home, dtype=float))
        self.velocity_limits = read_only(np.array([j.velocity for j in self.joints], dtype=float))
        self.effort_limits = read_only(np.array([j.effort for j in self.joints], dtype=float))
        self.controlled = read_only(np.array([j.controlled for j in self.joints], dtype=bool))
        self._children: list[list[int]] = [[] for _ in self.bodies]
        for b in self.bodies:
            if b.parent >= 0:
                self._children[b.parent].append(b.index)

    # -- names ------------------------------------------------------------------------
    @property
    def dof(self) -> int:
        """Number of scalar dofs n (length of q), objects' virtual dofs included."""
        return len(self.joints)

    @property
    def rotation_dofs(self) -> tuple[int, ...]:
        """The first of the three rotational dofs (``_rx``; ``_ry``, ``_rz`` follow) of every
        floating body (the floating base, free objects), in q order. In the ``"body"``
        convention of :class:`~actionframes.model.kinematics.Kinematics` (the controller's), their
        Jacobian columns and steps are body-frame rotations, not rates of the angles
        (:func:`~actionframes.model.base_rotation.angle_rates` maps one to the other)."""
        return tuple(self._rotation_dofs)

    @property
    def joint_names(self) -> list[str]:
        """Names of the dofs, in q order."""
        return [j.name for j in self.joints]

    @property
    def body_names(self) -> list[str]:
        """Names of all bodies, parents before children."""
        return [b.name for b in self.bodies]

    @property
    def mass(self) -> float:
        """Total mass of the robot's bodies [kg] (objects excluded)."""
        return float(self._mass[self._robot_bodies].sum())

    def body_index(self, body: str | int) -> int:
        """Index of a body given by name (or index, 0 ≤ index < n_bodies: negative indices
        are refused); unknown names list close matches."""
        if isinstance(body, (bool, np.bool_)):
            raise UnknownNameError("body", body, self._body_by_name, where=f"robot {self.name!r} (a name or an index)")
        if isinstance(body, (int, np.integer)):
            if not 0 <= body < len(self.bodies):
                raise _index_error("body index", int(body), len(self.bodies), self.name)
            return int(body)
        try:
            return self._body_by_name[body]
        except (KeyError, TypeError):
            raise UnknownNameError("body", body, self._body_by_name, where=f"robot {self.name!r}") from None

    def joint_index(self, joint: str | int) -> int:
        """Index into q of a dof given by name (or index, 0 ≤ index < dof: negative indices
        are refused); unknown names list close matches."""
        if isinstance(joint, (bool, np.bool_)):
            raise UnknownNameError(
                "joint", joint, self._joint_by_name, where=f"robot {self.name!r} (a name or an index)"
            )
        if isinstance(joint, (int, np.integer)):
            if not 0 <= joint < self.dof:
                raise _index_error("joint index", int(joint), self.dof, self.name)
            return int(joint)
        try:
            return self._joint_by_name[joint]
        except (KeyError, TypeError):
            raise UnknownNameError("joint", joint, self._joint_by_name, where=f"robot {self.name!r}") from None

    def body(self, body: str | int) -> Body:
        """The :class:`Body` record of a body given by name or index."""
        return self.bodies[self.body_index(body)]

    def subtree(self, body: str | int) -> list[int]:
        """Indices of ``body`` and all bodies below it."""
        out, stack = [], [self.body_index(body)]
        while stack:
            b = stack.pop()
            out.append(b)
            stack.extend(self._children[b])
        return sorted(out)

    def ancestor_dofs(self, body: str | int) -> list[int]:
        """Indices of the dofs between the world and ``body`` (those moving it)."""
        out, i = [], self._body_node[self.body_index(body)]
        while i >= 0:
            if self._jtype[i] != FIXED:
                out.append(int(self._dof[i]))
            i = int(self._parent[i])
        return sorted(out)

    # -- configurations ----------------------------------------------------------------
    def check_q(self, q: ArrayLike, name: str = "q") -> NDArray[np.float64]:
        """Validate a joint vector: shape (dof,), finite. Returns a float copy."""
        if np.iscomplexobj(q):  # float() would drop the imaginary part silently
            raise ConfigurationError(f"{name} must be real numbers, got a complex array")
        try:
            a = np.array(q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ConfigurationError(f"{name} must be a numeric vector of length {self.dof}, got {q!r}") from exc
        if a.shape != (self.dof,):
            raise ConfigurationError(f"{name} must have shape ({self.dof},) for robot {self.name!r}, got {a.shape}")
        if not np.isfinite(a).all():
            bad = [self.joints[i].name for i in np.flatnonzero(~np.isfinite(a))[:5]]
            raise ConfigurationError(f"{name} holds non-finite values at joint(s) {', '.join(bad)}")
        return a

    def random_configuration(
        self, rng: np.random.Generator | int | None = None, margin: float = 0.0
    ) -> NDArray[np.float64]:
        """A uniformly random q inside the joint limits (unbounded dofs: within ±π, a floating
        body's roll and pitch within ±π/2: upright to within a quarter turn).

        Args:
            rng: a numpy Generator or a seed.
            margin: fraction of each range kept clear at both ends, in [0, 0.5).
        """
        if not (isinstance(margin, (int, float)) and 0.0 <= margin < 0.5):  # also refuses NaN
            raise ParameterError(f"random_configuration: margin must be in [0, 0.5), got {margin!r}")
        try:
            rng = np.random.default_rng(rng)
        except (TypeError, ValueError) as exc:
            raise ParameterError(
                f"random_configuration: rng must be a numpy Generator or an integer seed, got {rng!r}"
            ) from exc
        lo = np.where(np.isfinite(self.q_min), self.q_min, -np.pi)
        hi = np.where(np.isfinite(self.q_max), self.q_max, np.pi)
        tilt = np.concatenate([self._rot_dof, self._rot_dof + 1])  # a floating body's roll and pitch: ±π/2,
        lo[tilt], hi[tilt] = -np.pi / 2, np.pi / 2  # the sampling box of the bounded base before (same draws per seed)
        span = hi - lo
        return rng.uniform(lo + margin * span, hi - margin * span)

    def kinematics(
        self, q: ArrayLike, qd: ArrayLike | None = None, *, base_velocity: str = "coordinates"
    ) -> Kinematics:
        """Forward kinematics at q (and joint velocities q̇ for momentum quantities).

        Args:
            base_velocity: what the Jacobian columns of a floating body's ``_rx, _ry, _rz``
                dofs mean: ``"coordinates"`` the rates of the three angles (∂/∂q, the
                finite-difference convention), ``"body"`` the body-frame angular velocity
                (never singular; the convention of the controller's solve and
                :meth:`integrate`). See :class:`Kinematics`.

        Returns:
            A :class:`Kinematics`, computed once; every task,
            frame and criterion of this tick reads from it.
        """
        return Kinematics(self, q, qd, base_velocity=base_velocity)

    def integrate(self, q: ArrayLike, dq: ArrayLike) -> NDArray[np.float64]:
        """q ⊕ Δq: the joint vector (dof,) after the step Δq (dof,) in the ``"body"`` convention.

        Every dof moves by its entry of Δq, except the rotation of each floating body: its
        three entries are the body-frame rotation vector ω·Δt [rad], applied on SO(3)
        (R ← R·exp(ω̂ Δt)) and read back as the x-y'-z'' angles nearest the old ones
        (:mod:`actionframes.model.base_rotation`), so they stay continuous.
        No limits are applied.
        """
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        out = q + dq
        if self._rot_dof.size:
            # objects at rest keep their angles exactly; the inputs read-only, as the compiled
            # tick passes them (one compiled version)
            integrate_rotations(read_only_view(q), read_only_view(dq), self._rot_dof, out)
        return out

    def __repr__(self) -> str:
        n_obj = sum(b.is_object for b in self.bodies)
        return (
            f"Robot({self.name!r}, dof={self.dof}, bodies={len(self.bodies)}"
            f"{f', objects={n_obj}' if n_obj else ''}, floating_base={self.floating_base}, "
            f"mass={self.mass:.2f} kg)"
        )


__all__ = ["Robot", "RobotTree", "Body", "Joint", "FLOATING_SUFFIXES", "FLOATING_LIMITS", "UNBOUNDED_RANGE"]
