"""Relative kinematics (paper eq. 1–3) against a plain numpy implementation and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import actionframes
from actionframes.descriptors.frame import Frame, FrameJacobians, Pose
from actionframes.descriptors.frame_resolver import resolve_frame
from actionframes.descriptors.relative import (
    Evaluation,
    RelativeKinematics,
    frame_blocks,
    kernel_arrays,
    points_jacobians_kernel,
    position_kernel,
    same_rotation,
    transform_kernel,
    tree_arrays,
)
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.spatial import (
    axis_angle_to_matrix,
    euler_error,
    matrix_to_xyz_euler,
    polar_basis,
    polar_error,
    rot_x,
    rot_y,
    rot_z,
    rotation_vector,
    skew,
    xyz_euler_to_matrix,
)

SEEDS = range(4)


class MidHandsFrame(Frame):
    """A frame the relative kinematics knows nothing about (no attachment, no blocks):
    origin midway between the hands, axes of the head."""

    def pose(self, kin):
        return Pose(kin.rotation("head"), 0.5 * (kin.position("l_hand") + kin.position("r_hand")))

    def jacobians(self, kin):
        JT = 0.5 * (kin.jacobian("l_hand")[:3] + kin.jacobian("r_hand")[:3])
        return FrameJacobians(JT, kin.jacobian("head")[3:])


class FixedTiltedFrame(Frame):
    """A fixed frame without attachment: its Jacobians must never be asked for."""

    fixed = True

    def pose(self, kin):
        return Pose(axis_angle_to_matrix([0.0, 0.6, 0.8], 0.7), np.array([0.3, -0.2, 0.5]))

    def jacobians(self, kin):
        raise AssertionError("the Jacobians of a fixed frame were evaluated")


def _pose_jac(kin, frame):
    """World pose and (JT, JR) of any frame, through its public methods."""
    pose = frame.pose(kin)
    if frame.fixed:
        n = kin.robot.dof
        return pose.R, pose.p, np.zeros((3, n)), np.zeros((3, n))
    jac = frame.jacobians(kin)
    return pose.R, pose.p, jac.JT, jac.JR


def reference_position(kin, effector, point, reference, expressed_in):
    """x = A_F0 (r2 − r1), J = A_F0 (J_T2 − J_T1 + r̃12 J_RF), written out with numpy."""
    p2 = kin.position(effector, point)
    J2 = kin.jacobian(effector, point)
    _, p1, JT1, _ = _pose_jac(kin, reference)
    RF, _, _, JRF = _pose_jac(kin, expressed_in)
    r12 = p2 - p1
    return RF.T @ r12, RF.T @ (J2[:3] - JT1 + skew(r12) @ JRF)


def reference_rotation(kin, effector, reference):
    R1, _, _, JR1 = _pose_jac(kin, reference)
    return R1.T @ kin.rotation(effector), R1.T @ (kin.jacobian(effector)[3:] - JR1)


CASES = [
    ("l_hand_tip", (0.0, 0.0, 0.0), "world", None),
    ("l_hand", (0.05, 0.01, -0.02), "head", None),
    ("l_hand", (0.0, 0.0, 0.0), "r_hand", None),
    ("l_hand", (0.0, 0.0, 0.0), "r_hand", "head"),
    ("r_hand_tip", (0.0, 0.0, 0.0), "head", "world"),
    ("l_hand", (0.0, 0.0, 0.0), "world", "l_sole"),
    ("head", (0.1, 0.0, 0.0), "support", None),
    ("head", (0.1, 0.0, 0.0), "support", "gaze"),
    ("l_hand", (0.0, 0.0, 0.0), "r_hand", "support"),
    ("r_sole", (0.0, 0.0, 0.0), "com", None),
    ("l_hand", (0.0, 0.0, 0.0), MidHandsFrame, None),
    ("l_hand", (0.0, 0.0, 0.0), "r_hand", MidHandsFrame),
    ("l_hand", (0.0, 0.0, 0.0), FixedTiltedFrame, None),
    ("l_hand", (0.0, 0.0, 0.0), "head", FixedTiltedFrame),
    (
        "l_hand",
        (0.0, 0.0, 0.0),
        {"frame": "body", "body": "r_hand", "position": (0.1, 0, 0), "rpy": (0.3, -0.2, 0.5)},
        None,
    ),
]


def _frame(robot, spec):
    if spec is None:
        return None
    if isinstance(spec, type):
        return spec(robot)
    return resolve_frame(robot, spec)


def _ids(case):
    e, _, r, f = case
    name = lambda s: s.__name__ if isinstance(s, type) else (s.get("frame") if isinstance(s, dict) else s)  # noqa: E731
    return f"{e}-in-{name(r)}" + (f"-expressed-{name(f)}" if f else "")


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
@pytest.mark.parametrize("seed", SEEDS)
def test_position_matches_numpy_reference(robot, case, seed):
    effector, point, ref, expr = case
    reference = _frame(robot, ref)
    expressed = _frame(robot, expr) or reference
    rel = RelativeKinematics(robot, robot.body_index(effector), reference, expressed, point=point)
    kin = robot.kinematics(robot.random_configuration(seed))
    x, J = rel.position(kin)
    x_ref, J_ref = reference_position(kin, effector, point, reference, expressed)
    np.testing.assert_allclose(x, x_ref, atol=1e-12)
    np.testing.assert_allclose(J, J_ref, atol=1e-12)


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_position_jacobian_matches_finite_differences(robot, case):
    effector, point, ref, expr = case
    reference = _frame(robot, ref)
    expressed = _frame(robot, expr) or reference
    rel = RelativeKinematics(robot, robot.body_index(effector), reference, expressed, point=point)
    q = robot.random_configuration(7)
    J = rel.position(robot.kinematics(q)).J
    h = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        fd = (rel.position(robot.kinematics(q + dq)).x - rel.position(robot.kinematics(q - dq)).x) / (2 * h)
        np.testing.assert_allclose(J[:, i], fd, atol=1e-7, err_msg=robot.joints[i].name)


@pytest.mark.parametrize("ref", ["world", "head", "r_hand", "support", MidHandsFrame, FixedTiltedFrame])
@pytest.mark.parametrize("seed", SEEDS)
def test_relative_rotation_and_angular_velocity(robot, ref, seed):
    reference = _frame(robot, ref)
    rel = RelativeKinematics(robot, robot.body_index("l_hand"), reference)
    kin = robot.kinematics(robot.random_configuration(seed))
    angles, J = rel.euler(kin)
    A12, Jw = reference_rotation(kin, "l_hand", reference)
    np.testing.assert_allclose(xyz_euler_to_matrix(angles), A12, atol=1e-12)
    np.testing.assert_allclose(J, Jw, atol=1e-12)
    # eq. 3 against finite differences: log(A12(q+h) A12(q−h)ᵀ) / 2h, frame-1 coordinates
    h = 1e-6
    q = kin.q
    for i in (0, 3, 5, 8, 20, 22, 26, 33):
        dq = np.zeros(robot.dof)
        dq[i] = h
        Ap = reference_rotation(robot.kinematics(q + dq), "l_hand", reference)[0]
        Am = reference_rotation(robot.kinematics(q - dq), "l_hand", reference)[0]
        np.testing.assert_allclose(J[:, i], rotation_vector(Ap @ Am.T) / (2 * h), atol=1e-7)


EXPRESSED = [
    ("r_hand", "head"),
    ("world", "l_hand"),
    ("head", "world"),
    ("r_hand", "support"),
    ("support", "gaze"),
    ("world", MidHandsFrame),
    (MidHandsFrame, "r_hand"),
    ("head", FixedTiltedFrame),
]


def reference_rotation_in(kin, effector, reference, expressed_in):
    """M = A_F1 A_12 A_1F = R_Fᵀ R_2 R_1ᵀ R_F from the frames' public poses."""
    R1 = _pose_jac(kin, reference)[0]
    RF = _pose_jac(kin, expressed_in)[0]
    return RF.T @ kin.rotation(effector) @ R1.T @ RF


