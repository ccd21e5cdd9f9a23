"""The shipped URDF files are standard URDF: independent parsers read every shape.

urdfdom (through Pinocchio) and MuJoCo's compiler read the files; our loader reads each
cylinder-and-two-spheres capsule back as one Capsule, with the same shapes as before.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from actionframes import Robot, robots
from actionframes.model.geometry import Box, Capsule, Sphere
from actionframes.model.urdf import parse_urdf

pin = pytest.importorskip("pinocchio")
mujoco = pytest.importorskip("mujoco")

STANDARD_SHAPES = {"box", "cylinder", "sphere", "mesh"}
SHIPPED = ["humanoid", "planar_arm"]


def _elements(path: Path, kind: str) -> list[ET.Element]:
    return list(ET.parse(path).getroot().iter(kind))


def _urdfdom(path: Path, capfd) -> tuple[int, int, str]:
    """Collision and visual geometries urdfdom builds, and what it printed (its errors go to
    the C++ stderr, hence capfd)."""
    model = pin.buildModelFromUrdf(str(path))
    collision = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION)
    visual = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL)
    out, err = capfd.readouterr()
    return collision.ngeoms, visual.ngeoms, out + err


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shape_is_a_standard_urdf_shape(name):
    path = robots.get(name).urdf
    for element in _elements(path, "geometry"):
        assert element[0].tag in STANDARD_SHAPES, f"{path.name}: <{element[0].tag}>"


@pytest.mark.parametrize("name", SHIPPED)
def test_urdfdom_reads_every_collision_and_visual_element(name, capfd):
    path = robots.get(name).urdf
    collisions, visuals, printed = _urdfdom(path, capfd)
    assert "Error" not in printed, printed
    assert collisions == len(_elements(path, "collision"))
    assert visuals == len(_elements(path, "visual"))


def test_humanoid_has_38_collision_elements_for_its_16_shapes():
    path = robots.get("humanoid").urdf
    assert len(_elements(path, "collision")) == 38  # 11 capsules as 3 elements, 5 others
    assert sum(len(link.collisions) for link in parse_urdf(path).links) == 16


def test_the_urdfdom_check_fails_on_a_pybullet_capsule(tmp_path, capfd):
    path = tmp_path / "capsule.urdf"
    path.write_text("""<robot name="c"><link name="a"><collision><geometry>
        <capsule radius="0.1" length="0.3"/></geometry></collision></link></robot>""")
    collisions, _, printed = _urdfdom(path, capfd)
    assert collisions == 0 and "Error" in printed


@pytest.mark.parametrize("name", SHIPPED)
def test_mujoco_compiles_every_collision_shape(name):
    path = robots.get(name).urdf
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.ngeom == len(_elements(path, "collision"))
    kinds = {int(t) for t in model.geom_type}
    assert kinds <= {int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_SPHERE),
                     int(mujoco.mjtGeom.mjGEOM_CYLINDER)}  # fmt: skip


def test_humanoid_masses_agree_with_urdfdom():
    path = robots.get("humanoid").urdf
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    ours = sum(link.inertial.mass for link in parse_urdf(path).links)
    assert sum(inertia.mass for inertia in model.inertias) == pytest.approx(ours, rel=1e-12)


def test_our_loader_reads_the_limbs_as_capsules():
    links = {link.name: link for link in parse_urdf(robots.get("humanoid").urdf).links}
    for name in ("l_thigh", "r_shank", "l_upper_arm", "r_forearm", "l_hand", "neck_pan_link"):
        (collision,) = links[name].collisions
        assert isinstance(collision.shape, Capsule), name
        assert np.allclose(collision.R, np.eye(3))
    assert links["l_thigh"].collisions[0].shape == Capsule(0.055, 0.27)
    assert [type(c.shape) for c in links["upper_body"].collisions] == [Box, Box]
    assert [type(c.shape) for c in links["head"].collisions] == [Sphere]
    arm = {link.name: link for link in parse_urdf(robots.get("planar_arm").urdf).links}
    (link1,) = arm["link1"].collisions
    assert link1.shape == Capsule(0.03, 0.4)
    assert np.allclose(link1.R[:, 2], [1, 0, 0]) and np.allclose(link1.p, [0.2, 0, 0])


@pytest.mark.parametrize("name", SHIPPED)
def test_forward_kinematics_agree_with_pinocchio(name):
    """Every body frame at random joint angles, against Pinocchio reading the same file."""
    path = str(robots.get(name).urdf)
    model = pin.buildModelFromUrdf(path)  # fixed base: the root at the origin
    data = model.createData()
    robot = Robot.from_urdf(path)
    order = [robot.joint_names.index(model.names[j]) for j in range(1, model.njoints)]
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = robot.random_configuration(rng)
        pin.framesForwardKinematics(model, data, q[order])
        kin = robot.kinematics(q)
        for body in robot.body_names:
            placement = data.oMf[model.getFrameId(body, pin.FrameType.BODY)]
            assert np.allclose(kin.position(body), placement.translation, atol=1e-12), body
            assert np.allclose(kin.rotation(body), placement.rotation, atol=1e-12), body
