"""A floating base that turns: yaw without limits, no failure at pitch ±π/2.

The controller solves for the base's body-frame angular velocity (the ``"body"``
columns of Kinematics), turns the base on SO(3) and reads the six named coordinates
back continuously (actionframes.model.base_rotation).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from actionframes import load_robot
from actionframes.control.controller import Controller
from actionframes.errors import ParameterError
from actionframes.model.base_rotation import exp_rotation, step_rotation, xyz_euler_near
from actionframes.model.geometry import Box, Collision
from actionframes.plugins.tasks.euler import EulerTask
from actionframes.spatial import matrix_to_xyz_euler, rot_z, xyz_euler_to_matrix
from actionframes.testing import rotation_vector


def _wrap(x: float) -> float:
    return math.atan2(math.sin(x), math.cos(x))


def _turning(robot, base_rpy, **task):
    """A controller at home with the base at the given x-y'-z'' angles, an euler task on it."""
    q = robot.q_home.copy()
    for name, v in zip(("base_rx", "base_ry", "base_rz"), base_rpy):
        q[robot.joint_index(name)] = v
    ctrl = Controller(robot, q0=q)
    ctrl.add_task("turn", EulerTask(robot, effector=robot.bodies[0].name), **task)
    return ctrl


def _base_angles(robot, q):
    return np.asarray(q)[[robot.joint_index(n) for n in ("base_rx", "base_ry", "base_rz")]]


def test_the_base_rotation_has_no_limits(robot):
    for name in ("base_rx", "base_ry", "base_rz"):
        i = robot.joint_index(name)
        assert robot.q_min[i] == -math.inf and robot.q_max[i] == math.inf
    assert np.all(np.isfinite(robot.q_min[:3])) and np.all(np.isfinite(robot.q_max[:3]))


def test_a_full_turn_of_the_base_across_pi(robot):
    """The target yaw is wrapped to (−π, π] and steps by 0.05 rad per tick across ±π:
    the base follows continuously and ends one full turn on."""
    step, start = 0.05, 3.0
    n = int(round(2 * math.pi / step))
    ctrl = _turning(robot, (0.0, 0.0, start))
    rz = [start]
    for k in range(1, n + 1):
        ctrl.set_target("turn", (0.0, 0.0, _wrap(start + k * step)))
        rz.append(_base_angles(robot, ctrl.step(0.01).q)[2])
    rz = np.array(rz)
    np.testing.assert_allclose(
        np.diff(rz), step, atol=1e-5
    )  # continuous, never wrapped (the solver's damping lags 5e-6)
    for _ in range(5):
        ctrl.step(0.01)
    angles = _base_angles(robot, ctrl.q)
    assert angles[2] == pytest.approx(start + n * step, abs=1e-9)  # a full turn (2π + 0.017) on
    angles = _base_angles(robot, ctrl.q)
    np.testing.assert_allclose(angles[:2], 0.0, atol=1e-9)
    np.testing.assert_allclose(ctrl.kinematics.rotation(0), rot_z(start + n * step), atol=1e-9)


