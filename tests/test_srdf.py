"""SRDF: named home poses (with the floating root) and collision exclusions, on Talos and the
Panda of example-robot-data and on small files written here."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from real_robots import PANDA_SRDF, PANDA_URDF, TALOS_SRDF, TALOS_URDF

from actionframes import LoadWarning, ParameterError, Robot, URDFError, load_robot
from actionframes.model.placement import lowest_point
from actionframes.model.srdf import parse_srdf
from actionframes.scenario import definition as scenario_mod
from actionframes.spatial import quaternion_to_matrix

ARM = """<robot name="arm">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="lower"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/></joint>
</robot>"""


def srdf_text(states: str = "", exclusions: str = "", virtual: str = "") -> str:
    return f"<robot name='arm'>{virtual}{states}{exclusions}</robot>"


@pytest.fixture
def arm(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM)
    return path


def write(tmp_path, text, name="arm.srdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_talos_half_sitting_is_the_home_pose_and_its_exclusions_are_kept():
    robot = load_robot(TALOS_URDF, floating_base=True, srdf=TALOS_SRDF, home="half_sitting")
    xml = ET.parse(TALOS_SRDF).getroot()
    state = next(el for el in xml.iter("group_state") if el.get("name") == "half_sitting")
    values = {el.get("name"): [float(v) for v in el.get("value").split()] for el in state.iter("joint")}
    assert len(values) == 31  # 30 joints and the floating root
    for joint, value in values.items():
        if joint != "root_joint":
            assert robot.q_home[robot.joint_index(joint)] == value[0], joint
    # the root's x, y and heading are the SRDF's; its height stands the robot, and it is rolled
    # by the 0.0017 rad both ankle rolls (leg_*_6_joint) give the soles, which stand flat
    assert robot.q_home[[0, 1, 4, 5]].tolist() == [0.0] * 4
    assert robot.q_home[3] == pytest.approx(-values["leg_left_6_joint"][0], abs=1e-12) == 0.001708
    assert abs(robot.q_home[2] - values["root_joint"][2]) < 1e-3  # the SRDF's soles-on-floor height, within 1 mm
    assert lowest_point(robot, robot.q_home).z == pytest.approx(0.0, abs=1e-12)
    pairs = [(el.get("link1"), el.get("link2"), el.get("reason")) for el in xml.iter("disable_collisions")]
    assert len(robot.collision_exclusions) == len({tuple(sorted(p[:2])) for p in pairs}) == 459
    for a, b, reason in pairs:
        assert robot.collision_exclusions[tuple(sorted((a, b)))] == reason
    assert all(a < b for a, b in robot.collision_exclusions)
    assert set(robot.collision_exclusions.values()) == {"Adjacent", "Default", "Never"}


def test_panda_default_pose_and_exclusions():
    robot = Robot.from_urdf(PANDA_URDF, srdf=PANDA_SRDF, home="default")
    expected = {
        "panda_finger_joint1": 0.001,
        "panda_joint1": 0,
        "panda_joint2": -0.785398,
        "panda_joint3": 0,
        "panda_joint4": -2.35619,
        "panda_joint5": 0,
        "panda_joint6": 1.5707,
        "panda_joint7": 0.785398,
    }
    for joint, value in expected.items():
        assert robot.q_home[robot.joint_index(joint)] == value
    assert len(robot.collision_exclusions) == 35
    assert robot.collision_exclusions[("panda_link0", "panda_link1")] == "Adjacent"
    assert not robot.floating_base and not robot.placed_standing


def test_no_srdf_no_exclusions(arm):
    assert Robot.from_urdf(arm).collision_exclusions == {}


def test_an_srdf_with_a_home_mapping_keeps_the_mapping(arm, tmp_path):
    srdf = write(
        tmp_path,
        srdf_text(
            "<group_state name='up' group='g'><joint name='shoulder' value='1'/></group_state>",
            "<disable_collisions link1='upper' link2='base' reason='User'/>",
        ),
    )
    robot = Robot.from_urdf(arm, srdf=srdf, home={"shoulder": 0.5})
    assert robot.q_home.tolist() == [0.5, 0.0]
    assert robot.collision_exclusions == {("base", "upper"): "User"}


def test_a_parsed_srdf_is_taken_as_well_as_its_file(arm, tmp_path):
    srdf = write(
        tmp_path,
        srdf_text(
            "<group_state name='up' group='g'><joint name='shoulder' value='1'/></group_state>",
            "<disable_collisions link1='upper' link2='base' reason='User'/>",
        ),
    )
    robot = Robot.from_urdf(arm, srdf=parse_srdf(srdf), home="up")
    assert robot.srdf_path == srdf
    assert robot.q_home.tolist() == [1.0, 0.0]
    assert robot.collision_exclusions == {("base", "upper"): "User"}


def test_the_floating_root_maps_onto_the_base_joints(arm, tmp_path):
    angle = 0.7  # a yaw about z and a tilt: the base keeps the SRDF's orientation
    axis = np.array([0.3, 0.1, 1.0]) / np.linalg.norm([0.3, 0.1, 1.0])
    quat = [*np.sin(angle / 2) * axis, np.cos(angle / 2)]
    value = " ".join(map(str, [1.5, -0.5, 3.0, *quat]))
    srdf = write(
        tmp_path,
        srdf_text(
            f"<group_state name='s' group='g'><joint name='base_free' value='{value}'/>"
            "<joint name='elbow' value='0.3'/></group_state>",
            virtual="<virtual_joint name='base_free' type='floating' parent_frame='world' child_link='base'/>",
        ),
    )
    floating = Robot.from_urdf(arm, floating_base=True, srdf=srdf, home="s")
    kin = floating.kinematics(floating.q_home)
    assert np.allclose(kin.rotation("base"), quaternion_to_matrix(quat), atol=1e-12)
    assert np.allclose(kin.position("base")[:2], [1.5, -0.5], atol=1e-12)
    assert lowest_point(floating, floating.q_home).z == pytest.approx(0.0, abs=1e-12)  # standing
    assert floating.q_home[floating.joint_index("elbow")] == 0.3
    fixed = Robot.from_urdf(arm, srdf=srdf, home="s")  # a fixed base is welded at the root's pose
    kin = fixed.kinematics(fixed.q_home)
    assert np.allclose(kin.position("base"), [1.5, -0.5, 3.0]) and np.allclose(
        kin.rotation("base"), quaternion_to_matrix(quat)
    )
    given = Robot.from_urdf(arm, floating_base=True, srdf=srdf, home="s", base_pose=(0, 0, 2, 0, 0, 0))
    assert np.allclose(given.kinematics(given.q_home).position("base"), [0, 0, 2])  # an explicit pose wins


def test_unknown_names_in_the_srdf_are_skipped_with_a_warning_and_suggestions(arm, tmp_path):
    # Pinocchio and MoveIt skip them (Romeo's half_sitting names toe and eye joints its URDF lacks)
    srdf = write(
        tmp_path,
        srdf_text(
            "<group_state name='s' group='g'><joint name='elbw' value='0.7'/>"
            "<joint name='elbow' value='0.3'/></group_state>"
        ),
    )
    with pytest.warns(
        LoadWarning,
        match=rf"{srdf}: group_state 's' joint 'elbw': unknown joint; did you mean "
        r"'elbow'.*value skipped",
    ):
        robot = Robot.from_urdf(arm, srdf=srdf, home="s")
    assert [w.element for w in robot.load_warnings] == ["group_state 's' joint 'elbw'"]
    assert robot.q_home[robot.joint_index("elbow")] == 0.3  # the rest of the pose is used
    with_fixed = tmp_path / "arm_tip.urdf"
    with_fixed.write_text(
        ARM.replace(
            "</robot>",
            "<link name='tip'/><joint name='tip_mount' type='fixed'>"
            "<parent link='lower'/><child link='tip'/></joint></robot>",
        )
    )
    srdf = write(
        tmp_path, srdf_text("<group_state name='s' group='g'><joint name='tip_mount' value='0'/></group_state>")
    )
    with pytest.warns(LoadWarning, match=rf"{srdf}: group_state 's' joint 'tip_mount': the joint is fixed in the URDF"):
        assert len(Robot.from_urdf(with_fixed, srdf=srdf, home="s").load_warnings) == 1
    srdf = write(
        tmp_path,
        srdf_text(
            exclusions="<disable_collisions link1='upper' link2='lowr' reason='Never'/>"
            "<disable_collisions link1='upper' link2='lower' reason='Adjacent'/>"
        ),
    )
    with pytest.warns(
        LoadWarning,
        match=rf"{srdf}: <disable_collisions> 'lowr'-'upper': unknown link 'lowr'; "
        r"did you mean 'lower'.*entry skipped",
    ):
        robot = Robot.from_urdf(arm, srdf=srdf)
    assert robot.collision_exclusions == {("lower", "upper"): "Adjacent"}
    mimic = tmp_path / "arm_mimic.urdf"
    mimic.write_text(
        ARM.replace(
            "</robot>",
            "<link name='tip'/><joint name='tip' type='revolute'><parent link='lower'/>"
            "<child link='tip'/><axis xyz='0 0 1'/><limit lower='-1' upper='1'/>"
            "<mimic joint='elbow'/></joint></robot>",
        )
    )
    srdf = write(tmp_path, srdf_text("<group_state name='s' group='g'><joint name='tip' value='0.2'/></group_state>"))
    with pytest.warns(LoadWarning, match=r"group_state 's' joint 'tip': the joint mimics 'elbow'.*value kept"):
        robot = Robot.from_urdf(mimic, srdf=srdf, home="s")
    assert robot.q_home[robot.joint_index("tip")] == 0.2


def test_check_names_still_refuses_what_the_urdf_lacks(arm, tmp_path):
    srdf = write(tmp_path, srdf_text("<group_state name='s' group='g'><joint name='elbw' value='0'/></group_state>"))
    with pytest.raises(URDFError, match=rf"{srdf}: group_state 's': unknown joint 'elbw'; did you mean 'elbow'"):
        parse_srdf(srdf).check_names(["base", "upper", "lower"], ["elbow"])


def test_a_missing_group_state_lists_the_valid_ones(arm, tmp_path):
    srdf = write(tmp_path, srdf_text("<group_state name='ready' group='g'/><group_state name='rest' group='g'/>"))
    with pytest.raises(
        URDFError,
        match=rf"{srdf}: no group_state 'ready2'; did you mean 'ready'.*"
        r"\(valid: ready, rest\)",
    ):
        Robot.from_urdf(arm, srdf=srdf, home="ready2")
    with pytest.raises(ParameterError, match="home='ready' names a group_state: give the SRDF"):
        Robot.from_urdf(arm, home="ready")


@pytest.mark.parametrize(
    "state, match",
    [
        ("<joint name='elbow' value='nan'/>", r"group_state 's' joint 'elbow': value must be finite numbers"),
        ("<joint name='elbow' value='0 1'/>", r"group_state 's' joint 'elbow': a joint's value is one number"),
        ("<joint name='root_joint' value='0 0 1'/>", r"joint 'root_joint': a floating root's value is 7 numbers"),
        ("<joint name='root_joint' value='0 0 1 0 0 0 2'/>", r"joint 'root_joint': the quaternion .* is not unit"),
        ("<joint name='shoulder' value='9'/>", r"home value 9.0 of joint 'shoulder' is outside \[-2.0, 2.0\]"),
    ],
)
def test_bad_values_in_a_group_state(arm, tmp_path, state, match):
    srdf = write(tmp_path, srdf_text(f"<group_state name='s' group='g'>{state}</group_state>"))
    with pytest.raises((URDFError, ParameterError), match=match):
        Robot.from_urdf(arm, floating_base=True, srdf=srdf, home="s")


def test_malformed_srdf_files(tmp_path):
    with pytest.raises(URDFError, match="nowhere.srdf: SRDF file not found"):
        parse_srdf(tmp_path / "nowhere.srdf")
    with pytest.raises(URDFError, match="malformed XML"):
        parse_srdf(write(tmp_path, "<robot>"))
    with pytest.raises(URDFError, match="group_state 's' is defined twice"):
        parse_srdf(write(tmp_path, srdf_text("<group_state name='s'/><group_state name='s'/>")))


def test_scenario_keys_srdf_and_home(tmp_path):
    path = tmp_path / "talos.toml"
    path.write_text(f"""[robot]
urdf = "{TALOS_URDF}"
floating_base = true
srdf = "{TALOS_SRDF}"
home = "half_sitting"

[[tasks]]
name = "hand"
type = "position"
body = "arm_left_7_link"
""")
    robot, q0 = scenario_mod.build_robot(scenario_mod.load(path))
    assert len(robot.collision_exclusions) == 459
    assert q0[robot.joint_index("leg_left_4_joint")] == 0.859395  # the knee of half sitting
    assert np.array_equal(q0, robot.q_home)
    path.write_text(path.read_text().replace('home = "half_sitting"', 'home = "half_standing"'))
    with pytest.raises(
        scenario_mod.ScenarioError,
        match=r"\[robot\] key 'home': .*no group_state 'half_standing'; "
        r"did you mean 'half_sitting'",
    ):
        scenario_mod.build_robot(scenario_mod.load(path))
    path.write_text(f'[robot]\nurdf = "{TALOS_URDF}"\nhome = "half_sitting"\n[[tasks]]\nname = "h"\ntype = "com"\n')
    with pytest.raises(scenario_mod.ScenarioError, match=r"\[robot\] key 'home': names a group_state"):
        scenario_mod.load(path)
