"""Links PyBullet would simulate without inertia get their geometry's; strict mode refuses them."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from real_robots import ROBOTS

from actionframes import Robot, URDFError
from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Sphere
from actionframes.physics import Simulation
from actionframes.physics import pybullet as pb
from actionframes.physics.inertia import geometry_inertia, pybullet_problem
from actionframes.spatial import rpy_to_matrix

BAD = "<inertia ixx='0.001' iyy='0.001' izz='0.01' ixy='0' ixz='0' iyz='0'/>"  # 0.01 > 0.001 + 0.001


def arm(inertia: str, child_joint: str = "revolute") -> str:
    return (
        "<robot name='arm'><link name='base'><inertial><mass value='5'/>"
        "<inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
        "<link name='upper'><inertial><origin xyz='0 0 0.2' rpy='0.3 0 0'/><mass value='2'/>"
        f"{inertia}</inertial><collision><origin xyz='0 0 0.2'/><geometry><box size='0.1 0.2 0.4'/></geometry>"
        "</collision></link>"
        f"<joint name='shoulder' type='{child_joint}'><parent link='base'/><child link='upper'/>"
        "<axis xyz='0 1 0'/><limit lower='-2' upper='2' effort='50' velocity='2'/></joint></robot>"
    )


def load(tmp_path, text: str, **kwargs) -> Robot:
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Robot.from_urdf(path, **kwargs)


@pytest.mark.parametrize(
    "inertia, reason",
    [
        (BAD, "triangle inequality"),
        ("<inertia ixx='-0.01' iyy='0.02' izz='0.02' ixy='0' ixz='0' iyz='0'/>", "negative principal moment"),
        ("<inertia ixx='0' iyy='0' izz='0' ixy='0' ixz='0' iyz='0'/>", "no rotational inertia for its mass"),
        ("<inertia ixx='1e-9' iyy='1e-9' izz='1e-9' ixy='0' ixz='0' iyz='0'/>", "next to no rotational inertia"),
    ],
)
def test_a_link_pybullet_would_zero_gets_the_inertia_of_its_box(tmp_path, capfd, inertia, reason):
    robot = load(tmp_path, arm(inertia))
    m = 2.0
    box = np.sort(m / 12 * np.array([0.2**2 + 0.4**2, 0.1**2 + 0.4**2, 0.1**2 + 0.2**2]))
    with Simulation(robot, floor=False) as sim:
        (repair,) = sim.inertia_repairs
        assert repair.link == "upper" and reason in repair.reason and repair.source == "collision geometry"
        assert np.allclose(repair.repaired, box, rtol=1e-9)
        dyn = pb.getDynamicsInfo(sim.uid, 0, physicsClientId=sim.client)
        assert dyn[0] == pytest.approx(m)  # the mass is kept
        assert np.allclose(np.sort(dyn[2]), box, rtol=1e-6)  # PyBullet simulates the box's inertia
        assert np.allclose(dyn[3], [0, 0, 0.2])  # at the COM as written
        assert not any("Bad inertia" in line for line in sim.pybullet_messages)
        assert "upper" in str(repair) and "2 kg" in str(repair)
    # what PyBullet does with the file as written: no inertia, a warning on the terminal
    capfd.readouterr()
    client = pb.connect(pb.DIRECT)
    try:
        uid = pb.loadURDF(
            str(tmp_path / "arm.urdf"), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
        )
        moments = pb.getDynamicsInfo(uid, 0, physicsClientId=client)[2]
    finally:
        pb.disconnect(client)
    assert max(moments) < m * 1e-6
    if "triangle" in reason or "negative" in reason:
        assert "Bad inertia tensor properties" in capfd.readouterr().out


def test_strict_refuses_naming_the_links(tmp_path):
    robot = load(tmp_path, arm(BAD))
    with pytest.raises(
        URDFError,
        match=r"arm.urdf: PyBullet cannot simulate the inertia of 1 link\(s\) as written: "
        r"'upper' \(2 kg\): principal moments violating the triangle inequality.*"
        r"inertia = \"repair\"",
    ):
        Simulation(robot, floor=False, inertia="strict")
    with pytest.raises(Exception, match=r"inertia must be one of 'repair', 'strict', got 'fix'"):
        Simulation(robot, floor=False, inertia="fix")
    good = load(tmp_path, arm("<inertia ixx='0.02' iyy='0.02' izz='0.01' ixy='0' ixz='0' iyz='0'/>"))
    with Simulation(good, floor=False, inertia="strict") as sim:
        assert sim.inertia_repairs == ()


def test_pybullets_warnings_become_messages_not_terminal_noise(tmp_path, capfd):
    # a link fixed to a fixed base does not move: it is not repaired, PyBullet zeroes it and says so
    robot = load(tmp_path, arm(BAD, child_joint="fixed"))
    capfd.readouterr()
    with Simulation(robot, floor=False) as sim:
        assert sim.inertia_repairs == ()
        assert any(
            line.startswith("b3Warning: Bad inertia tensor properties, setting inertia to zero for link: upper")
            for line in sim.pybullet_messages
        ), sim.pybullet_messages
    printed = capfd.readouterr()
    assert "Bad inertia" not in printed.out + printed.err


def test_geometry_inertia_of_primitives_and_hulls():
    m = 3.0
    I, source = geometry_inertia([Collision(Sphere(0.1))], [None], m)
    assert np.allclose(I, 0.4 * m * 0.01 * np.eye(3)) and source == "collision geometry"
    I, _ = geometry_inertia([Collision(Cylinder(0.1, 0.5))], [None], m)
    assert np.allclose(np.diag(I), [m * (3 * 0.01 + 0.25) / 12] * 2 + [m * 0.01 / 2])
    R = rpy_to_matrix(np.array([0.4, -0.2, 1.1]))  # turned shapes give the turned tensor
    I_box, _ = geometry_inertia([Collision(Box((0.1, 0.2, 0.3)), R, np.array([0.3, 0.0, 0.0]))], [None], m)
    I0, _ = geometry_inertia([Collision(Box((0.1, 0.2, 0.3)))], [None], m)
    assert np.allclose(I_box, R @ I0 @ R.T)
    cube = trimesh.creation.box((0.1, 0.2, 0.3))  # a hull of the same box: the same tensor
    I_hull, _ = geometry_inertia([Collision(Mesh("box.stl"))], [ConvexMesh(np.asarray(cube.vertices))], m)
    assert np.allclose(I_hull, I0, rtol=1e-9)
    # two spheres 1 m apart: the parallel axis theorem about their common centroid
    two = [Collision(Sphere(0.1), p=np.array([-0.5, 0, 0])), Collision(Sphere(0.1), p=np.array([0.5, 0, 0]))]
    I, _ = geometry_inertia(two, [None, None], m)
    assert np.allclose(np.diag(I), [0.4 * m * 0.01, 0.4 * m * 0.01 + m * 0.25, 0.4 * m * 0.01 + m * 0.25])
    I, _ = geometry_inertia([Collision(Capsule(0.1, 0.0))], [None], m)  # a capsule of no length: a sphere
    assert np.allclose(I, 0.4 * m * 0.01 * np.eye(3), rtol=2e-2)
    I, source = geometry_inertia([], [], m)
    assert "no collision geometry" in source and np.allclose(I, I[0, 0] * np.eye(3)) and I[0, 0] > 0
    assert pybullet_problem(m, I) is None and pybullet_problem(0.0, np.zeros((3, 3))) is None


@pytest.mark.real_robot
def test_the_child_size_humanoid_is_simulated_with_inertia_on_every_moving_link():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = Robot.from_urdf(ROBOTS / "icub_description" / "robots" / "icub.urdf", floating_base=True)
    with Simulation(robot) as sim:
        repaired = {r.link for r in sim.inertia_repairs}
        assert {"root_link", "head", "r_upper_leg", "r_lower_leg"} <= repaired
        for body in robot.bodies:
            if body.mass >= 1e-3:
                uid, link = sim.links[body.name]
                moments = pb.getDynamicsInfo(uid, link, physicsClientId=sim.client)[2]
                assert max(moments) >= body.mass * 1e-6, body.name


SCENARIO = """
[robot]
urdf = "arm.urdf"

