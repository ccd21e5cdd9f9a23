"""The PyBullet simulation: state in and out as our q, objects, self-collision filters."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from real_robots import G1_URDF

import actionframes as af
from actionframes.errors import ParameterError, UnknownNameError, URDFError
from actionframes.model.geometry import Box, Collision, Sphere
from actionframes.physics import FLOOR, Gains, Simulation
from actionframes.physics import pybullet as pb
from actionframes.physics.urdf_copy import NEGLIGIBLE_MASS


def test_reset_and_state_round_trip_q_and_qd(humanoid):
    rng = np.random.default_rng(3)
    with Simulation(humanoid, floor=False) as sim:
        for _ in range(3):
            q = humanoid.random_configuration(rng, margin=0.1)
            qd = rng.normal(size=humanoid.dof)
            sim.reset(q, qd)
            state = sim.state()
            assert state.t == 0.0
            assert state.q == pytest.approx(q, abs=1e-12)
            assert state.qd == pytest.approx(qd, abs=1e-10)


def test_link_frames_and_com_agree_with_our_kinematics(humanoid):
    q = humanoid.random_configuration(np.random.default_rng(4), margin=0.1)
    kin = humanoid.kinematics(q)
    with Simulation(humanoid, floor=False) as sim:
        sim.reset(q)
        for body in humanoid.body_names:
            R, p = sim.link_pose(body)
            assert p == pytest.approx(kin.position(body), abs=1e-9), body
            assert R == pytest.approx(kin.rotation(body), abs=1e-9), body
        assert sim.com() == pytest.approx(kin.com(), abs=1e-9)
        assert sim.mass == pytest.approx(humanoid.mass)


def test_stands_at_home_and_tracks_the_held_pose(humanoid):
    with Simulation(humanoid, time_step=1 / 240) as sim:
        sim.reset(humanoid.q_home)
        for _ in range(240):
            sim.command(humanoid.q_home)
            sim.step()
        assert sim.t == pytest.approx(1.0)
        error = sim.state().q - humanoid.q_home
        assert np.abs(error).max() < 0.01
        feet = {c.body_b for c in sim.contacts(FLOOR)}
        assert feet == {"l_foot", "r_foot"}
        assert all(c.body_a == FLOOR for c in sim.contacts(FLOOR))


def test_default_motors_are_off_so_a_limp_robot_falls(humanoid):
    with Simulation(humanoid, time_step=1 / 240) as sim:
        sim.reset(humanoid.q_home)
        sim.disable_motors()
        sim.step(240)
        assert sim.state().q[humanoid.joint_index("base_z")] < humanoid.q_home[humanoid.joint_index("base_z")] - 0.3


def test_gains_scale_with_the_time_step():
    assert Gains.for_time_step(1 / 1000).position == pytest.approx(0.024)
    assert Gains.for_time_step(1 / 240).position == pytest.approx(0.1)
    assert Gains.for_time_step(0.05, stiffness=100).position == 1.0


def test_adjacent_links_with_shapes_are_excluded_and_nothing_else(humanoid):
    with Simulation(humanoid, floor=False) as sim:
        pairs = set(sim.excluded_pairs)
        # across the shapeless links of the multi-axis hip, neck and wrist joints
        assert {
            ("l_thigh", "upper_body"),
            ("r_thigh", "upper_body"),
            ("head", "neck_pan_link"),
            ("l_foot", "l_shank"),
            ("r_forearm", "r_hand"),
        } <= pairs
        assert set(sim.exclusions.values()) == {"Adjacent"}
        assert not any("upper_body" in p and ("r_hand" in p or "r_forearm" in p) for p in pairs)
        sim.reset(humanoid.q_home)
        sim.step()
        assert sim.contacts() == []  # no self-contact at home once those pairs are filtered


def test_objects_fixed_free_and_held(humanoid):
    robot = af.load_robot("humanoid")
    robot.add_object("table", [Collision(Box((0.4, 0.6, 0.05)))], position=(0.6, 0.0, 0.5))
    robot.add_object("ball", [Collision(Sphere(0.04))], position=(0.35, -0.15, 0.85), free=True)
    robot.add_object("cup", [Collision(Sphere(0.03))], parent="l_hand_tip", position=(0.03, 0.0, 0.0), mass=0.1)
    with Simulation(robot, time_step=1 / 240) as sim:
        sim.reset(robot.q_home)
        assert sim.held == {"cup": "l_hand_tip"}
        assert sim.link_pose("table")[1] == pytest.approx([0.6, 0.0, 0.5])
        q = robot.q_home.copy()
        q[robot.joint_index("ball_x")] = 0.5
        q[robot.joint_index("ball_z")] = 1.0
        sim.command(q)
        assert sim.link_pose("ball")[1] == pytest.approx([0.5, -0.15, 1.0])
        assert sim.state().q[robot.joint_index("ball_x")] == 0.5  # free objects read back as commanded
        q[robot.joint_index("l_shoulder_pitch")] = -0.8
        for _ in range(240):
            sim.command(q)
            sim.step()
        kin = robot.kinematics(sim.state().q)
        assert sim.link_pose("cup")[1] == pytest.approx(kin.position("cup"), abs=5e-3)  # held by the hand
        assert 0.3 < sim.closest_distance("ball", "table") < 0.6


def test_bad_arguments_name_the_parameter(humanoid):
    with pytest.raises(ParameterError, match="time_step"):
        Simulation(humanoid, time_step=0.0)
    with pytest.raises(ParameterError, match="gains"):
        Simulation(humanoid, gains=(0.0, 1.0))
    with Simulation(humanoid, floor=False) as sim:
        with pytest.raises(UnknownNameError, match="r_hand"):
            sim.link_pose("r_hnad")
        with pytest.raises(af.ConfigurationError):
            sim.command(np.zeros(3))


# -- URDFs in the wild: the PyBullet copy and the self-collision exclusions ---------------
INERTIAL = '<inertial><mass value="{m}"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'


def box(size, z=0.0):
    return f'<collision><origin xyz="0 0 {z}"/><geometry><box size="{size} {size} {size}"/></geometry></collision>'


def toy_urdf(tmp_path, upper_shape=None):
    """base - j1 - upper - j2 - lower - j3 - tip, and a sensor fixed to upper (no inertial).

    At q = 0 the lower box sits inside the base box (a non-adjacent overlap) and the
    sensor's box inside the upper one.
    """
    upper_shape = upper_shape or box(0.1, 0.2)
    revolute = (
        '<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="0 0 {z}"/>'
        '<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="5"/></joint>'
    )
    text = f"""<robot name="toy">
      <link name="base">{INERTIAL.format(m=1)}{box(0.2)}</link>
      <link name="upper">{INERTIAL.format(m=1)}{upper_shape}</link>
      <link name="lower">{INERTIAL.format(m=1)}{box(0.1, -0.45)}</link>
      <link name="tip">{INERTIAL.format(m=0)}<collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.02"/></geometry></collision></link>
      <link name="sensor">{box(0.03)}</link>
      {revolute.format(n="j1", p="base", c="upper", z=0.1)}
      {revolute.format(n="j2", p="upper", c="lower", z=0.4)}
      {revolute.format(n="j3", p="lower", c="tip", z=0.0)}
      <joint name="fix" type="fixed"><parent link="upper"/><child link="sensor"/><origin xyz="0 0 0.2"/></joint>
    </robot>"""
    path = tmp_path / "toy.urdf"
    path.write_text(text)
    return af.load_robot(path, floating_base=True)


def test_links_without_mass_get_a_negligible_one(tmp_path):
    robot = toy_urdf(tmp_path)
    with Simulation(robot, floor=False) as sim:
        assert sorted(sim.light_links) == ["sensor", "tip"]  # no <inertial>; zero mass on a moving link
        raw = [pb.getDynamicsInfo(sim.uid, j, physicsClientId=sim.client)[0] for j in range(-1, sim._n_links)]
        assert sum(raw) == pytest.approx(3.0 + 2 * NEGLIGIBLE_MASS)  # PyBullet would give the sensor 1 kg
        assert sim.mass == pytest.approx(3.0)


def test_exclusions_are_adjacent_rigid_listed_and_overlapping_at_the_start(tmp_path):
    robot = toy_urdf(tmp_path)
    robot.collision_exclusions = {("base", "tip"): "Never"}
    with Simulation(robot, floor=False) as sim:
        before = dict(sim.exclusions)
        sim.reset(robot.q_home)
        assert before == {
            ("base", "upper"): "Adjacent",
            ("lower", "upper"): "Adjacent",
            ("lower", "tip"): "Adjacent",
            ("base", "sensor"): "Adjacent",
            ("lower", "sensor"): "Adjacent",  # the sensor is upper's
            ("sensor", "upper"): "Rigid",
            ("base", "tip"): "SRDF: Never",
        }
        assert sim.exclusions == {**before, ("base", "lower"): "Default"}
        assert sim.closest_distance("base", "lower") < 0.0 and sim.closest_distance("sensor", "upper") < 0.0
        sim.step()
        assert sim.contacts() == []


def test_a_pair_asked_for_collides_and_is_reported(tmp_path):
    robot = toy_urdf(tmp_path)
    with Simulation(robot, floor=False) as sim:
        sim.reset(robot.q_home)
        kept = sim.keep_colliding([("lower", "base"), ("upper", "lower")])
        assert kept == {
            ("base", "lower"): "Default",
            ("lower", "upper"): "Adjacent (PyBullet: parent and child, still excluded)",
        }
        assert ("base", "lower") not in sim.exclusions and sim.kept_pairs == kept
        sim.step()
        assert {(c.body_a, c.body_b) for c in sim.contacts()} <= {("base", "lower"), ("lower", "base")}
        assert sim.contacts()


def test_meshes_are_found_wherever_the_urdf_names_them(tmp_path):
    (tmp_path / "meshes").mkdir()
    stl = G1_URDF.parent.parent / "meshes" / "left_knee_link.STL"
    shutil.copy(stl, tmp_path / "meshes" / "knee.stl")
    robot = toy_urdf(tmp_path, '<collision><geometry><mesh filename="meshes/knee.stl"/></geometry></collision>')
    with Simulation(robot, floor=False) as sim:  # PyBullet loads a copy elsewhere: the path must be absolute
        sim.reset(robot.q_home)
        assert -0.5 < sim.closest_distance("upper", "base") < 0.5


@pytest.mark.parametrize("uri, where", [("meshes/none.stl", "looked at"), ("package://nopkg/none.stl", "looked in")])
def test_a_missing_mesh_names_the_mesh_the_link_and_where_it_looked(tmp_path, uri, where):
    with pytest.raises(URDFError) as info:  # at load already: the loader resolves every mesh
        Simulation(
            toy_urdf(tmp_path, f'<collision><geometry><mesh filename="{uri}"/></geometry></collision>'), floor=False
        )
    message = str(info.value)
    assert uri in message and "link 'upper'" in message and where in message


def test_motor_forces_are_the_effort_limits_or_what_holding_the_robot_takes(tmp_path):
    robot = toy_urdf(tmp_path)
    with Simulation(robot, floor=False) as sim:
        assert sim.max_forces.tolist() == [10.0, 10.0, 10.0]  # the URDF's effort limits
    path = tmp_path / "toy.urdf"
    path.write_text(path.read_text().replace(' effort="10"', ""))
    robot = af.load_robot(path, floating_base=True)
    with Simulation(robot, floor=False) as sim:
        # twice the 3 kg robot's weight at the farthest centre of mass each joint moves:
        # j1 (z = 0.1) moves lower's (z = 0.5), j2 and j3 (z = 0.5) only massless or on-axis ones
        assert sim.max_forces == pytest.approx([2 * 3 * 9.81 * 0.4, 2 * 3 * 9.81 * 0.05, 2 * 3 * 9.81 * 0.05])


def test_without_visuals_the_same_robot_is_simulated_showing_its_collision_shapes():
    # visuals cost most of a large robot's loading (a 61-dof humanoid: 1.7 of 1.8 s) and no physics
    robot = af.load_robot(G1_URDF, floating_base=True)
    finals = []
    for visuals in (True, False):
        with Simulation(robot, visuals=visuals) as sim:
            shown = {v[4] for v in pb.getVisualShapeData(sim.uid, physicsClientId=sim.client) if v[4]}
            colliding = {
                c[4]
                for j in range(-1, pb.getNumJoints(sim.uid, physicsClientId=sim.client))
                for c in pb.getCollisionShapeData(sim.uid, j, physicsClientId=sim.client)
                if c[4]
            }
            assert (shown <= colliding) != visuals  # without its own, PyBullet shows the collision shapes
            sim.reset(robot.q_home)
            sim.step(200)
            finals.append(sim.state().q)
    assert np.array_equal(finals[0], finals[1])