@pytest.mark.parametrize("ref,expr", EXPRESSED, ids=[f"{_ids(('l_hand', 0, r, f))}" for r, f in EXPRESSED])
def test_euler_expressed_in_another_frame(robot, ref, expr):
    """Euler angles of the relative rotation written in F's axes, and their Jacobian
    against finite differences of log(M(q+h) M(q−h)ᵀ) / 2h (the task's error measure)."""
    reference, expressed = _frame(robot, ref), _frame(robot, expr)
    assert not same_rotation(reference, expressed)
    rel = RelativeKinematics(robot, "l_hand", reference, expressed)
    q = robot.random_configuration(5)
    angles, J = rel.euler(robot.kinematics(q))
    np.testing.assert_allclose(
        xyz_euler_to_matrix(angles),
        reference_rotation_in(robot.kinematics(q), "l_hand", reference, expressed),
        atol=1e-12,
    )
    h = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        Mp = xyz_euler_to_matrix(rel.euler(robot.kinematics(q + dq)).x)
        Mm = xyz_euler_to_matrix(rel.euler(robot.kinematics(q - dq)).x)
        np.testing.assert_allclose(
            J[:, i], rotation_vector(Mp @ Mm.T) / (2 * h), atol=1e-7, err_msg=robot.joints[i].name
        )


