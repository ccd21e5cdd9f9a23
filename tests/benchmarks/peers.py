"""The humanoid's whole-body step in actionframes and in three peer libraries (mink, pink,
placo), on the same URDF with the same tasks, limits and targets.

Every set-up: both soles held at their start poses (2 × 6-d), the COM's x, y held over the
middle of the feet, the right hand tip's position moved by (0.1, 0.05, 0.15) m (3-d), a
posture regularisation toward the start, joint limits; optionally collision avoidance
over the 20 pairs of ``bench_setups.GROUPS``. One ``step()`` is one control tick of
``DT``: the tasks, the solve, the integration. ``hand_error()`` is the distance of the
hand tip to its target [m].

What differs between the set-ups (it is in the nature of each library):

- actionframes: eq. 4–5 (weighted damped least squares), the posture as the null-space
  criterion ``rest_posture``, joint-limit avoidance (eq. 6) in the null space plus hard
  limits, collisions by the null-space criterion (eq. 7–15) on capsules; the hand target
  is reached by feedback of the error (gain 1 per tick).
- mink (MuJoCo kinematics, daqp), pink (Pinocchio, daqp): a QP per tick with the tasks as
  weighted costs (posture cost 1e-3) and the limits as constraints; collisions as the
  libraries' own collision limits/barriers on the standard-URDF geometry (cylinders
  with spherical caps).
- placo (C++ core, its own QP): the feet and the COM as soft tasks of high weight, the
  hand soft, posture soft 1e-3; joint limits as constraints; self-collisions as its
  constraint over the same pairs.

The peers read a standard-URDF copy of the shipped humanoid (PyBullet's ``<capsule>``
becomes a cylinder and two spheres), made by :func:`standard_urdf`.
"""

from __future__ import annotations

import importlib.util
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from bench_setups import DT, GROUPS

import actionframes
from actionframes.collision import distance as D
from actionframes.control.controller import Controller
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.criteria.rest_posture import RestPosture
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask
from actionframes.spatial import matrix_to_quaternion, rpy_to_matrix, xyz_euler_to_matrix

HAND = "r_hand_tip"
FEET = ("l_sole", "r_sole")
HAND_OFFSET = np.array([0.1, 0.05, 0.15])
PEERS = ("mink", "pink", "placo")


def available(name: str) -> bool:
    """True when the peer library ``name`` is installed (the ``peers`` extra)."""
    module = {"mink": "mink", "pink": "pink", "placo": "placo"}[name]
    return importlib.util.find_spec(module) is not None


def standard_urdf(src: Path, dst: Path) -> Path:
    """A copy of ``src`` with every ``<capsule radius length>`` collision (PyBullet's
    extension, axis along the local z) replaced by a cylinder and two spheres at its ends."""
    tree = ET.parse(src)
    for link in tree.getroot().iter("link"):
        for vis in link.findall("visual"):  # visuals: the cylinder is enough
            geo = vis.find("geometry")
            cap = geo.find("capsule") if geo is not None else None
            if cap is not None:
                cap.tag = "cylinder"
        for col in list(link.findall("collision")):
            geo = col.find("geometry")
            cap = geo.find("capsule") if geo is not None else None
            if cap is None:
                continue
            r, length = float(cap.get("radius")), float(cap.get("length"))
            origin = col.find("origin")
            xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            geo.remove(cap)
            ET.SubElement(geo, "cylinder", radius=repr(r), length=repr(length))
            axis = rpy_to_matrix(rpy)[:, 2]
            for sign in (1.0, -1.0):
                s = ET.SubElement(link, "collision")
                c = xyz + sign * 0.5 * length * axis
                ET.SubElement(s, "origin", xyz=" ".join(repr(float(v)) for v in c), rpy="0 0 0")
                ET.SubElement(ET.SubElement(s, "geometry"), "sphere", radius=repr(r))
    tree.write(dst)
    return dst


class Setup:
    """The shared start: our humanoid at its home pose, the peers' URDF, the targets."""

    def __init__(self, tmp: Path):
        self.robot = actionframes.load_robot("humanoid")
        self.urdf = standard_urdf(Path(self.robot.urdf_path), tmp / "humanoid_standard.urdf")
        self.q0 = self.robot.q_home.copy()
        kin = self.robot.kinematics(self.q0)
        self.hand_target = kin.position(HAND) + HAND_OFFSET
        self.feet = {f: (kin.rotation(f).copy(), kin.position(f).copy()) for f in FEET}
        self.com_xy = 0.5 * (kin.position(FEET[0]) + kin.position(FEET[1]))[:2]
        self.joints = [j.name for j in self.robot.joints if not j.name.startswith("base_")]
        self.pairs = D.pairs_between(self.robot, GROUPS)
        assert len(self.pairs) == 20
        self.base_R = xyz_euler_to_matrix(self.q0[3:6])
        self.base_p = self.q0[:3].copy()

    def joint_values(self) -> dict[str, float]:
        return {name: float(self.q0[self.robot.joint_index(name)]) for name in self.joints}


