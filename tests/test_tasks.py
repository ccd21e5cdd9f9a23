"""The task descriptor plugins: Jacobians vs finite differences of their own error, known
answers, continuity of the angle errors, parameter validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.spatial import matrix_to_xyz_euler, polar_basis, rotation_vector, xyz_euler_to_matrix
from actionframes.testing import check_plugin_class, check_task_jacobian

NAMES = ("position", "euler", "polar", "inclination", "com", "joint", "linear_momentum", "angular_momentum", "pose")

#: (task, parameters): moving references (hand in head coordinates, hand relative to
#: hand), third frames, derived frames, offsets, subtrees
CASES = [
    ("position", {"effector": "l_hand_tip"}),
    ("position", {"effector": "r_hand", "point": (0.08, 0.0, -0.01), "reference": "head", "components": "yz"}),
    ("position", {"effector": "l_hand", "reference": "r_hand"}),
    ("position", {"effector": "l_hand", "reference": "r_hand", "expressed_in": "head", "components": "zx"}),
    ("position", {"effector": "l_hand", "reference": "head", "expressed_in": "world"}),
    ("position", {"effector": "head", "reference": "support", "expressed_in": "gaze"}),
    ("position", {"effector": "r_sole", "reference": "com", "expressed_in": "support", "components": "y"}),
    (
        "position",
        {
            "effector": "l_hand",
            "reference": {"frame": "body", "body": "r_hand", "position": (0.1, 0, 0), "rpy": (0.2, 0.3, -0.4)},
        },
    ),
    ("euler", {"effector": "l_hand"}),
    ("euler", {"effector": "l_hand", "reference": "r_hand"}),
    ("euler", {"effector": "head", "reference": "support"}),
    ("euler", {"effector": "r_hand", "reference": "gaze"}),
    ("euler", {"effector": "l_hand", "reference": "r_hand", "expressed_in": "head"}),
    ("euler", {"effector": "l_hand", "expressed_in": "l_hand"}),
    ("euler", {"effector": "head", "reference": "world", "expressed_in": "support"}),
    ("polar", {"effector": "l_hand", "axis": "x", "reference": "head"}),
    ("polar", {"effector": "r_hand", "axis": (0.0, 1.0, 1.0)}),
    ("polar", {"effector": "upper_body", "axis": "z", "reference": "support"}),
    ("polar", {"effector": "l_hand", "axis": "x", "reference": "world", "expressed_in": "head"}),
    ("inclination", {"effector": "upper_body"}),
    ("inclination", {"effector": "l_hand", "axis": "x", "reference": "head", "reference_axis": "y"}),
    ("inclination", {"effector": "head", "axis": "x", "reference": "r_hand", "reference_axis": (1.0, 1.0, 0.0)}),
    ("com", {}),
    ("com", {"components": "xy", "reference": "support"}),
    ("com", {"root": "l_shoulder_pitch_link", "reference": "upper_body", "expressed_in": "head"}),
    ("com", {"root": "r_hip_yaw_link", "reference": "r_sole", "components": "z"}),
    ("joint", {"joints": "head_pan"}),
    ("joint", {"joints": ["l_knee", "base_rz", "r_elbow"]}),
    ("linear_momentum", {}),
    ("linear_momentum", {"root": "l_hip_yaw_link", "components": "zx", "expressed_in": "head"}),
    ("angular_momentum", {}),
    ("angular_momentum", {"root": "r_shoulder_pitch_link", "components": "y", "expressed_in": "support"}),
    ("pose", {"effector": "l_sole"}),
    ("pose", {"effector": "l_hand", "point": (0.1, 0.0, 0.0), "reference": "r_hand"}),
    ("pose", {"effector": "r_hand_tip", "reference": "support"}),
]


def _id(case):
    name, params = case
    text = ",".join(f"{k}={v['frame'] if isinstance(v, dict) else v}" for k, v in params.items())
    return f"{name}({text})"


def make(robot, name, **params):
    return registry.load_task(name)(robot, **params)


@pytest.mark.parametrize("case", CASES, ids=[_id(c) for c in CASES])
def test_jacobian_matches_finite_differences_of_the_error(robot, case):
    name, params = case
    task = make(robot, name, **params)
    report = check_task_jacobian(task, robot, configurations=5, seed=2024)
    assert report.passed and report.entries > 0


@pytest.mark.parametrize("name", NAMES)
def test_task_class_contract(name):
    check_plugin_class(registry.load_task(name), registry.TASKS)


def test_the_paper_descriptors_are_registered():
    assert set(NAMES) <= set(registry.available(registry.TASKS))


# -- known answers ------------------------------------------------------------------------------
def test_planar_arm_tip_position_and_angle():
    arm = actionframes.load_robot("planar_arm")
    l1, l2, l3 = 0.4, 0.3, 0.2
    position = make(arm, "position", effector="tip", components="xy")
    angle = make(arm, "euler", effector="tip")
    for q in ([0.4, 0.8, 0.8], [-1.2, 2.0, 0.3], [2.9, 1.0, 1.5]):
        kin = arm.kinematics(q)
        a1, a12, a123 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
        x = [
            l1 * math.cos(a1) + l2 * math.cos(a12) + l3 * math.cos(a123),
            l1 * math.sin(a1) + l2 * math.sin(a12) + l3 * math.sin(a123),
        ]
        J = [
            [
                -l1 * math.sin(a1) - l2 * math.sin(a12) - l3 * math.sin(a123),
                -l2 * math.sin(a12) - l3 * math.sin(a123),
                -l3 * math.sin(a123),
            ],
            [
                l1 * math.cos(a1) + l2 * math.cos(a12) + l3 * math.cos(a123),
                l2 * math.cos(a12) + l3 * math.cos(a123),
                l3 * math.cos(a123),
            ],
        ]
        np.testing.assert_allclose(position.value(kin), x, atol=1e-14)
        np.testing.assert_allclose(position.jacobian(kin), J, atol=1e-14)
        wrapped = math.atan2(math.sin(a123), math.cos(a123))
        np.testing.assert_allclose(angle.value(kin), [0.0, 0.0, wrapped], atol=1e-14)
        np.testing.assert_allclose(angle.jacobian(kin), [[0, 0, 0], [0, 0, 0], [1, 1, 1]], atol=1e-15)
        incl = make(arm, "inclination", effector="tip", axis="x", reference_axis="x")
        assert incl.value(kin)[0] == pytest.approx(abs(wrapped), abs=1e-12)


def test_gaze_task_is_zero_for_an_object_on_the_gaze_axis():
    r = actionframes.load_robot("humanoid")
    kin = r.kinematics(r.q_home)
    head_R, head_p = kin.rotation("head"), kin.position("head")
    r.add_object("ball", parent=None, position=head_p + 0.8 * head_R[:, 0])
    r.add_object("cup", parent=None, position=head_p + 0.8 * head_R[:, 0] + 0.1 * head_R[:, 2])
    kin = r.kinematics(r.q_home)
    for reference in ("head", "gaze"):
        gaze = make(r, "position", effector="ball", reference=reference, components="yz", target=(0.0, 0.0))
        np.testing.assert_allclose(gaze.value(kin), [0.0, 0.0], atol=1e-14)
        np.testing.assert_allclose(gaze.error(gaze.target, gaze.value(kin)), [0.0, 0.0], atol=1e-14)
        distance = make(r, "position", effector="ball", reference=reference, components="x")
        assert distance.value(kin)[0] == pytest.approx(0.8, abs=1e-14)
        off = make(r, "position", effector="cup", reference=reference, components="yz")
        np.testing.assert_allclose(off.value(kin), [0.0, 0.1], atol=1e-14)
    # the object is fixed, so only the robot's joints move it in head coordinates
    J = make(r, "position", effector="ball", reference="head", components="yz").jacobian(kin)
    assert np.abs(J[:, r.joint_index("head_pan")]).max() > 0.5
    assert check_task_jacobian(make(r, "position", effector="ball", reference="head", components="yz"), r).passed


def test_left_hand_in_right_hand_coordinates(robot):
    for seed in range(3):
        kin = robot.kinematics(robot.random_configuration(seed))
        Rr, pr = kin.rotation("r_hand"), kin.position("r_hand")
        Rl, pl = kin.rotation("l_hand"), kin.position("l_hand")
        rel = make(robot, "position", effector="l_hand", reference="r_hand")
        np.testing.assert_allclose(rel.value(kin), Rr.T @ (pl - pr), atol=1e-14)
        pose = make(robot, "pose", effector="l_hand", reference="r_hand")
        np.testing.assert_allclose(pose.value(kin)[:3], Rr.T @ (pl - pr), atol=1e-14)
        np.testing.assert_allclose(xyz_euler_to_matrix(pose.value(kin)[3:]), Rr.T @ Rl, atol=1e-14)
        # expressed in the head instead: the same vector, other axes
        in_head = make(robot, "position", effector="l_hand", reference="r_hand", expressed_in="head")
        np.testing.assert_allclose(in_head.value(kin), kin.rotation("head").T @ (pl - pr), atol=1e-14)


def test_euler_of_the_root_body_are_the_base_joints(robot):
    task = make(robot, "euler", effector="upper_body")
    q = robot.q_home.copy()
    q[3:6] = (0.3, -0.5, 2.0)
    np.testing.assert_allclose(task.value(robot.kinematics(q)), q[3:6], atol=1e-14)


def test_polar_and_inclination_values(robot):
    q = robot.q_home.copy()
    q[3:6] = (0.0, 0.4, 0.0)  # the trunk pitched forward by 0.4 rad about y
    kin = robot.kinematics(q)
    polar = make(robot, "polar", effector="upper_body", axis="z")
    np.testing.assert_allclose(polar.value(kin), [0.4, 0.0], atol=1e-14)
    incl = make(robot, "inclination", effector="upper_body")
    assert incl.value(kin)[0] == pytest.approx(0.4, abs=1e-14)
    q[3:6] = (0.0, 0.0, 0.0)
    assert make(robot, "inclination", effector="upper_body", axis="-z").value(robot.kinematics(q))[0] == pytest.approx(
        math.pi, abs=1e-14
    )
    # any direction: θ, φ of the axis in reference coordinates
    kin = robot.kinematics(robot.random_configuration(5))
    polar = make(robot, "polar", effector="l_hand", axis="x", reference="head")
    u = kin.rotation("head").T @ kin.rotation("l_hand")[:, 0]
    np.testing.assert_allclose(polar_basis(*polar.value(kin))[0], u, atol=1e-14)


def test_rotation_tasks_expressed_in_another_frame(robot):
    """euler: the same relative rotation written in F's axes (M = A_F1 A_12 A_1F), the error
    in F's axes; polar: the axis's angles in F's axes."""
    kin = robot.kinematics(robot.random_configuration(9))
    R1, R2, RF = kin.rotation("r_hand"), kin.rotation("l_hand"), kin.rotation("head")
    euler = make(robot, "euler", effector="l_hand", reference="r_hand", expressed_in="head")
    np.testing.assert_allclose(xyz_euler_to_matrix(euler.value(kin)), RF.T @ R2 @ R1.T @ RF, atol=1e-12)
    plain = make(robot, "euler", effector="l_hand", reference="r_hand")
    target = plain.value(kin) + (0.01, -0.02, 0.015)  # the same target rotation, seen in both axes
    e1 = plain.error(target, plain.value(kin))
    eF = euler.error(matrix_to_xyz_euler(RF.T @ R1 @ xyz_euler_to_matrix(target) @ R1.T @ RF), euler.value(kin))
    np.testing.assert_allclose(eF, RF.T @ R1 @ e1, atol=1e-12)
    assert "expressed_in='head'" in repr(euler) and "expressed_in" not in repr(plain)
    polar = make(robot, "polar", effector="l_hand", axis="x", reference="world", expressed_in="head")
    np.testing.assert_allclose(polar_basis(*polar.value(kin))[0], RF.T @ R2[:, 0], atol=1e-14)
    with pytest.raises(UnknownNameError, match="'expressed_in' of EulerTask"):
        make(robot, "euler", effector="l_hand", expressed_in="hed")