def test_euler_expressed_in_a_frame_with_the_reference_rotation_is_the_plain_one(robot):
    kin = robot.kinematics(robot.random_configuration(2))
    plain = RelativeKinematics(robot, "l_hand", "head").euler(kin)
    shifted = RelativeKinematics(robot, "l_hand", "head", {"frame": "body", "body": "head", "position": (1, 0, 0)})
    np.testing.assert_array_equal(shifted.euler(kin).x, plain.x)
    np.testing.assert_array_equal(shifted.euler(kin).J, plain.J)


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_transform_and_rotation_match_numpy_reference(robot, case):
    effector, point, ref, expr = case
    reference = _frame(robot, ref)
    expressed = _frame(robot, expr) or reference
    rel = RelativeKinematics(robot, effector, reference, expressed, point=point)
    kin = robot.kinematics(robot.random_configuration(11))
    t = rel.transform(kin)
    x_ref, JT_ref = reference_position(kin, effector, point, reference, expressed)
    A12, _ = reference_rotation(kin, effector, reference)
    RF, _, _, _ = _pose_jac(kin, expressed)
    JR_ref = RF.T @ (kin.jacobian(effector)[3:] - _pose_jac(kin, reference)[3])
    np.testing.assert_allclose(t.p, x_ref, atol=1e-12)
    np.testing.assert_allclose(t.JT, JT_ref, atol=1e-12)
    np.testing.assert_allclose(t.R, A12, atol=1e-12)
    np.testing.assert_allclose(t.JR, JR_ref, atol=1e-12)
    R, J = rel.rotation(kin)
    np.testing.assert_array_equal(R, t.R)
    np.testing.assert_array_equal(J, t.JR)


def test_names_and_specs_are_resolved_and_checked(robot):
    kin = robot.kinematics(robot.random_configuration(1))
    by_name = RelativeKinematics(robot, "l_hand", "head", "support", point=(0.1, 0, 0), rows=(2, 0)).position(kin)
    by_object = RelativeKinematics(
        robot,
        robot.body_index("l_hand"),
        resolve_frame(robot, "head"),
        resolve_frame(robot, "support"),
        point=(0.1, 0, 0),
        rows=(2, 0),
    ).position(kin)
    np.testing.assert_array_equal(by_name.x, by_object.x)
    np.testing.assert_array_equal(by_name.J, by_object.J)
    with pytest.raises(UnknownNameError, match=r"l_hnd.*'effector' of MidpointTask.*l_hand"):
        RelativeKinematics(robot, "l_hnd", owner="MidpointTask")
    with pytest.raises(UnknownNameError, match=r"'reference' of MidpointTask"):
        RelativeKinematics(robot, "l_hand", "hed", owner="MidpointTask")
    with pytest.raises(UnknownNameError, match=r"'expressed_in' of MidpointTask"):
        RelativeKinematics(robot, "l_hand", "head", "suport", owner="MidpointTask")
    with pytest.raises(ParameterError, match=r"MidpointTask.*'point'"):
        RelativeKinematics(robot, "l_hand", point=(1, 2), owner="MidpointTask")
    with pytest.raises(ParameterError, match=r"MidpointTask: rows"):
        RelativeKinematics(robot, "l_hand", rows=(3,), owner="MidpointTask")
    with pytest.raises(ParameterError, match=r"MidpointTask: unknown flavour 'speed'; valid: position"):
        RelativeKinematics(robot, "l_hand", owner="MidpointTask").evaluator("speed")
    com = RelativeKinematics(robot, None, com_bodies=["upper_body", "head"], owner="MidpointTask")
    with pytest.raises(ParameterError, match=r"MidpointTask: the centre of mass has no orientation \('transform'\)"):
        com.transform(kin)
    with pytest.raises(ParameterError, match=r"MidpointTask: the pose flavour is in the reference's axes"):
        RelativeKinematics(robot, "l_hand", "head", "world", owner="MidpointTask").pose(kin)