# -- actionframes -------------------------------------------------------------------------------
class Ours:
    name = "actionframes"

    def __init__(self, s: Setup, pairs: bool):
        robot = s.robot
        c = self.controller = Controller(robot, q0=s.q0)
        c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
        c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
        c.add_task("com", ComTask(robot, components="xy", reference="support"), target=(0.0, 0.0))
        c.add_task("hand", PositionTask(robot, effector=HAND), target=s.hand_target)
        c.add_criterion(RestPosture(robot), alpha=0.1)
        c.add_criterion(JointLimits(robot), alpha=1.0)
        if pairs:
            c.add_criterion(CollisionAvoidance(robot, pairs=[list(p) for p in s.pairs]), alpha=3.0, name="collision")
        self.s = s

    def step(self) -> None:
        self.controller.step(DT)

    def hand_error(self) -> float:
        return float(np.linalg.norm(self.controller.kinematics.position(HAND) - self.s.hand_target))


# -- pinocchio-based peers ------------------------------------------------------------------------
def _pin_q(model, s: Setup) -> np.ndarray:
    """Our start configuration as Pinocchio's q (free flyer: xyz, quaternion xyzw; then joints)."""
    import pinocchio as pin

    q = pin.neutral(model)
    q[:3] = s.base_p
    q[3:7] = matrix_to_quaternion(s.base_R)
    for name, value in s.joint_values().items():
        j = model.getJointId(name)
        q[model.joints[j].idx_q] = value
    return q


class Pink:
    name = "pink"

    def __init__(self, s: Setup, pairs: bool):
        import pink
        import pinocchio as pin
        from pink.tasks import ComTask as PinkCom
        from pink.tasks import FrameTask, PostureTask

        self.pin, self.pink = pin, pink
        model = pin.buildModelFromUrdf(str(s.urdf), pin.JointModelFreeFlyer())
        data = model.createData()
        self.model = model
        kwargs = {}
        self.barriers = []
        if pairs:
            geom = pin.buildGeomFromUrdf(model, str(s.urdf), pin.GeometryType.COLLISION)
            _add_pairs(pin, model, geom, s.pairs)
            kwargs = dict(collision_model=geom, collision_data=pin.GeometryData(geom))
            from pink.barriers import SelfCollisionBarrier

            self.barriers = [
                SelfCollisionBarrier(
                    n_collision_pairs=len(geom.collisionPairs), gain=1.0, safe_displacement_gain=1.0, d_min=0.02
                )
            ]
        self.config = pink.Configuration(model, data, _pin_q(model, s), **kwargs)
        feet = [FrameTask(f, position_cost=100.0, orientation_cost=100.0) for f in FEET]
        for t in feet:
            t.set_target_from_configuration(self.config)
        com = PinkCom(cost=[100.0, 100.0, 0.0])
        com_target = self.config.data.com[0].copy() if hasattr(self.config.data, "com") else None
        com_target = pin.centerOfMass(model, data, self.config.q).copy() if com_target is None else com_target
        com_target[:2] = s.com_xy
        com.set_target(com_target)
        hand = FrameTask(HAND, position_cost=1.0, orientation_cost=0.0)
        hand.set_target(pin.SE3(np.eye(3), s.hand_target))
        posture = PostureTask(cost=1e-3)
        posture.set_target_from_configuration(self.config)
        self.tasks = [*feet, com, hand, posture]
        self.hand_id = model.getFrameId(HAND)
        self.s = s

    def step(self) -> None:
        v = self.pink.solve_ik(self.config, self.tasks, DT, solver="daqp", barriers=self.barriers or None)
        self.config.integrate_inplace(v, DT)

    def hand_error(self) -> float:
        p = self.config.get_transform_frame_to_world(HAND).translation
        return float(np.linalg.norm(p - self.s.hand_target))


def _add_pairs(pin, model, geom, pairs) -> None:
    """Collision pairs of the geometry objects of the named links (every object of one link
    against every object of the other)."""
    by_link: dict[str, list[int]] = {}
    for i, g in enumerate(geom.geometryObjects):
        by_link.setdefault(model.frames[g.parentFrame].name, []).append(i)
    for a, b in pairs:
        for i in by_link.get(a, []):
            for j in by_link.get(b, []):
                geom.addCollisionPair(pin.CollisionPair(i, j))