def test_inclination_jacobian_is_bounded_at_zero_and_pi(robot):
    q = robot.q_home.copy()
    q[3:6] = 0.0
    for axis in ("z", "-z"):
        task = make(robot, "inclination", effector="upper_body", axis=axis)
        J = task.jacobian(robot.kinematics(q))
        assert np.all(np.isfinite(J))
        # the angle grows at unit rate along the chosen direction: |J_R| about base_rx/base_ry is 1
        assert np.linalg.norm(J[0, 3:5]) == pytest.approx(1.0, abs=1e-12)


def test_com_in_the_support_frame(robot):
    kin = robot.kinematics(robot.q_home)
    task = make(robot, "com", components="xy", reference="support")
    mid = 0.5 * (kin.position("l_sole") + kin.position("r_sole"))
    np.testing.assert_allclose(task.value(kin), (kin.com() - mid)[:2], atol=1e-12)
    q = robot.q_home.copy()
    q[5] = 1.0  # the whole robot turned by 1 rad: the same value in the support frame
    np.testing.assert_allclose(
        make(robot, "com", components="xy", reference="support").value(robot.kinematics(q)), task.value(kin), atol=1e-12
    )
    subtree = make(robot, "com", root="l_hip_yaw_link")
    np.testing.assert_allclose(subtree.value(kin), kin.com(robot.subtree("l_hip_yaw_link")), atol=1e-14)


