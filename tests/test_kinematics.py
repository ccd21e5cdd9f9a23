"""Forward kinematics, Jacobians and the COM against PyBullet and finite differences."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet_data
import pytest
from pybullet_model import PyBulletModel

from actionframes import Robot
from actionframes.model.kinematics import Kinematics
from actionframes.spatial import rotation_vector

ROBOTS_DIR = Path(__file__).resolve().parents[1] / "robots"
URDFS = {
    "kuka_iiwa": (Path(pybullet_data.getDataPath()) / "kuka_iiwa/model.urdf", False),
    "franka_panda": (Path(pybullet_data.getDataPath()) / "franka_panda/panda.urdf", False),
    "humanoid": (ROBOTS_DIR / "humanoid.urdf", True),
}
SEEDS = range(5)
TOL = 1e-9


@pytest.fixture(scope="module", params=sorted(URDFS))
def pair(request):
    path, floating = URDFS[request.param]
    robot = Robot.from_urdf(path, floating_base=floating)
    model = PyBulletModel(robot, fixed_base=True)
    yield robot, model
    model.close()


def _set(robot, model, q, kin):
    base = robot.bodies[0].name
    model.set_q(q, kin.rotation(base), kin.position(base))


@pytest.mark.parametrize("seed", SEEDS)
def test_forward_kinematics_matches_pybullet(pair, seed):
    robot, model = pair
    q = robot.random_configuration(seed)
    kin = robot.kinematics(q)
    _set(robot, model, q, kin)
    for body in robot.body_names:
        R, p = model.link_frame(body)
        np.testing.assert_allclose(kin.position(body), p, atol=TOL, err_msg=body)
        np.testing.assert_allclose(kin.rotation(body), R, atol=TOL, err_msg=body)
        np.testing.assert_allclose(kin.transform(body)[:3, 3], p, atol=TOL)


@pytest.mark.parametrize("seed", SEEDS)
def test_com_matches_pybullet(pair, seed):
    robot, model = pair
    q = robot.random_configuration(seed)
    kin = robot.kinematics(q)
    _set(robot, model, q, kin)
    np.testing.assert_allclose(kin.com(), model.com(), atol=TOL)


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobians_match_pybullet_on_every_body(pair, seed):
    """Joint columns against calculateJacobian (PyBullet's base is fixed; the floating
    base's columns are checked by finite differences below)."""
    robot, model = pair
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng)
    kin = robot.kinematics(q)
    _set(robot, model, q, kin)
    joint_cols = [i for _, i in model.movable]
    for body in robot.body_names:
        if body == model.base_link:
            continue
        point = rng.normal(scale=0.1, size=3)
        J = kin.jacobian(body, point)
        J_ref = model.jacobian(body, point, q)
        np.testing.assert_allclose(J[:, joint_cols], J_ref[:, joint_cols], atol=TOL, err_msg=body)