[simulation]
duration = 0.05
control_rate = 200
physics_rate = 200
{extra}

[[tasks]]
name = "hold"
type = "joint"
joints = ["shoulder"]

[validators]
balance = false
"""


def test_the_report_summary_and_page_list_the_repairs_and_strict_refuses(tmp_path):
    from actionframes.report.html import report_html
    from actionframes.run import runner
    from actionframes.scenario import definition as scenario_mod

    (tmp_path / "arm.urdf").write_text(arm(BAD))
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(extra=""))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = runner.run(scenario_mod.load(path))
    (repair,) = result.report["simulation"]["inertia_repairs"]
    assert repair["link"] == "upper" and "triangle" in repair["reason"] and repair["mass"] == 2.0
    line = "inertia of 1 link(s) taken from their collision geometry"
    assert line in runner.summary(result) and "upper (principal moments violating" in runner.summary(result)
    page = report_html(result)
    assert 'id="physics-model"' in page and line in page
    path.write_text(SCENARIO.format(extra='inertia = "strict"'))
    with pytest.raises(URDFError, match=r"PyBullet cannot simulate the inertia of 1 link\(s\).*'upper'"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runner.run(scenario_mod.load(path))
    path.write_text(SCENARIO.format(extra='inertia = "fix"'))
    with pytest.raises(Exception, match=r"\[simulation\].*'inertia'.*unknown value 'fix'"):
        scenario_mod.load(path)