def test_joint_task(robot):
    task = make(robot, "joint", joints=["head_pan", "l_knee"], target=(0.1, 0.5))
    kin = robot.kinematics(robot.q_home)
    np.testing.assert_array_equal(
        task.value(kin), [kin.q[robot.joint_index("head_pan")], kin.q[robot.joint_index("l_knee")]]
    )
    J = task.jacobian(kin)
    assert J.sum() == 2 and J[0, robot.joint_index("head_pan")] == 1 and J[1, robot.joint_index("l_knee")] == 1
    assert task.component_names == ("head_pan", "l_knee")


def test_joint_task_follows_a_growing_robot():
    r = actionframes.load_robot("humanoid")
    task = make(r, "joint", joints="l_elbow")
    r.add_object("ball", free=True, position=(0.5, 0, 1))
    kin = r.kinematics(r.q_home)
    assert task.jacobian(kin).shape == (1, r.dof)


def test_momentum_tasks_against_kinematics_and_finite_differences(robot):
    rng = np.random.default_rng(3)
    q = robot.random_configuration(rng)
    qd = rng.uniform(-1, 1, robot.dof)
    kin = robot.kinematics(q, qd)
    lin = make(robot, "linear_momentum")
    ang = make(robot, "angular_momentum")
    assert lin.velocity_level and ang.velocity_level
    np.testing.assert_allclose(lin.value(kin), kin.linear_momentum(), atol=1e-12)
    np.testing.assert_allclose(ang.value(kin), kin.angular_momentum(), atol=1e-12)
    np.testing.assert_allclose(ang.jacobian(kin), kin.angular_momentum_jacobian(), atol=1e-12)
    # physics: P = M ċ, L = Σ m_b (c_b − c) × ċ_b + I_b ω_b, velocities by central differences along q̇
    h = 1e-6
    kp, km = robot.kinematics(q + h * qd), robot.kinematics(q - h * qd)
    np.testing.assert_allclose(lin.value(kin), robot.mass * (kp.com() - km.com()) / (2 * h), atol=1e-6)
    c = kin.com()
    L = np.zeros(3)
    for b in robot._robot_bodies:
        m = robot._mass[b]
        v = (kp.body_coms[b] - km.body_coms[b]) / (2 * h)
        w = rotation_vector(kp.rotation(int(b)) @ km.rotation(int(b)).T) / (2 * h)
        L += m * np.cross(kin.body_coms[b] - c, v) + kin.body_inertias[b] @ w
    np.testing.assert_allclose(ang.value(kin), L, atol=1e-6)
    # a subtree, some components, other axes
    leg = make(robot, "linear_momentum", root="l_hip_yaw_link", components="zx", expressed_in="head")
    bodies = robot.subtree("l_hip_yaw_link")
    P = kin.linear_momentum_jacobian(bodies) @ qd
    np.testing.assert_allclose(leg.value(kin), (kin.rotation("head").T @ P)[[2, 0]], atol=1e-12)


