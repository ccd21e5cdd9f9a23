"""The PyBullet simulation: state in and out as our q, objects, self-collision filters."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes as af
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.geometry import Box, Collision, Sphere
from actionframes.physics import FLOOR, Gains, Simulation


@pytest.fixture(scope="module")
def humanoid():
    return af.load_robot("humanoid")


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
        assert {("l_thigh", "upper_body"), ("r_thigh", "upper_body"), ("head", "neck_pan_link"),
                ("l_foot", "l_shank"), ("r_forearm", "r_hand")} <= pairs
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