def test_yaw_from_3_to_minus_3_goes_the_short_way(robot):
    ctrl = _turning(robot, (0.0, 0.0, 3.0), target=(0.0, 0.0, -3.0), gain=0.3)
    rz = np.array([_base_angles(robot, ctrl.step(0.01).q)[2] for _ in range(60)])
    short = 2 * math.pi - 6.0  # +0.283 rad
    assert np.all(np.diff(rz) >= 0.0)  # never back the long way
    assert rz[-1] == pytest.approx(3.0 + short, abs=1e-8)


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2])
def test_a_base_pitched_to_the_gimbal_lock_turns_about_the_lost_axis(robot, pitch):
    """At pitch ±π/2 the x and z'' axes align and the world-z turn has no Euler-rate
    column: the step is still the requested rotation, and the task converges."""
    R0 = xyz_euler_to_matrix((0.0, pitch, 0.0))
    goal = rot_z(0.3) @ R0
    gain = 0.5
    ctrl = _turning(robot, (0.0, pitch, 0.0), target=matrix_to_xyz_euler(goal), gain=gain)
    e0 = rotation_vector(goal @ R0.T)
    r = ctrl.step(0.01)
    R1 = ctrl.kinematics.rotation(0)
    # finite and the request (less the solver's damping, 1e-4 of it)
    np.testing.assert_allclose(rotation_vector(R1 @ R0.T), gain * e0, rtol=1e-3, atol=1e-12)
    for _ in range(40):
        r = ctrl.step(0.01)
        assert np.all(np.isfinite(r.q))
    np.testing.assert_allclose(ctrl.kinematics.rotation(0), goal, atol=1e-9)
    assert np.linalg.norm(r.errors["turn"]) < 1e-9


def test_the_pitch_passes_over_the_top_without_a_jump(robot):
    """Pitch driven from 1.2 to 1.9 rad: the angles stay on one continuous branch."""
    ctrl = _turning(robot, (0.0, 1.2, 0.0))
    path = [_base_angles(robot, ctrl.q)]
    for b in np.linspace(1.2, 1.9, 29)[1:]:
        goal = xyz_euler_to_matrix((0.0, b, 0.0))
        ctrl.set_target("turn", matrix_to_xyz_euler(goal))  # the target's own chart flips at π/2
        path.append(_base_angles(robot, ctrl.step(0.01).q))
    path = np.array(path)
    np.testing.assert_allclose(path[:, 1], np.linspace(1.2, 1.9, 29), atol=1e-5)  # (the damping lags 3e-6)
    np.testing.assert_allclose(path[:, [0, 2]], 0.0, atol=1e-8)


def _fd_body_jacobian(robot, q, body, point, delta=1e-6):
    """Central differences along the body-frame rotation (Robot.integrate) and the other dofs."""
    J = np.zeros((6, robot.dof))
    for i in range(robot.dof):
        d = np.zeros(robot.dof)
        d[i] = delta
        kp, km = robot.kinematics(robot.integrate(q, d)), robot.kinematics(robot.integrate(q, -d))
        J[:3, i] = (kp.position(body, point) - km.position(body, point)) / (2 * delta)
        J[3:, i] = rotation_vector(kp.rotation(body) @ km.rotation(body).T) / (2 * delta)
    return J


@pytest.mark.parametrize("seed", range(4))
def test_body_columns_match_finite_differences_on_so3(robot, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng, margin=0.01)
    if seed >= 2:  # on the gimbal lock
        q[robot.joint_index("base_ry")] = math.pi / 2 * (1 if seed == 2 else -1)
    kin = robot.kinematics(q, base_velocity="body")
    base = kin.robot.joint_index("base_rx")
    np.testing.assert_allclose(kin.joint_axes[base : base + 3], kin.rotation(0).T, atol=1e-15)
    for body in ("upper_body", "r_hand", "l_sole", "head"):
        point = rng.normal(scale=0.1, size=3)
        np.testing.assert_allclose(
            kin.jacobian(body, point), _fd_body_jacobian(robot, q, body, point), atol=1e-7, err_msg=body
        )
    # the other columns and the poses are those of the coordinate convention
    plain = robot.kinematics(q)
    other = np.r_[0:base, base + 3 : robot.dof]
    np.testing.assert_array_equal(kin.jacobian("r_hand")[:, other], plain.jacobian("r_hand")[:, other])
    np.testing.assert_array_equal(kin.rotation("r_hand"), plain.rotation("r_hand"))