# -- continuity of the angle errors -------------------------------------------------------------
def test_euler_error_continuous_as_the_target_crosses_pi(robot):
    task = make(robot, "euler", effector="upper_body")
    q = robot.q_home.copy()
    q[3:6] = (0.1, 0.2, 3.1)
    x = task.value(robot.kinematics(q))
    errors = []
    for c in np.concatenate([np.linspace(2.9, math.pi, 8), np.linspace(-math.pi, -2.9, 8)]):
        errors.append(task.error(np.array([0.1, 0.2, c]), x))
    steps = np.abs(np.diff(errors, axis=0)).max(axis=1)
    assert steps.max() < 0.05 and np.linalg.norm(errors[0]) > 0.1 and np.linalg.norm(errors[-1]) > 0.1


def test_euler_error_continuous_as_the_body_turns_across_pi(robot):
    """The value jumps by 2π as the body yaws through π; the error to a fixed target does not."""
    task = make(robot, "euler", effector="upper_body", target=(0.0, 0.0, 2.5))
    q = robot.q_home.copy()
    values, errors = [], []
    for yaw in np.linspace(3.0, 3.3, 31):
        q[5] = yaw
        x = task.value(robot.kinematics(q))
        values.append(x)
        errors.append(task.error(task.target, x))
    assert np.abs(np.diff(np.array(values)[:, 2])).max() > 6.0  # the wrap happened
    assert np.abs(np.diff(errors, axis=0)).max() < 0.02
    np.testing.assert_allclose(np.array(errors)[:, 2], 2.5 - np.linspace(3.0, 3.3, 31), atol=1e-12)