def test_compiled_kernels_with_packs_equal_the_methods(robot):
    """The compiled route (packs + kernel_arrays + kernels) gives what the methods give,
    from Python and from inside a numba kernel of a descriptor's own."""
    from numba import njit

    @njit
    def midpoint(axes, anchors, R, p, Ha, Ia, Hb, Ib, x, J):
        xa, Ja = np.empty(3), np.empty((3, J.shape[1]))
        position_kernel(axes, anchors, R, p, Ha, Ia, xa, Ja)
        position_kernel(axes, anchors, R, p, Hb, Ib, x, J)
        for r in range(3):
            x[r] = 0.5 * (x[r] + xa[r])
            for j in range(J.shape[1]):
                J[r, j] = 0.5 * (J[r, j] + Ja[r, j])

    kin = robot.kinematics(robot.random_configuration(4))
    left = RelativeKinematics(robot, "l_hand", "head", point=(0.1, 0, 0))
    right = RelativeKinematics(robot, "r_hand", "head", "l_sole")
    x, J = np.empty(3), np.empty((3, robot.dof))
    position_kernel(*kernel_arrays(kin), *left.packs, x, J)
    np.testing.assert_array_equal(x, left.position(kin).x)
    np.testing.assert_array_equal(J, left.position(kin).J)
    P, G = np.empty((4, 3)), np.empty((6, robot.dof))
    transform_kernel(*kernel_arrays(kin), *right.packs, P, G)
    t = right.transform(kin)
    np.testing.assert_array_equal(P, np.vstack([t.R, t.p]))
    np.testing.assert_array_equal(G, np.vstack([t.JT, t.JR]))
    left_h = RelativeKinematics(robot, "l_hand", "head")
    right_h = RelativeKinematics(robot, "r_hand", "head")
    midpoint(*kernel_arrays(kin), *left_h.packs, *right_h.packs, x, J)
    np.testing.assert_allclose(x, 0.5 * (left_h.position(kin).x + right_h.position(kin).x), atol=1e-15)
    np.testing.assert_allclose(J, 0.5 * (left_h.position(kin).J + right_h.position(kin).J), atol=1e-15)
    for rel in (
        RelativeKinematics(robot, "l_hand", "support"),
        RelativeKinematics(robot, "l_hand", "head", "com"),
        RelativeKinematics(robot, None, com_bodies=["head"]),
    ):
        with pytest.raises(ParameterError, match="compiled packs need"):
            _ = rel.packs


def test_points_jacobians_kernel_equals_the_checked_method(robot):
    """The points' Jacobians from the compiled kernel and tree_arrays, as a criterion's
    own code calls them, are the Kinematics method's, exactly; after objects are added too."""
    from actionframes.model.geometry import Collision, Sphere

    for grown in (False, True):
        r = actionframes.load_robot("humanoid")
        if grown:
            r.add_object("ball", [Collision(Sphere(0.05))], position=(0.5, 0.0, 1.0), free=True)
        kin = r.kinematics(r.random_configuration(7))
        bodies = np.array(
            [r.body_index(b) for b in ("l_hand", "r_forearm", "head", "l_sole")]
            + ([r.body_index("ball")] if grown else [])
        )
        points = np.random.default_rng(1).normal(0.0, 0.5, (bodies.size, 3))
        parent, jtype, dof, body_node = tree_arrays(r)
        out = np.zeros((bodies.size, 3, r.dof))
        points_jacobians_kernel(parent, jtype, dof, *kernel_arrays(kin)[:2], body_node[bodies], points, out)
        np.testing.assert_array_equal(out, kin.points_jacobians(bodies, points))
        assert np.abs(out).max() > 0.1


