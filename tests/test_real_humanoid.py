"""Real humanoids in physics: the Unitree G1 (29 joints, 33 kg, STL meshes, package:// URIs,
four small spheres under each foot) and the full-size Talos (50 dofs, 93 kg, mesh feet) of
example-robot-data.

It stands 5 s with every check passing, falls with its motors off (the balance check fails),
falls when the two overlapping pairs at its pelvis are not excluded, and reaches with a hand
while a controller holds its feet and COM. Talos stands 5 s on its mesh soles and falls with
its motors off. Both with the default gains (a stiffness of 24/s): PyBullet's position
control is a velocity constraint solved for whatever torque it takes up to the effort
limit, so the gains need no scaling with mass. Wall times (2-core machine, shared): the
stands 4-12 s each, the reach 6-15 s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from real_robots import G1_URDF, TALOS_URDF

from actionframes.errors import ScenarioError
from actionframes.model.contact_geometry import floor_candidates
from actionframes.model.robot import Robot
from actionframes.physics import FLOOR, Simulation
from actionframes.physics import pybullet as pb
from actionframes.physics.urdf_copy import resolved_collisions
from actionframes.physics.validators import BalanceValidator, CollisionValidator, TrackingValidator
from actionframes.run import runner
from actionframes.scenario import definition as sc
from actionframes.spatial import xyz_euler_to_matrix

FEET = ["left_ankle_roll_link", "right_ankle_roll_link"]
PELVIS_PAIRS = [("left_hip_pitch_link", "pelvis_contour_link"), ("pelvis_contour_link", "right_hip_pitch_link")]


def standing_height(robot: Robot) -> float:
    """The base height [m] at which the robot's lowest collision point touches z = 0."""
    kin = robot.kinematics(robot.q_home)
    low = min(
        float(floor_candidates(col, kin.rotation(b.name), kin.position(b.name))[:, 2].min())
        for b in robot.bodies
        for col in resolved_collisions(robot, b.name)
    )
    return float(robot.q_home[robot.joint_index("base_z")]) - low


@pytest.fixture(scope="module")
def g1() -> Robot:
    robot = Robot.from_urdf(G1_URDF, floating_base=True)  # placed standing, no base height given
    assert standing_height(robot) == pytest.approx(robot.q_home[robot.joint_index("base_z")], abs=1e-9)
    return robot


def tilt(q) -> float:
    """Angle [rad] between the base's z axis and the vertical."""
    return math.acos(float(np.clip(xyz_euler_to_matrix(q[3:6])[2, 2], -1.0, 1.0)))


def stand(robot, seconds, *, motors=True, collide=(), every=4, rate=1000):
    """Hold the home pose for ``seconds`` at ``rate`` [Hz]; the verdicts by name and the final q."""
    validators = [BalanceValidator(), CollisionValidator(), TrackingValidator()]
    with Simulation(robot, time_step=1.0 / rate) as sim:
        sim.reset(robot.q_home)
        sim.keep_colliding(collide)
        if not motors:
            sim.disable_motors()
        for v in validators:
            v.start(sim)
        for k in range(int(round(seconds / sim.time_step))):
            sim.command(robot.q_home)
            sim.step()
            if (k + 1) % every == 0:
                for v in validators:
                    v.update(sim, sim.t)
        return {v.name: v.verdict() for v in validators}, sim.state().q


def test_pybullet_loads_its_meshes_without_phantom_mass(g1):
    with Simulation(g1) as sim:
        assert sorted(sim.light_links) == ["d435_link", "imu_in_pelvis", "imu_in_torso", "mid360_link"]
        masses = [pb.getDynamicsInfo(sim.uid, j, physicsClientId=sim.client)[0] for j in range(-1, sim._n_links)]
        assert sum(masses) == pytest.approx(g1.mass, abs=0.01)  # 4 kg more with PyBullet's 1 kg per link
        assert sim.mass == pytest.approx(g1.mass, abs=1e-9)
        sim.reset(g1.q_home)
        assert sim.closest_distance("right_knee_link", "right_hip_yaw_link") < 0.0  # the meshes are there


def test_stands_five_seconds_with_every_check_passing(g1):
    verdicts, q = stand(g1, 5.0)
    for v in verdicts.values():
        assert v.passed, (v.name, v.failures)
    balance = verdicts["balance"].figures
    assert balance["feet"] == FEET and balance["min_cop_margin"] > 0.03
    assert balance["max_tilt"] < math.radians(0.5) and tilt(q) < math.radians(0.5)
    excluded = verdicts["collisions"].figures["excluded_pairs"]
    assert all(excluded[f"{a}|{b}"] == "Adjacent" for a, b in PELVIS_PAIRS)  # fixed to the pelvis: adjacent
    assert excluded["head_link|torso_link"] == "Rigid"


def test_with_its_motors_off_the_balance_check_fails(g1):
    verdicts, q = stand(g1, 1.5, motors=False)
    assert not verdicts["balance"].passed and verdicts["balance"].figures["fell"]
    assert not verdicts["tracking"].passed  # and the joints did not follow
    assert tilt(q) > math.radians(20.0)