def test_momentum_in_body_convention_matches_body_velocities(robot):
    """q̇ in the body convention, advanced with Robot.integrate: the COM velocity agrees."""
    rng = np.random.default_rng(7)
    q = robot.random_configuration(rng, margin=0.01)
    qd = rng.normal(size=robot.dof)
    kin = robot.kinematics(q, qd, base_velocity="body")
    eps = 1e-6
    cp = robot.kinematics(robot.integrate(q, eps * qd)).com()
    cm = robot.kinematics(robot.integrate(q, -eps * qd)).com()
    np.testing.assert_allclose(kin.linear_momentum(), robot.mass * (cp - cm) / (2 * eps), atol=1e-6)


def test_base_velocity_convention_is_checked(robot):
    with pytest.raises(ParameterError, match=r"base_velocity must be 'coordinates' or 'body', got 'world'"):
        robot.kinematics(robot.q_home, base_velocity="world")


def test_exp_rotation_matches_the_matrix_exponential():
    from scipy.linalg import expm

    from actionframes.spatial import skew

    rng = np.random.default_rng(5)
    for scale in (1e-9, 1e-4, 0.3, 3.0):
        w = rng.normal(scale=scale, size=3)
        np.testing.assert_allclose(exp_rotation(w), expm(skew(w)), atol=1e-14)


def test_read_back_gives_the_rotation_on_the_nearest_branch():
    rng = np.random.default_rng(3)
    for _ in range(200):
        prev = rng.uniform(-7, 7, 3)
        if abs(math.cos(prev[1])) < 0.3:  # near the lock a small turn can swing a and c far
            continue
        w = rng.normal(scale=0.05, size=3)
        out = step_rotation(prev, w)
        np.testing.assert_allclose(xyz_euler_to_matrix(out), xyz_euler_to_matrix(prev) @ exp_rotation(w), atol=1e-12)
        assert np.abs(out - prev).max() < 0.5  # a small turn, a small change (away from the lock)
    # on the lock only a + c is defined: a is kept
    prev = np.array([0.4, math.pi / 2, -0.2])
    out = xyz_euler_near(xyz_euler_to_matrix(prev) @ exp_rotation((0.0, 0.0, 1e-3)), prev)  # about z'' = x
    np.testing.assert_allclose(out, (0.4, math.pi / 2, -0.2 + 1e-3), atol=1e-12)


def test_free_objects_turn_without_limits():
    robot = load_robot("humanoid")
    robot.add_object("box", [Collision(Box((0.1, 0.1, 0.1)))], position=(1.0, 0.0, 0.5), free=True)
    i = robot.joint_index("box_rz")
    assert robot.q_min[i] == -math.inf and robot.q_max[i] == math.inf
    q = robot.q_home.copy()
    q[i] = 7.0  # more than a turn
    ctrl = Controller(robot, q0=q)
    assert ctrl.step(0.01).q[i] == 7.0  # not driven by the solver, not clipped


ARM = """<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>
  <link name="lower"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="2"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="lower"/><origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/></joint>
</robot>"""


def test_an_unbounded_dof_counts_with_the_same_range_in_the_metric_and_the_criteria(tmp_path):
    """A continuous joint: the solver's W and rest_posture take its range as 2π (the
    base's rotation alike); joint_limits leaves it out and refuses it by name."""
    from actionframes.control.solver import Solver
    from actionframes.model.robot import UNBOUNDED_RANGE, Robot
    from actionframes.plugins.criteria.joint_limits import JointLimits
    from actionframes.plugins.criteria.rest_posture import RestPosture

    path = tmp_path / "arm.urdf"
    path.write_text(ARM)
    arm = Robot.from_urdf(path, floating_base=True)
    e, s = arm.joint_index("elbow"), arm.joint_index("shoulder")
    assert arm.q_min[e] == -math.inf and UNBOUNDED_RANGE == 2 * math.pi
    W = Solver(arm).W
    assert W[e] / W[s] == pytest.approx(3.0 / (2 * math.pi))  # range-proportional: 3 rad against 2π
    rest = RestPosture(arm)
    assert list(rest.joints) == [s, e]
    q = arm.q_home.copy()
    q[[s, e]] += 0.1
    g = rest.evaluate(arm.kinematics(q)).gradient  # (q − q_rest) / r²
    np.testing.assert_allclose(g[[s, e]], 0.1 / np.array([3.0, 2 * math.pi]) ** 2)
    assert list(JointLimits(arm).joints) == [s]
    with pytest.raises(ParameterError, match=r"joint 'elbow' in parameter 'joints' has no finite range"):
        JointLimits(arm, joints=["elbow"])


