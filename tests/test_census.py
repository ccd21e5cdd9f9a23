"""Every robot of the example-robot-data collection: what Pinocchio builds, we load, with
Pinocchio's forward kinematics, and PyBullet is given the collision geometry we use.

The collision check compares, per link, PyBullet's axis-aligned box (``getAABB``) with ours at
the same random configuration: PyBullet's box must hold our geometry's exact box (to within
:data:`INNER_TOLERANCE`) and lie inside ours loosened the way Bullet loosens it: each
shape's own box, a hull's grown by twice the collision :data:`MARGIN`, turned into the
link's inertial frame (PyBullet's link frame), the union grown by the margin and turned into
the world (to within :data:`OUTER_TOLERANCE`). A mesh read with another up axis, unit or
scale moves the box outside that sandwich.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from real_robots import ROBOTS

from actionframes import ParameterError, Robot
from actionframes.model.geometry import Box, Capsule, Cylinder, Mesh, Sphere
from actionframes.model.meshes import body_hull
from actionframes.physics import Simulation
from actionframes.physics import pybullet as pb
from actionframes.spatial import quaternion_to_matrix

URDFS = sorted(ROBOTS.glob("**/*.urdf"))
#: The collection's files Pinocchio refuses, and why (checked: they must stay refused).
PINOCCHIO_REFUSES = {"ur_description/urdf/ur3.urdf": "no name given for the robot"}
#: The files PyBullet cannot simulate, and why (checked: Simulation must refuse them so).
PYBULLET_REFUSES = {"tiago_description/robots/tiago_dual.urdf": "returns no state for a body of more than 128 links"}
#: How far [m] our exact box may stick out of PyBullet's (float32 meshes, rounding).
INNER_TOLERANCE = 2e-4
#: PyBullet's collision margin of URDF shapes [m] (``gUrdfDefaultCollisionMargin``).
MARGIN = 1e-3
#: How far [m] PyBullet's box may stick out of ours loosened: the margins of boxes and
#: cylinders, which Bullet adds in more places than modelled here (≤ 5.2 mm seen).
OUTER_TOLERANCE = 6e-3

pytestmark = [pytest.mark.slow, pytest.mark.real_robot]


def _name(path: Path) -> str:
    return path.relative_to(ROBOTS).as_posix()


def _load(path: Path) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # load warnings are allowed (and collected on the robot)
        return Robot.from_urdf(path)


def test_the_census_covers_the_whole_collection():
    assert len(URDFS) >= 69
    names = {_name(p) for p in URDFS}
    assert set(PINOCCHIO_REFUSES) <= names and set(PYBULLET_REFUSES) <= names


def _pinocchio_q(model, robot: Robot, q: np.ndarray) -> np.ndarray:
    """Our q as Pinocchio's (continuous joints are cos, sin there)."""
    out = pin.neutral(model)
    for j in range(1, model.njoints):
        name, joint = model.names[j], model.joints[j]
        value = q[robot.joint_index(name)]
        if joint.nq == 1:
            out[joint.idx_q] = value
        elif joint.nq == 2:  # revolute unbounded
            out[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            raise AssertionError(f"unexpected Pinocchio joint {name!r} with nq={joint.nq}")
    return out


@pytest.mark.parametrize("path", URDFS, ids=_name)
def test_we_load_what_pinocchio_builds_with_its_kinematics(path):
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        assert _name(path) in PINOCCHIO_REFUSES, f"Pinocchio refuses {_name(path)}: {exc}"
        return
    assert _name(path) not in PINOCCHIO_REFUSES, "Pinocchio builds it now: take it off the list"
    robot = _load(path)
    assert all(w.file == str(path) for w in robot.load_warnings)
    data = model.createData()
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY and f.name in robot.body_names]
    assert len(bodies) == len(robot.bodies)  # every link is compared
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = robot.random_configuration(rng)
        pin.framesForwardKinematics(model, data, _pinocchio_q(model, robot, q))
        kin = robot.kinematics(q)
        for frame in bodies:
            M = data.oMf[model.getFrameId(frame.name, pin.FrameType.BODY)]
            b = robot.body_index(frame.name)
            assert np.allclose(kin.position(b), M.translation, rtol=0, atol=1e-9), frame.name
            assert np.allclose(kin.rotation(b), M.rotation, rtol=0, atol=1e-9), frame.name