def _fd_jacobian(robot, q, body, point, delta=1e-6):
    J = np.zeros((6, robot.dof))
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = delta
        kp, km = robot.kinematics(q + dq), robot.kinematics(q - dq)
        J[:3, i] = (kp.position(body, point) - km.position(body, point)) / (2 * delta)
        J[3:, i] = rotation_vector(kp.rotation(body) @ km.rotation(body).T) / (2 * delta)
    return J


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobians_match_finite_differences(pair, seed):
    robot, _ = pair
    rng = np.random.default_rng(100 + seed)
    q = robot.random_configuration(rng, margin=0.01)
    kin = robot.kinematics(q)
    for body in robot.body_names[:: max(1, len(robot.bodies) // 8)] + [robot.body_names[-1]]:
        point = rng.normal(scale=0.1, size=3)
        np.testing.assert_allclose(
            kin.jacobian(body, point), _fd_jacobian(robot, q, body, point), atol=1e-7, err_msg=body
        )


@pytest.mark.parametrize("seed", SEEDS)
def test_com_jacobian_matches_finite_differences(pair, seed):
    robot, _ = pair
    q = robot.random_configuration(seed, margin=0.01)
    J = robot.kinematics(q).com_jacobian()
    delta = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = delta
        fd = (robot.kinematics(q + dq).com() - robot.kinematics(q - dq).com()) / (2 * delta)
        np.testing.assert_allclose(J[:, i], fd, atol=1e-8, err_msg=robot.joint_names[i])


@pytest.mark.parametrize("seed", SEEDS)
def test_momentum_jacobians_match_body_velocities(pair, seed):
    """L = Σ m (c_b − c) × ċ_b + I_b ω_b, with ċ_b and ω_b from finite differences of poses."""
    robot, _ = pair
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng, margin=0.01)
    qd = rng.normal(size=robot.dof)
    kin = robot.kinematics(q, qd)
    eps = 1e-6
    kp, km = robot.kinematics(q + eps * qd), robot.kinematics(q - eps * qd)
    c = kin.com()
    L, P = np.zeros(3), np.zeros(3)
    for b in robot.bodies:
        if b.mass <= 0:
            continue
        v = (kp.body_coms[b.index] - km.body_coms[b.index]) / (2 * eps)
        w = rotation_vector(kp.rotation(b.index) @ km.rotation(b.index).T) / (2 * eps)
        P += b.mass * v
        L += b.mass * np.cross(kin.body_coms[b.index] - c, v) + kin.body_inertias[b.index] @ w
    np.testing.assert_allclose(kin.linear_momentum(), P, atol=1e-6)
    np.testing.assert_allclose(kin.angular_momentum(), L, atol=1e-6)


def test_body_jacobians_equal_single_jacobians(pair):
    robot, _ = pair
    kin = robot.kinematics(robot.random_configuration(3))
    Js = kin.body_jacobians()
    for b in range(len(robot.bodies)):
        np.testing.assert_array_equal(Js[b], kin.jacobian(b))


def test_points_jacobians_equal_single_point_jacobians(pair):
    robot, _ = pair
    rng = np.random.default_rng(7)
    kin = robot.kinematics(robot.random_configuration(rng))
    bodies = rng.integers(0, len(robot.bodies), size=6)
    points = rng.normal(size=(6, 3))
    Js = kin.points_jacobians(bodies, points)
    for k, b in enumerate(bodies):
        np.testing.assert_allclose(Js[k], kin.jacobian_world_point(int(b), points[k])[:3], atol=1e-14)


def test_translational_jacobians_are_the_first_three_rows_to_the_bit(pair):
    """The translational Jacobian is written by the kernel alone (three rows, no slice of
    the six): the same numbers as the full Jacobian's first rows, of the origin or a point."""
    robot, _ = pair
    kin = robot.kinematics(robot.random_configuration(5))
    point = np.array([0.01, -0.02, 0.03])
    for b in range(len(robot.bodies)):
        JT = kin.translational_jacobian(b)
        assert JT.shape == (3, robot.dof) and JT.flags.c_contiguous and JT.base is None
        np.testing.assert_array_equal(JT, kin.jacobian(b)[:3])
        np.testing.assert_array_equal(kin.translational_jacobian(b, point), kin.jacobian(b, point)[:3])


def test_the_pass_arrays_are_views_of_one_read_only_block(pair):
    """Made when first read, each the same array when read again, and read-only, in a
    Kinematics computed here as in one made of a forward pass done elsewhere."""
    robot, _ = pair
    kin = robot.kinematics(robot.random_configuration(6))
    names = ("node_rotations", "node_positions", "joint_axes", "joint_anchors")
    nn, n = robot.tree.parent.shape[0], robot.dof
    assert [getattr(kin, a).shape for a in names] == [(nn, 3, 3), (nn, 3), (n, 3), (n, 3)]
    block = np.concatenate([getattr(kin, a).ravel() for a in names])
    block.setflags(write=False)
    other = Kinematics.of_forward_pass(robot, kin.q, kin.qd, "coordinates", block)
    for a in names:
        assert getattr(kin, a) is getattr(kin, a) and not getattr(kin, a).flags.writeable
        np.testing.assert_array_equal(getattr(other, a), getattr(kin, a))
    for b in range(len(robot.bodies)):
        np.testing.assert_array_equal(other.jacobian(b), kin.jacobian(b))


def test_kinematics_copies_q_and_freezes_its_results(pair):
    robot, _ = pair
    q = robot.random_configuration(0)
    kin = robot.kinematics(q)
    q[:] = 0.0  # the caller's array stays theirs
    assert q.flags.writeable and not np.allclose(kin.q, 0.0)
    with pytest.raises(ValueError):
        kin.rotation(robot.body_names[-1])[0, 0] = 2.0


# -- bad input: a clear error naming the culprit, never a silent answer ------------------------
@pytest.fixture(scope="module")
def humanoid_kin():
    robot = Robot.from_urdf(ROBOTS_DIR / "humanoid.urdf", floating_base=True)
    return robot.kinematics(robot.q_home)


@pytest.mark.parametrize("method", ["jacobian", "position", "rotation", "transform"])
@pytest.mark.parametrize("body", [-1, -34, 34, 10**6])
def test_a_body_index_out_of_range_is_refused_not_wrapped(humanoid_kin, method, body):
    from actionframes.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match=rf"body index {body} is out of range .* 0 \.\. 33"):
        getattr(humanoid_kin, method)(body)