class Placo:
    name = "placo"

    def __init__(self, s: Setup, pairs: bool, tmp: Path):
        import placo

        flags = 0 if pairs else placo.Flags.ignore_collisions
        self.robot = placo.RobotWrapper(str(s.urdf), flags)
        q = _pin_q(self.robot.model, s)
        self.robot.state.q = q
        self.robot.update_kinematics()
        solver = self.solver = placo.KinematicsSolver(self.robot)
        solver.mask_fbase(False)
        solver.enable_joint_limits(True)
        solver.dt = DT
        for f in FEET:
            t = solver.add_frame_task(f, self.robot.get_T_world_frame(f))
            t.configure(f, "soft", 100.0, 100.0)
        com_target = self.robot.com_world().copy()
        com_target[:2] = s.com_xy
        com = solver.add_com_task(com_target)
        com.configure("com", "soft", 100.0)
        com.mask.set_axises("xy")
        hand = solver.add_position_task(HAND, s.hand_target)
        hand.configure("hand", "soft", 1.0)
        posture = solver.add_joints_task()
        posture.set_joints(s.joint_values())
        posture.configure("posture", "soft", 1e-6)  # 1e-3 leaves the hand 4 mm short (weights act on squares)
        if pairs:
            path = tmp / "placo_pairs.json"
            path.write_text(json.dumps([list(p) for p in s.pairs]))
            self.robot.load_collision_pairs(str(path))
            c = solver.add_avoid_self_collisions_constraint()
            c.configure("self_collisions", "hard")
            c.self_collisions_margin = 0.02
            c.self_collisions_trigger = 0.1
        self.s = s

    def step(self) -> None:
        self.robot.update_kinematics()
        self.solver.solve(True)

    def hand_error(self) -> float:
        self.robot.update_kinematics()
        return float(np.linalg.norm(self.robot.get_T_world_frame(HAND)[:3, 3] - self.s.hand_target))


class Mink:
    name = "mink"

    def __init__(self, s: Setup, pairs: bool):
        import mink
        import mujoco

        text = Path(s.urdf).read_text()
        # keep the fixed links (the soles, the hand tip) as bodies, no visuals
        text = text.replace(
            '<robot name="humanoid">',
            '<robot name="humanoid"><mujoco><compiler '
            'fusestatic="false" discardvisual="true" balanceinertia="true"/></mujoco>',
            1,
        )
        spec = mujoco.MjSpec.from_string(text)
        spec.worldbody.first_body().add_freejoint()
        self.model = model = spec.compile()
        self.mink = mink
        self.config = mink.Configuration(model)
        q = self.config.q.copy()
        q[:3] = s.base_p
        x, y, z, w = matrix_to_quaternion(s.base_R)
        q[3:7] = (w, x, y, z)
        for name, value in s.joint_values().items():
            q[model.jnt_qposadr[model.joint(name).id]] = value
        self.config.update(q)
        feet = [mink.FrameTask(f, "body", position_cost=100.0, orientation_cost=100.0) for f in FEET]
        for t in feet:
            t.set_target_from_configuration(self.config)
        com = mink.ComTask(cost=np.array([100.0, 100.0, 0.0]))
        target = self.config.data.subtree_com[1].copy()
        target[:2] = s.com_xy
        com.set_target(target)
        hand = mink.FrameTask(HAND, "body", position_cost=1.0, orientation_cost=0.0)
        hand.set_target(mink.SE3.from_translation(s.hand_target))
        posture = mink.PostureTask(model, cost=1e-3)
        posture.set_target_from_configuration(self.config)
        self.tasks = [*feet, com, hand, posture]
        self.limits = [mink.ConfigurationLimit(model)]
        if pairs:
            geoms = [(model.body(a).id, model.body(b).id) for a, b in s.pairs]
            by_body: dict[int, list[int]] = {}
            for g in range(model.ngeom):
                by_body.setdefault(int(model.geom_bodyid[g]), []).append(g)
            geom_pairs = [(by_body.get(a, []), by_body.get(b, [])) for a, b in geoms]
            self.limits.append(
                mink.CollisionAvoidanceLimit(
                    model,
                    geom_pairs=geom_pairs,
                    minimum_distance_from_collisions=0.02,
                    collision_detection_distance=0.1,
                )
            )
        self.s = s

    def step(self) -> None:
        v = self.mink.solve_ik(self.config, self.tasks, DT, "daqp", limits=self.limits)
        self.config.integrate_inplace(v, DT)

    def hand_error(self) -> float:
        p = self.config.get_transform_frame_to_world(HAND, "body").translation()
        return float(np.linalg.norm(p - self.s.hand_target))


def make(name: str, s: Setup, pairs: bool, tmp: Path):
    """The set-up of library ``name`` ("actionframes" or one of :data:`PEERS`)."""
    if name == "actionframes":
        return Ours(s, pairs)
    if name == "pink":
        return Pink(s, pairs)
    if name == "placo":
        return Placo(s, pairs, tmp)
    if name == "mink":
        return Mink(s, pairs)
    raise ValueError(name)


__all__ = ["PEERS", "Setup", "available", "make", "standard_urdf", "math"]