def test_polar_error_continuous_through_the_pole(robot):
    """The trunk's z axis swings through the world's z axis: φ jumps by π there, the
    error (the rotation toward a fixed target axis, in the transported basis) does not."""
    q = robot.q_home.copy()
    q[3:6] = 0.0
    values, errors = [], []
    for target in ([0.5, 0.3], [0.0, 0.0], [2.0, -2.5]):
        task = make(robot, "polar", effector="upper_body", axis="z", target=target)
        values, errors = [], []
        for pitch in np.linspace(-0.1, 0.1, 41):
            q[4] = pitch
            x = task.value(robot.kinematics(q))
            values.append(x)
            errors.append(task.error(task.target, x))
        assert np.abs(np.diff(np.array(values)[:, 1])).max() > 3.0  # φ flips at the pole
        assert np.abs(np.diff(errors, axis=0)).max() < 0.02, target
    # the Jacobian is continuous there too
    Js = []
    for pitch in (-1e-4, 0.0, 1e-4):
        q[4] = pitch
        Js.append(task.jacobian(robot.kinematics(q)))
    assert np.abs(Js[0] - Js[2]).max() < 1e-3
    assert check_task_jacobian(task, robot, configurations=[q]).passed


def test_polar_error_continuous_as_the_target_crosses_the_pole(robot):
    task = make(robot, "polar", effector="l_hand", axis="x")
    x = task.value(robot.kinematics(robot.random_configuration(0)))
    errors = [task.error(np.array([abs(t), 0.7 if t >= 0 else 0.7 - math.pi]), x) for t in np.linspace(-0.05, 0.05, 21)]
    assert np.abs(np.diff(errors, axis=0)).max() < 0.01


# -- cache and representation -----------------------------------------------------------------------
def test_value_and_jacobian_are_computed_once_per_kinematics(robot):
    task = make(robot, "position", effector="l_hand")
    kin = robot.kinematics(robot.q_home)
    x, J = task.value(kin), task.jacobian(kin)
    assert task.value(kin) is x and task.jacobian(kin) is J
    assert not x.flags.writeable and not J.flags.writeable
    kin2 = robot.kinematics(robot.random_configuration(0))
    assert task.value(kin2) is not x and not np.array_equal(task.value(kin2), x)


def test_reprs_show_the_parameters(robot):
    assert repr(make(robot, "position", effector="l_hand", reference="head", components="yz")) == (
        "PositionTask(effector='l_hand', reference='head', components='yz')"
    )
    assert repr(
        make(
            robot,
            "position",
            effector="l_hand",
            point=(0.1, 0, 0),
            reference="r_hand",
            expressed_in="head",
            target=(1, 2, 3),
            weight=2.0,
        )
    ) == (
        "PositionTask(effector='l_hand', point=(0.1, 0.0, 0.0), reference='r_hand', expressed_in='head', "
        "components='xyz', target=(1.0, 2.0, 3.0), weight=2.0)"
    )
    assert repr(make(robot, "polar", effector="l_hand", axis="-x")) == (
        "PolarTask(effector='l_hand', axis='-x', reference='world')"
    )
    assert repr(make(robot, "com", components="xy", reference="support")) == (
        "ComTask(reference=SupportFrame(left='l_sole', right='r_sole'), components='xy')"
    )
    assert repr(make(robot, "joint", joints=["l_knee", "r_knee"])) == "JointTask(joints=('l_knee', 'r_knee'))"
    assert repr(make(robot, "angular_momentum", components="z")) == "AngularMomentumTask(components='z')"
    assert "reference_axis='y'" in repr(make(robot, "inclination", effector="head", reference_axis="y"))