def test_a_boolean_is_not_a_body(humanoid_kin):
    from actionframes.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="unknown body True"):
        humanoid_kin.jacobian(True)


@pytest.mark.parametrize("method", ["jacobian", "position", "translational_jacobian"])
@pytest.mark.parametrize(
    ("point", "message"),
    [
        ([np.nan, 0.0, 0.0], "parameter 'point' must be finite"),
        ([0.1, 0.2], r"parameter 'point' must have 3 element\(s\), got 2"),
        ("abc", "parameter 'point' must be 3 numbers"),
    ],
)
def test_a_bad_point_names_the_point(humanoid_kin, method, point, message):
    from actionframes.errors import ParameterError

    with pytest.raises(ParameterError, match=message):
        getattr(humanoid_kin, method)("r_hand", point)


def test_a_bad_world_point_names_point_w(humanoid_kin):
    from actionframes.errors import ParameterError

    with pytest.raises(ParameterError, match=r"jacobian_world_point: parameter 'point_w' must have 3"):
        humanoid_kin.jacobian_world_point("r_hand", [1.0, 2.0])


@pytest.mark.parametrize(
    ("bodies", "points", "message"),
    [
        ([0, 1, 2], np.zeros((2, 3)), r"must have shape \(3, 3\), one point per body, got \(2, 3\)"),
        ([-1], np.zeros((1, 3)), r"body indices must lie in \[0, 34\)"),
        ([34], np.zeros((1, 3)), r"body indices must lie in \[0, 34\)"),
        ([1], np.zeros(4), r"must have shape \(1, 3\)"),
        ([1], [[np.inf, 0.0, 0.0]], "must be finite"),
        ([0.5], np.zeros((1, 3)), "must be a sequence of body indices"),
    ],
)
def test_points_jacobians_checks_what_its_kernel_does_not(humanoid_kin, bodies, points, message):
    """The kernel indexes without bounds checks: a negative body index corrupted memory."""
    from actionframes.errors import ParameterError

    with pytest.raises(ParameterError, match=message):
        humanoid_kin.points_jacobians(bodies, points)


def test_mass_quantities_want_a_list_of_bodies(humanoid_kin):
    from actionframes.errors import ParameterError, UnknownNameError

    with pytest.raises(ParameterError, match="bodies must be a list of body names"):
        humanoid_kin.com("r_hand")  # a string is not a list of one-letter bodies
    with pytest.raises(UnknownNameError, match="body index -1 is out of range"):
        humanoid_kin.com_jacobian([-1])


def test_points_jacobians_of_no_points(humanoid_kin):
    assert humanoid_kin.points_jacobians([], np.zeros((0, 3))).shape == (0, 3, humanoid_kin.robot.dof)