def _exact_box(robot: Robot, body, R: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for col in body.collisions:
        Rs, ps, shape = R @ col.R, p + R @ col.p, col.shape
        if isinstance(shape, Mesh):
            v = body_hull(robot, body.name, shape).vertices @ Rs.T + ps
            a, b = v.min(0), v.max(0)
        else:
            axis = Rs[:, 2]
            if isinstance(shape, Box):
                e = np.abs(Rs) @ (0.5 * np.array(shape.size))
            elif isinstance(shape, Sphere):
                e = np.full(3, shape.radius)
            elif isinstance(shape, Capsule):
                e = np.abs(axis) * shape.length / 2 + shape.radius
            else:
                assert isinstance(shape, Cylinder)
                e = np.abs(axis) * shape.length / 2 + shape.radius * np.sqrt(np.clip(1 - axis * axis, 0, 1))
            a, b = ps - e, ps + e
        lo, hi = np.minimum(lo, a), np.maximum(hi, b)
    return lo, hi


def _local_box(robot: Robot, body, col) -> tuple[np.ndarray, np.ndarray, bool]:
    """Centre, half extents of a shape's own box, and whether it is a sphere (turns freely)."""
    s = col.shape
    if isinstance(s, Box):
        return np.zeros(3), 0.5 * np.array(s.size), False
    if isinstance(s, Sphere):
        return np.zeros(3), np.full(3, s.radius), True
    if isinstance(s, Cylinder):
        return np.zeros(3), np.array([s.radius, s.radius, s.length / 2]), False
    if isinstance(s, Capsule):
        return np.zeros(3), np.array([s.radius, s.radius, s.length / 2 + s.radius]), False
    v = body_hull(robot, body.name, s).vertices  # a hull's box has the margin twice (Bullet's caching shape)
    return 0.5 * (v.max(0) + v.min(0)), 0.5 * (v.max(0) - v.min(0)) + 2 * MARGIN, False


def _loose_box(robot: Robot, body, R, p, loc, Rloc) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for col in body.collisions:
        centre, half, sphere = _local_box(robot, body, col)
        Rc, pc = Rloc.T @ col.R, Rloc.T @ (col.p - loc)
        c = Rc @ centre + pc
        h = half if sphere else np.abs(Rc) @ half
        lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
    Rw, pw = R @ Rloc, p + R @ loc
    c, h = Rw @ (0.5 * (lo + hi)) + pw, np.abs(Rw) @ (0.5 * (hi - lo) + MARGIN)
    return c - h, c + h


@pytest.mark.parametrize("path", [p for p in URDFS if _name(p) not in PINOCCHIO_REFUSES], ids=_name)
def test_pybullet_collides_the_geometry_we_use(path):
    robot = _load(path)
    if _name(path) in PYBULLET_REFUSES:
        with pytest.raises(ParameterError, match=PYBULLET_REFUSES[_name(path)]):
            Simulation(robot, floor=False, self_collision=False, visuals=False)
        return
    q = robot.random_configuration(np.random.default_rng(3))
    # (without the visual meshes, as the physics check loads a robot: they are for pictures only)
    with Simulation(robot, floor=False, self_collision=False, gravity=0.0, visuals=False) as sim:
        sim.reset(q)
        kin = robot.kinematics(q)
        compared = 0
        for body in robot.bodies:
            if not body.collisions:
                continue
            uid, link = sim.links[body.name]
            dyn = pb.getDynamicsInfo(uid, link, physicsClientId=sim.client)
            loc, Rloc = np.array(dyn[3]), quaternion_to_matrix(dyn[4])
            R, p = kin.rotation(body.index), kin.position(body.index)
            low, high = (np.array(v) for v in pb.getAABB(uid, link, physicsClientId=sim.client))
            exact_lo, exact_hi = _exact_box(robot, body, R, p)
            loose_lo, loose_hi = _loose_box(robot, body, R, p, loc, Rloc)
            where = f"{_name(path)} link {body.name!r}: PyBullet's box {low.round(4)}..{high.round(4)}"
            assert np.all(low <= exact_lo + INNER_TOLERANCE) and np.all(high >= exact_hi - INNER_TOLERANCE), (
                f"{where} misses part of ours {exact_lo.round(4)}..{exact_hi.round(4)}"
            )
            assert np.all(low >= loose_lo - OUTER_TOLERANCE) and np.all(high <= loose_hi + OUTER_TOLERANCE), (
                f"{where} is larger than ours loosened {loose_lo.round(4)}..{loose_hi.round(4)}"
            )
            compared += 1
        assert compared == sum(bool(b.collisions) for b in robot.bodies)