# -- bad parameters -------------------------------------------------------------------------------
BAD = [
    (
        "position",
        {"effector": "l_hnd"},
        UnknownNameError,
        r"unknown body 'l_hnd' in parameter 'effector' of PositionTask.*'l_hand'",
    ),
    (
        "position",
        {"effector": "l_hand", "reference": "hed"},
        UnknownNameError,
        r"parameter 'reference' of PositionTask.*'head'",
    ),
    (
        "position",
        {"effector": "l_hand", "expressed_in": "suport"},
        UnknownNameError,
        r"parameter 'expressed_in'.*support",
    ),
    (
        "position",
        {"effector": "l_hand", "components": "xq"},
        ParameterError,
        r"parameter 'components' = 'xq': 'q' is not one of x, y, z",
    ),
    ("position", {"effector": "l_hand", "components": "xx"}, ParameterError, r"'components' = 'xx' names 'x' twice"),
    (
        "position",
        {"effector": "l_hand", "components": ""},
        ParameterError,
        r"parameter 'components' must be a non-empty string",
    ),
    (
        "position",
        {"effector": "l_hand", "components": 3},
        ParameterError,
        r"parameter 'components' must be a non-empty string",
    ),
    (
        "position",
        {"effector": "l_hand", "components": "yz", "target": (1.0, 2.0, 3.0)},
        ParameterError,
        r"target must have 2 element",
    ),
    ("position", {"effector": "l_hand", "target": (0.0, float("nan"), 0.0)}, ParameterError, r"target must be finite"),
    (
        "position",
        {"effector": "l_hand", "point": (0.0, float("nan"), 0.0)},
        ParameterError,
        r"parameter 'point' must be finite",
    ),
    ("position", {"effector": "l_hand", "point": (0.0, 1.0)}, ParameterError, r"parameter 'point' must have 3"),
    ("position", {"effector": "l_hand", "weight": -1.0}, ParameterError, r"weight must be > 0"),
    ("euler", {"effector": "l_hand", "target": (0.0, 0.0)}, ParameterError, r"target must have 3 element"),
    ("euler", {"effector": None}, ParameterError, r"parameter 'effector' must be a body name"),
    ("pose", {"effector": "l_sole", "target": (0.0,) * 5}, ParameterError, r"target must have 6 element"),
    ("polar", {"effector": "l_hand", "axis": "w"}, ParameterError, r"parameter 'axis' = 'w' is not an axis"),
    ("polar", {"effector": "l_hand", "axis": (0.0, 0.0, 0.0)}, ParameterError, r"parameter 'axis' must be a nonzero"),
    ("polar", {"effector": "l_hand", "target": (float("inf"), 0.0)}, ParameterError, r"target must be finite"),
    (
        "inclination",
        {"effector": "l_hand", "target": 4.0},
        ParameterError,
        r"parameter 'target' must be an angle in \[0, π\]",
    ),
    (
        "inclination",
        {"effector": "l_hand", "reference_axis": "up"},
        ParameterError,
        r"parameter 'reference_axis' = 'up'",
    ),
    ("com", {"root": "l_hnd"}, UnknownNameError, r"parameter 'root' of ComTask"),
    ("com", {"components": "xyzx"}, ParameterError, r"names 'x' twice"),
    (
        "joint",
        {"joints": "l_kne"},
        UnknownNameError,
        r"unknown joint 'l_kne' in parameter 'joints' of JointTask.*'l_knee'",
    ),
    ("joint", {"joints": []}, ParameterError, r"parameter 'joints' must be a joint name or a non-empty list"),
    ("joint", {"joints": ["l_knee", "l_knee"]}, ParameterError, r"names joint 'l_knee' twice"),
    ("joint", {"joints": ["l_knee"], "target": (0.1, 0.2)}, ParameterError, r"target must have 1 element"),
    ("linear_momentum", {"components": "w"}, ParameterError, r"parameter 'components' = 'w'"),
    (
        "angular_momentum",
        {"expressed_in": "nowhere"},
        UnknownNameError,
        r"parameter 'expressed_in' of AngularMomentumTask",
    ),
]


@pytest.mark.parametrize("name,params,error,match", BAD, ids=[f"{b[0]}-{i}" for i, b in enumerate(BAD)])
def test_bad_parameters_name_the_parameter(robot, name, params, error, match):
    with pytest.raises(error, match=match):
        make(robot, name, **params)


def test_tasks_on_frames_of_another_robot_are_refused(robot):
    other = actionframes.load_robot("humanoid")
    frame = registry.load_frame("body")(other, body="head")
    with pytest.raises(ParameterError, match="parameter 'reference': .* is a frame of robot"):
        make(robot, "position", effector="l_hand", reference=frame)


def test_euler_and_matrix_helpers_agree_with_the_task(robot):
    kin = robot.kinematics(robot.random_configuration(9))
    task = make(robot, "euler", effector="r_hand", reference="head")
    np.testing.assert_allclose(
        task.value(kin), matrix_to_xyz_euler(kin.rotation("head").T @ kin.rotation("r_hand")), atol=1e-14
    )