def test_angle_rates_match_finite_differences_on_so3():
    from actionframes.model.base_rotation import angle_rates

    rng = np.random.default_rng(4)
    for _ in range(50):
        angles = rng.uniform(-3.0, 3.0, 3)
        angles[1] = rng.uniform(-1.4, 1.4)
        w, h = rng.normal(size=3), 1e-6
        fd = (step_rotation(angles, h * w) - step_rotation(angles, -h * w)) / (2 * h)
        np.testing.assert_allclose(angle_rates(angles) @ w, fd, atol=1e-8)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_joint_task_on_the_base_angles_is_right_in_the_body_convention(robot, seed):
    """J·Δq is the change of the named angles when the base turns by Δq (body frame)."""
    from actionframes.plugins.tasks.joint import JointTask

    task = JointTask(robot, joints=["base_rx", "base_ry", "base_rz", "l_knee"])
    q = robot.random_configuration(seed)
    q[robot.joint_index("base_ry")] = 0.7  # tilted: there the angles' rates and ω differ most
    kin = robot.kinematics(q, base_velocity="body")
    v, h = np.random.default_rng(seed).normal(size=robot.dof), 1e-6
    fd = (
        task.value(robot.kinematics(robot.integrate(q, h * v)))
        - task.value(robot.kinematics(robot.integrate(q, -h * v)))
    ) / (2 * h)
    np.testing.assert_allclose(task.jacobian(kin) @ v, fd, atol=1e-7)
    coordinates = robot.kinematics(q)  # the ∂/∂q convention keeps the plain selection
    d = robot.joint_index("base_rx")
    assert np.array_equal(task.jacobian(coordinates)[:3, d : d + 3], np.eye(3))


def test_a_rest_posture_on_the_base_angles_has_its_gradient_in_body_rates(robot):
    """∂H/∂q · Δq is the change of H when the base turns by Δq (body frame), like the tasks' J."""
    from actionframes.plugins.criteria.rest_posture import RestPosture

    c = RestPosture(robot, joints=["base_rx", "base_ry", "base_rz", "l_knee"], normalize=False)
    q = robot.random_configuration(2)
    q[robot.joint_index("base_ry")] = 0.7
    v, h = np.random.default_rng(2).normal(size=robot.dof), 1e-6
    fd = (
        c.evaluate(robot.kinematics(robot.integrate(q, h * v))).cost
        - c.evaluate(robot.kinematics(robot.integrate(q, -h * v))).cost
    ) / (2 * h)
    assert c.evaluate(robot.kinematics(q, base_velocity="body")).gradient @ v == pytest.approx(fd, abs=1e-7)
    plain = c.evaluate(robot.kinematics(q)).gradient  # ∂H/∂q in the coordinates' convention
    d = robot.joint_index("base_rx")
    np.testing.assert_allclose(plain[d : d + 3], q[d : d + 3] - robot.q_home[d : d + 3], atol=1e-15)


@pytest.mark.parametrize(
    "angles, match", [([1.0, 2.0], "3 element"), ([0.0, np.nan, 0.0], "finite"), ("x", "3 numbers")]
)
def test_angle_rates_refuses_bad_angles(angles, match):
    from actionframes.model.base_rotation import angle_rates

    with pytest.raises(ParameterError, match=f"angle_rates: parameter 'angles' must .*{match}"):
        angle_rates(angles)
