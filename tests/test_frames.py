"""The reference frame plugins (world, body, support, gaze, com) and resolve_frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.descriptors.frame import Frame
from actionframes.descriptors.frame_resolver import frame_plugin_names, resolve_frame
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.spatial import rot_z, rpy_to_matrix
from actionframes.testing import check_frame, check_plugin_class

FRAMES = {
    "world": [{}],
    "body": [
        {"body": "l_hand"},
        {"body": "r_hand_tip", "position": (0.02, -0.01, 0.03), "rpy": (0.4, -0.3, 1.2)},
        {"body": "upper_body", "rpy": (0.0, 0.0, math.pi)},
    ],
    "support": [
        {},
        {"left": "l_hand", "right": "r_foot"},
        {"feet": ["l_hand", "r_foot", "l_sole"], "heading": ["l_hand", "r_foot"]},
        {"feet": ["r_hand", "l_foot"]},
    ],
    "gaze": [{}, {"position": (0.06, 0.03, 0.02), "rpy": (0.0, 0.1, 0.0)}],
    "com": [{}, {"root": "l_hip_yaw_link"}],
}


def make(robot, name, params):
    return registry.load_frame(name)(robot, **params)


@pytest.mark.parametrize(
    "name,params",
    [(n, p) for n, ps in FRAMES.items() for p in ps],
    ids=[f"{n}-{i}" for n, ps in FRAMES.items() for i in range(len(ps))],
)
def test_frame_jacobians_match_finite_differences(robot, name, params):
    frame = make(robot, name, params)
    report = check_frame(frame, robot, configurations=6, seed=11)
    assert report.passed and report.entries > 0


@pytest.mark.parametrize("name", sorted(FRAMES))
def test_frame_class_contract(name):
    check_plugin_class(registry.load_frame(name), registry.FRAMES)


def test_registered_names():
    assert set(FRAMES) <= set(frame_plugin_names())


def test_world_frame(robot):
    frame = make(robot, "world", {})
    kin = robot.kinematics(robot.random_configuration(0))
    pose, jac = frame.pose(kin), frame.jacobians(kin)
    assert frame.fixed
    np.testing.assert_array_equal(pose.R, np.eye(3))
    np.testing.assert_array_equal(pose.p, np.zeros(3))
    assert jac.JT.shape == jac.JR.shape == (3, robot.dof) and not jac.JT.any() and not jac.JR.any()
    assert repr(frame) == "WorldFrame()"


def test_body_frame_with_offset(robot):
    frame = make(robot, "body", {"body": "r_hand", "position": (0.1, 0.0, -0.02), "rpy": (0.3, 0.2, -0.5)})
    kin = robot.kinematics(robot.random_configuration(4))
    T = kin.transform("r_hand")
    pose = frame.pose(kin)
    np.testing.assert_allclose(pose.R, T[:3, :3] @ rpy_to_matrix((0.3, 0.2, -0.5)), atol=1e-15)
    np.testing.assert_allclose(pose.p, T[:3, :3] @ [0.1, 0.0, -0.02] + T[:3, 3], atol=1e-15)
    jac = frame.jacobians(kin)
    J = kin.jacobian("r_hand", (0.1, 0.0, -0.02))
    np.testing.assert_array_equal(jac.JT, J[:3])
    np.testing.assert_array_equal(jac.JR, J[3:])
    assert not frame.fixed
    assert repr(frame) == "BodyFrame('r_hand', position=(0.1, 0.0, -0.02), rpy=(0.3, 0.2, -0.5))"


def test_body_frame_of_an_object_fixed_in_the_world():
    r = actionframes.load_robot("humanoid")
    r.add_object("cup", parent=None, position=(0.5, 0.1, 0.8))
    r.add_object("ball", free=True, position=(0.4, 0.0, 1.0))
    assert make(r, "body", {"body": "cup"}).fixed
    assert not make(r, "body", {"body": "ball"}).fixed  # it moves with its (uncontrolled) dofs
    assert not make(r, "body", {"body": "l_hand"}).fixed


def test_gaze_frame_is_the_head_frame(robot):
    gaze = make(robot, "gaze", {})
    kin = robot.kinematics(robot.q_home)
    np.testing.assert_array_equal(gaze.pose(kin).R, kin.rotation("head"))
    np.testing.assert_allclose(gaze.pose(kin).R[:, 0], [1.0, 0.0, 0.0], atol=1e-12)  # looks ahead at home
    assert repr(gaze) == "GazeFrame(head='head')"
    with pytest.raises(UnknownNameError, match="parameter 'head' of GazeFrame"):
        make(robot, "gaze", {"head": "hed"})


def test_com_frame(robot):
    kin = robot.kinematics(robot.random_configuration(1))
    com = make(robot, "com", {})
    np.testing.assert_allclose(com.pose(kin).p, kin.com(), atol=1e-14)
    np.testing.assert_array_equal(com.pose(kin).R, np.eye(3))
    np.testing.assert_allclose(com.jacobians(kin).JT, kin.com_jacobian(), atol=1e-14)
    assert not com.jacobians(kin).JR.any()
    leg = make(robot, "com", {"root": "l_hip_yaw_link"})
    bodies = [b for b in robot.subtree("l_hip_yaw_link")]
    np.testing.assert_allclose(leg.pose(kin).p, kin.com(bodies), atol=1e-14)
    np.testing.assert_allclose(leg.jacobians(kin).JT, kin.com_jacobian(bodies), atol=1e-14)
    assert repr(leg) == "ComFrame(root='l_hip_yaw_link')"
    with pytest.raises(ParameterError, match="no body with mass"):
        make(robot, "com", {"root": "l_sole"})


def _q(robot, **joints):
    q = robot.q_home.copy()
    for name, value in joints.items():
        q[robot.joint_index(name)] = value
    return q


def test_support_frame_at_home(robot):
    kin = robot.kinematics(robot.q_home)
    pose = make(robot, "support", {}).pose(kin)
    np.testing.assert_allclose(pose.p, 0.5 * (kin.position("l_sole") + kin.position("r_sole")), atol=1e-15)
    np.testing.assert_allclose(pose.R, np.eye(3), atol=1e-12)


def test_support_heading_is_the_mean_foot_yaw(robot):
    support = make(robot, "support", {})
    kin = robot.kinematics(_q(robot, base_rz=0.3, l_hip_yaw=0.2, r_hip_yaw=-0.1))
    yaw = lambda b: math.atan2(kin.rotation(b)[1, 0], kin.rotation(b)[0, 0])  # noqa: E731
    psi = 0.5 * (yaw("l_sole") + yaw("r_sole"))
    np.testing.assert_allclose(support.pose(kin).R, rot_z(psi), atol=1e-12)
    assert support.pose(kin).R[2, 2] == 1.0  # z stays up whatever the feet do


def test_support_heading_across_the_wrap(robot):
    """Feet at yaw ≈ +3.09 and ≈ −3.14 + 0.1: the mean is near π, not near 0."""
    support = make(robot, "support", {})
    kin = robot.kinematics(_q(robot, base_rz=math.pi - 0.05, l_hip_yaw=0.2, r_hip_yaw=-0.2))
    yl = math.atan2(kin.rotation("l_sole")[1, 0], kin.rotation("l_sole")[0, 0])
    yr = math.atan2(kin.rotation("r_sole")[1, 0], kin.rotation("r_sole")[0, 0])
    assert yl < 0 < yr  # the two headings lie on both sides of the wrap
    R = support.pose(kin).R
    np.testing.assert_allclose(R, rot_z(math.pi - 0.05), atol=1e-12)
    # its Jacobian is the derivative there too, and the heading has no jump as the robot turns
    check_frame(support, robot, configurations=[kin.q])
    previous = None
    for rz in np.linspace(math.pi - 0.2, math.pi, 9):
        R = support.pose(robot.kinematics(_q(robot, base_rz=rz, l_hip_yaw=0.3, r_hip_yaw=-0.3))).R
        if previous is not None:
            assert np.abs(R - previous).max() < 0.03
        previous = R


@pytest.mark.parametrize(
    "params,error,match",
    [
        ({"body": "l_hnd"}, UnknownNameError, r"unknown body 'l_hnd' in parameter 'body' of BodyFrame.*'l_hand'"),
        ({"body": 3.5}, ParameterError, "parameter 'body' must be a body name"),
        ({"body": "head", "position": (1.0, 2.0)}, ParameterError, "parameter 'position' must have 3"),
        ({"body": "head", "rpy": (0.0, float("nan"), 0.0)}, ParameterError, "parameter 'rpy' must be finite"),
    ],
)
def test_body_frame_bad_parameters(robot, params, error, match):
    with pytest.raises(error, match=match):
        make(robot, "body", params)


def test_support_frame_bad_parameters(robot):
    with pytest.raises(ParameterError, match="'left' and 'right' name the same body"):
        make(robot, "support", {"left": "l_sole", "right": "l_sole"})
    with pytest.raises(UnknownNameError, match="parameter 'right' of SupportFrame"):
        make(robot, "support", {"right": "r_sol"})


def test_support_frame_on_any_number_of_feet(robot):
    """feet = [...]: origin at the feet's mean, y axis from the pair's right foot to its left
    one (horizontal), Jacobians against finite differences, the compiled form among them."""
    feet = ["l_sole", "r_sole", "l_hand", "r_hand"]
    frame = make(robot, "support", {"feet": feet, "heading": ["l_hand", "r_hand"]})
    rng = np.random.default_rng(5)
    configurations = []
    for _ in range(4):
        q = robot.q_home + rng.uniform(-0.4, 0.4, robot.dof)
        kin = robot.kinematics(q)
        pose = frame.pose(kin)
        np.testing.assert_allclose(pose.p, np.mean([kin.position(f) for f in feet], axis=0), atol=1e-14)
        d = kin.position("l_hand") - kin.position("r_hand")
        y = np.array([d[0], d[1], 0.0]) / math.hypot(d[0], d[1])
        np.testing.assert_allclose(pose.R[:, 1], y, atol=1e-12)
        np.testing.assert_allclose(pose.R[:, 2], [0.0, 0.0, 1.0], atol=0.0)
        configurations.append(q)
    check_frame(frame, robot, configurations=configurations)
    # two feet: the heading pair defaults to them; left/right keep the soles' own heading
    two = make(robot, "support", {"feet": ["l_sole", "r_sole"]})
    assert two.heading == ("l_sole", "r_sole") and repr(two).startswith("SupportFrame(feet=")
    kin = robot.kinematics(robot.q_home)
    np.testing.assert_allclose(two.pose(kin).p, make(robot, "support", {}).pose(kin).p, atol=1e-15)


@pytest.mark.parametrize(
    "params, match",
    [
        ({"feet": ["l_sole"]}, "two or more"),
        ({"feet": "l_sole"}, "must be a list of body names"),
        ({"feet": ["l_sole", "r_sole", "l_hand"]}, r"heading = \[left, right\]"),
        ({"feet": ["l_sole", "r_sole", "l_hand"], "heading": ["l_sole", "head"]}, "two different bodies of feet"),
        ({"feet": ["l_sole", "r_sole"], "heading": ["l_sole", "l_sole"]}, "two different bodies of feet"),
        ({"feet": ["l_sole", "l_sole"]}, "names a body twice"),
        ({"feet": ["l_sole", "r_sole"], "left": "l_sole"}, "not both"),
        ({"heading": ["l_sole", "r_sole"]}, "goes with 'feet"),
    ],
)
def test_support_frame_bad_feet(robot, params, match):
    with pytest.raises(ParameterError, match=match):
        make(robot, "support", params)


# -- resolve_frame ------------------------------------------------------------------------------
def test_resolve_names(robot):
    names = {s: type(resolve_frame(robot, s)).__name__ for s in ("world", "head", "support", "gaze", "com")}
    assert names == {
        "world": "WorldFrame",
        "head": "BodyFrame",
        "support": "SupportFrame",
        "gaze": "GazeFrame",
        "com": "ComFrame",
    }
    assert type(resolve_frame(robot, None)).__name__ == "WorldFrame"
    assert resolve_frame(robot, "l_hand").body == "l_hand"


def test_resolve_shares_frames_named_by_string(robot):
    assert resolve_frame(robot, "support") is resolve_frame(robot, "support")
    other = actionframes.load_robot("humanoid")
    assert resolve_frame(other, "support") is not resolve_frame(robot, "support")
    assert resolve_frame(other, "support").robot is other


def test_resolve_frame_instances_and_tables(robot):
    frame = make(robot, "body", {"body": "head", "position": (0.05, 0.0, 0.0)})
    assert resolve_frame(robot, frame) is frame
    table = resolve_frame(robot, {"frame": "body", "body": "head", "position": [0.05, 0.0, 0.0]})
    np.testing.assert_array_equal(table.position, frame.position)
    other = actionframes.load_robot("humanoid")
    with pytest.raises(ParameterError, match="is a frame of robot"):
        resolve_frame(other, frame, parameter="reference", owner="PositionTask")


def test_resolve_an_object_added_later():
    r = actionframes.load_robot("humanoid")
    with pytest.raises(UnknownNameError):
        resolve_frame(r, "ball")
    r.add_object("ball", parent=None, position=(1.0, 0.0, 1.0))
    assert resolve_frame(r, "ball").body == "ball"


def test_resolve_errors_list_the_valid_names(robot):
    with pytest.raises(UnknownNameError) as info:
        resolve_frame(robot, "hed", parameter="reference", owner="PositionTask")
    text = str(info.value)
    assert "parameter 'reference' of PositionTask" in text and "'head'" in text
    for plugin in ("support", "gaze", "com"):
        assert plugin in text
    with pytest.raises(ParameterError, match="frame plugin 'body' needs parameters"):
        resolve_frame(robot, "body", parameter="expressed_in")
    with pytest.raises(ParameterError, match="needs a 'frame' key"):
        resolve_frame(robot, {"body": "head"})
    with pytest.raises(UnknownNameError, match="unknown frame plugin 'nope'"):
        resolve_frame(robot, {"frame": "nope"})
    with pytest.raises(ParameterError, match="frame 'body'.*unexpected keyword"):
        resolve_frame(robot, {"frame": "body", "body": "head", "offset": (0, 0, 0)})
    with pytest.raises(ParameterError, match="must name a frame"):
        resolve_frame(robot, 3)


def test_every_parameterless_frame_plugin_resolves_by_name(robot):
    for name in ("world", "support", "gaze", "com"):
        frame = resolve_frame(robot, name)
        assert isinstance(frame, Frame) and frame.robot is robot


def test_shared_frames_do_not_keep_robots_alive():
    import gc
    import weakref

    r = actionframes.load_robot("planar_arm")
    task = registry.load_task("position")(r, effector="tip", reference="link1")
    assert resolve_frame(r, "link1") is task.reference
    ref = weakref.ref(r)
    del r, task
    gc.collect()
    assert ref() is None