def test_joints_moving_both_bodies_cancel_exactly(robot):
    """With F = the reference, J_T2 − J_T1 + r̃12 J_R1 is zero for the joints that move both."""
    kin = robot.kinematics(robot.random_configuration(3))
    ref = resolve_frame(robot, "r_hand")
    shared = sorted(set(robot.ancestor_dofs("l_hand")) & set(robot.ancestor_dofs("r_hand")))
    assert shared == list(range(6))  # the floating base
    for flavour in ("position", "euler", "pose", "polar"):
        rel = RelativeKinematics(robot, robot.body_index("l_hand"), ref, effector_axis=(1.0, 0.0, 0.0))
        _, J = getattr(rel, flavour)(kin)
        assert np.all(J[:, shared] == 0.0), flavour
        legs = [robot.joint_index(n) for n in ("l_knee", "r_hip_pitch", "head_pan")]
        assert np.all(J[:, legs] == 0.0), flavour
    # expressed in the head, the head's joints move x (the frame turns), the base's still not
    rel = RelativeKinematics(robot, robot.body_index("l_hand"), ref, resolve_frame(robot, "head"))
    J = rel.position(kin).J
    assert np.abs(J[:, robot.joint_index("head_pan")]).max() > 1e-3
    assert np.abs(J[:, shared]).max() < 1e-12


def test_fixed_body_reference_has_no_columns(robot):
    r = actionframes.load_robot("humanoid")
    r.add_object("table", parent=None, position=(0.4, 0.0, 0.7), rpy=(0.0, 0.0, 0.3))
    table = resolve_frame(r, "table")
    assert table.fixed
    kin = r.kinematics(r.random_configuration(1))
    x, J = RelativeKinematics(r, r.body_index("r_hand"), table).position(kin)
    x_ref, J_ref = reference_position(kin, "r_hand", (0, 0, 0), table, table)
    np.testing.assert_allclose(x, x_ref, atol=1e-12)
    np.testing.assert_allclose(J, J_ref, atol=1e-12)


def test_com_effector(robot):
    kin = robot.kinematics(robot.random_configuration(2))
    bodies = robot._robot_bodies[robot._mass[robot._robot_bodies] > 0]
    rel = RelativeKinematics(robot, None, resolve_frame(robot, "world"), com_bodies=bodies)
    x, J = rel.position(kin)
    np.testing.assert_allclose(x, kin.com(), atol=1e-12)
    np.testing.assert_allclose(J, kin.com_jacobian(), atol=1e-12)
    with pytest.raises(ParameterError, match="orientation"):
        rel.evaluator("euler")


def test_evaluation_is_typed_and_fresh(robot):
    rel = RelativeKinematics(robot, robot.body_index("head"), resolve_frame(robot, "world"))
    kin = robot.kinematics(robot.q_home)
    a, b = rel.position(kin), rel.position(kin)
    assert isinstance(a, Evaluation) and a.x.shape == (3,) and a.J.shape == (3, robot.dof)
    assert a.J is not b.J and np.array_equal(a.J, b.J)
    with pytest.raises(ParameterError, match="flavour"):
        rel.evaluator("quaternion")


def test_frame_blocks_fallback(robot):
    kin = robot.kinematics(robot.random_configuration(0))
    P, G = frame_blocks(MidHandsFrame(robot), kin)
    np.testing.assert_allclose(P[:3], kin.rotation("head"))
    np.testing.assert_allclose(G[3:], kin.jacobian("head")[3:])
    P, G = frame_blocks(FixedTiltedFrame(robot), kin)  # no Jacobians asked for
    assert not G.any()
    support = resolve_frame(robot, "support")
    P, G = frame_blocks(support, kin)
    np.testing.assert_array_equal(P[3], support.pose(kin).p)


def test_same_rotation(robot):
    head, gaze, world = (resolve_frame(robot, s) for s in ("head", "gaze", "world"))
    assert same_rotation(head, head) and same_rotation(head, gaze)
    assert not same_rotation(head, world)
    assert not same_rotation(head, resolve_frame(robot, {"frame": "body", "body": "head", "rpy": (0, 0, 0.1)}))
    assert same_rotation(head, resolve_frame(robot, {"frame": "body", "body": "head", "position": (1, 2, 3)}))
    assert not same_rotation(resolve_frame(robot, "support"), resolve_frame(robot, {"frame": "support"}))


# -- rotation helpers --------------------------------------------------------------------------
angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(a=angle, b=st.floats(-math.pi / 2, math.pi / 2), c=angle)
def test_euler_round_trip(a, b, c):
    R = xyz_euler_to_matrix((a, b, c))
    np.testing.assert_allclose(R, rot_x(a) @ rot_y(b) @ rot_z(c), atol=1e-15)  # the floating base's order
    e = matrix_to_xyz_euler(R)
    assert -math.pi / 2 <= e[1] <= math.pi / 2
    np.testing.assert_allclose(xyz_euler_to_matrix(e), R, atol=1e-13)