def test_the_overlapping_pelvis_pairs_alone_make_it_fall(g1):
    with Simulation(g1) as sim:
        sim.reset(g1.q_home)
        assert all(sim.closest_distance(a, b) < -0.001 for a, b in PELVIS_PAIRS)  # 1.3 mm deep at the start
    verdicts, q = stand(g1, 3.0, collide=PELVIS_PAIRS)
    collisions = verdicts["collisions"].figures
    assert set(collisions["kept_pairs"]) == {f"{a}|{b}" for a, b in PELVIS_PAIRS}  # asked for: reported
    assert not verdicts["collisions"].passed
    assert tilt(q) > math.radians(3.0)


EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "g1_stand_and_reach.toml"


def test_the_example_reaches_with_a_hand_while_feet_and_com_are_held(g1):
    result = runner.run(sc.load(EXAMPLE))  # its URDF by package:// URI, in the robot-description wheel
    assert result.scenario.robot.urdf == G1_URDF.resolve()
    assert [v.name for v in result.verdicts] == ["balance", "collisions", "tracking", "goals"]
    for v in result.verdicts:
        assert v.passed, (v.name, v.failures)
    tasks = result.report["tasks"]
    assert tasks["reach"]["max_error"] > 0.1 and tasks["reach"]["final_error"] < 0.005  # it did move
    balance = result.verdicts[0].figures
    assert balance["planted"] == FEET and balance["min_cop_margin"] > 0.03
    assert "base_z" not in sc.load(EXAMPLE).robot.initial  # no base height: placed standing
    robot, q0 = sc.build_robot(sc.load(EXAMPLE))
    assert q0[robot.joint_index("base_z")] == pytest.approx(standing_height(g1), abs=1e-9)


def test_the_example_with_motors_off_fails_balance():
    text = (
        EXAMPLE.read_text()
        .replace("duration = 4.0", "duration = 1.0")
        .replace("physics_rate = 1000", "physics_rate = 1000\nmotors = false")
    )
    result = runner.run(sc.parse(text, path=str(EXAMPLE)))
    balance = result.verdicts[0]
    assert balance.name == "balance" and not balance.passed and balance.figures["fell"]
    assert not result.passed


def test_floor_is_named_in_contacts(g1):
    with Simulation(g1) as sim:
        sim.reset(g1.q_home)
        sim.step()
        assert {c.body_b for c in sim.contacts(FLOOR)} == set(FEET)


@pytest.fixture(scope="module")
def talos() -> Robot:
    robot = Robot.from_urdf(TALOS_URDF, floating_base=True)  # placed standing, no base height given
    assert standing_height(robot) == pytest.approx(robot.q_home[robot.joint_index("base_z")], abs=1e-9)
    return robot


def test_talos_stands_five_seconds_on_its_mesh_soles(talos):
    verdicts, q = stand(talos, 5.0, rate=240, every=1)
    for v in verdicts.values():
        assert v.passed, (v.name, v.failures)
    balance = verdicts["balance"].figures
    assert balance["feet"] == ["leg_left_6_link", "leg_right_6_link"] and balance["min_cop_margin"] > 0.03
    assert tilt(q) < math.radians(0.5)
    reasons = verdicts["collisions"].figures["excluded_by_reason"]
    assert reasons["Default"] > 0  # at q = 0 its arms hang into its thighs


def test_talos_with_its_motors_off_fails_balance(talos):
    verdicts, q = stand(talos, 1.5, rate=240, every=1, motors=False)
    assert not verdicts["balance"].passed and tilt(q) > math.radians(20.0)


def test_a_scenario_names_a_urdf_by_package_uri(tmp_path):
    uri = "package://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf"
    s = sc.parse(f'[robot]\nurdf = "{uri}"\nfloating_base = true\n', path=str(tmp_path / "s.toml"))
    assert s.robot.urdf == G1_URDF.resolve()  # found in the Python environment's robot-description wheel
    with pytest.raises(ScenarioError) as info:
        sc.parse('[robot]\nurdf = "package://no_such_pkg/robot.urdf"\n', path=str(tmp_path / "s.toml"))
    message = str(info.value)
    assert "\n" not in message and "[robot] key 'urdf'" in message and "'no_such_pkg' not found" in message


def test_the_command_line_judges_a_real_humanoid_named_by_path(tmp_path, capsys):
    """`actionframes run` on a scenario naming the G1 by file path, no base height: every
    default check passes (exit 0); the same with its motors off fails balance (exit 1)."""
    from actionframes.cli import main

    text = EXAMPLE.read_text().replace(
        'urdf = "package://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf"', f'urdf = "{G1_URDF}"'
    )
    assert str(G1_URDF) in text and "base_" not in text
    path = tmp_path / "g1_by_path.toml"
    path.write_text(text)
    assert main(["run", str(path)]) == 0
    out = capsys.readouterr().out
    assert "balance" in out and "collisions" in out and "tracking" in out
    path.write_text(
        text.replace("duration = 4.0", "duration = 1.0").replace(
            "physics_rate = 1000", "physics_rate = 1000\nmotors = false"
        )
    )
    assert main(["run", str(path)]) == 1