@pytest.mark.parametrize("b", [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9, -math.pi / 2 + 1e-7])
def test_euler_at_and_near_gimbal_lock(b):
    for a, c in [(0.3, -1.1), (2.9, 3.0), (-3.1, 0.2)]:
        R = xyz_euler_to_matrix((a, b, c))
        np.testing.assert_allclose(xyz_euler_to_matrix(matrix_to_xyz_euler(R)), R, atol=1e-13)


@settings(max_examples=200, deadline=None)
@given(axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1), theta=st.floats(0.0, math.pi))
def test_rotation_log_inverts_exp(axis, theta):
    k = np.asarray(axis) / np.linalg.norm(axis)
    R = axis_angle_to_matrix(k, theta)
    w = rotation_vector(R)
    np.testing.assert_allclose(
        axis_angle_to_matrix(w / max(np.linalg.norm(w), 1e-300), np.linalg.norm(w)), R, atol=1e-9
    )


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-8, 1e-3, 1.0, math.pi - 1e-3, math.pi - 1e-8, math.pi])
def test_rotation_log_near_zero_and_half_turn(theta):
    k = np.array([0.48, -0.6, 0.64])
    w = rotation_vector(axis_angle_to_matrix(k, theta))
    if theta < math.pi:
        np.testing.assert_allclose(w, k * theta, atol=1e-9)
    else:  # a half turn about k or −k is the same rotation
        assert min(np.linalg.norm(w - k * theta), np.linalg.norm(w + k * theta)) < 1e-9


def test_euler_error_has_no_jump_across_the_wrap():
    current = np.array([0.2, -0.4, 3.1])
    targets = [np.array([0.2, -0.4, c]) for c in np.linspace(3.0, math.pi, 5)]
    targets += [np.array([0.2, -0.4, c]) for c in np.linspace(-math.pi, -3.0, 5)]
    errors = np.array([euler_error(t, current) for t in targets])
    assert np.abs(np.diff(errors, axis=0)).max() < 0.05  # steps of the target are ≤ 0.036 rad
    # and it is the rotation from current to target: R(t) = exp(e) R(c)
    for t, e in zip(targets, errors):
        Rc, Rt = xyz_euler_to_matrix(current), xyz_euler_to_matrix(t)
        np.testing.assert_allclose(axis_angle_to_matrix(e / np.linalg.norm(e), np.linalg.norm(e)) @ Rc, Rt, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(theta=st.floats(0, math.pi), phi=angle)
def test_polar_basis_is_a_rotation_around_the_axis(theta, phi):
    u, b1, b2 = polar_basis(theta, phi)
    B = np.column_stack([b1, b2, u])
    np.testing.assert_allclose(B.T @ B, np.eye(3), atol=1e-12)
    assert np.linalg.det(B) > 0
    np.testing.assert_allclose(
        u, [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)], atol=1e-15
    )


def test_polar_basis_at_the_north_pole_does_not_depend_on_phi():
    for phi in np.linspace(-math.pi, math.pi, 9):
        u, b1, b2 = polar_basis(0.0, phi)
        np.testing.assert_allclose((b1, b2, u), np.eye(3), atol=1e-15)


def test_polar_error_is_the_rotation_between_the_axes():
    rng = np.random.default_rng(0)
    for _ in range(50):
        c = np.array([rng.uniform(0, math.pi), rng.uniform(-math.pi, math.pi)])
        t = np.array([rng.uniform(0, math.pi), rng.uniform(-math.pi, math.pi)])
        uc, b1, b2 = polar_basis(*c)
        ut = polar_basis(*t)[0]
        e = polar_error(t, c)
        rho = e[0] * b1 + e[1] * b2
        np.testing.assert_allclose(np.linalg.norm(rho), math.acos(np.clip(uc @ ut, -1, 1)), atol=1e-7)
        if np.linalg.norm(rho) > 1e-9:
            np.testing.assert_allclose(
                axis_angle_to_matrix(rho / np.linalg.norm(rho), np.linalg.norm(rho)) @ uc, ut, atol=1e-9
            )
    assert np.array_equal(polar_error(c, c), [0.0, 0.0])
    # opposite axes: still a half turn, about b1
    e = polar_error(np.array([math.pi, 0.0]), np.array([0.0, 0.0]))
    np.testing.assert_allclose(e, [math.pi, 0.0], atol=1e-12)
