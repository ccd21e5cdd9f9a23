"""Null-space criteria: gradients against finite differences (collision: in every zone),
the zones of paper eq. (7)–(8), parameter validation, and the distance task."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.model.geometry import Box, Collision, Sphere
from actionframes.plugins.criteria.collision import CollisionAvoidance, CollisionValue
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.criteria.rest_posture import RestPosture
from actionframes.plugins.tasks.distance import DistanceTask
from actionframes.testing import check_criterion_gradient, check_task_jacobian

ARM = ["r_upper_arm", "r_forearm", "r_hand"]
BODY = ["upper_body", "l_thigh", "r_thigh"]


def fresh():
    return actionframes.load_robot("humanoid")


# ----------------------------------------------------------------------------------------
# joint limits (eq. 6)
# ----------------------------------------------------------------------------------------
def test_joint_limits_gradient_and_defaults(humanoid):
    c = JointLimits(humanoid)
    names = [humanoid.joints[i].name for i in c.joints]
    assert "base_x" not in names and "r_elbow" in names and len(names) == 29
    check_criterion_gradient(c, humanoid, configurations=10)
    # zero at the centres of the ranges, eq. (6) elsewhere
    q = humanoid.q_home.copy()
    q[c.joints] = 0.5 * (humanoid.q_min + humanoid.q_max)[c.joints]
    assert c.cost(humanoid.kinematics(q)) == pytest.approx(0.0, abs=1e-15)
    q2 = humanoid.random_configuration(1)
    r = humanoid.q_max - humanoid.q_min
    expected = 0.5 * sum(((q2[i] - 0.5 * (humanoid.q_min[i] + humanoid.q_max[i])) / r[i]) ** 2 for i in c.joints)
    assert c.cost(humanoid.kinematics(q2)) == pytest.approx(expected, rel=1e-12)


def test_joint_limits_q0_and_joints(humanoid):
    c = JointLimits(humanoid, joints=["r_elbow", "r_knee"], q0={"r_elbow": -0.3}, weight=2.0)
    q = humanoid.q_home.copy()
    q[humanoid.joint_index("r_elbow")] = -0.3
    q[humanoid.joint_index("r_knee")] = 0.5 * humanoid.q_max[humanoid.joint_index("r_knee")]
    v = c.evaluate(humanoid.kinematics(q))
    assert v.cost == pytest.approx(0.0, abs=1e-15) and not np.any(v.gradient)
    home = JointLimits(humanoid, q0="home")
    assert home.cost(humanoid.kinematics(humanoid.q_home)) == pytest.approx(0.0, abs=1e-15)
    check_criterion_gradient(c, humanoid, configurations=3)


def test_joint_limits_validation(humanoid):
    with pytest.raises(UnknownNameError, match="r_elbw.*joints.*JointLimits"):
        JointLimits(humanoid, joints=["r_elbw"])
    with pytest.raises(ParameterError, match="'q0'"):
        JointLimits(humanoid, joints=["r_elbow"], q0={"l_knee": 0.1})
    with pytest.raises(ParameterError, match="'q0'"):
        JointLimits(humanoid, q0="centre")
    with pytest.raises(ParameterError, match="weight"):
        JointLimits(humanoid, weight=0.0)
    with pytest.raises(ParameterError, match="twice"):
        JointLimits(humanoid, joints=["r_elbow", "r_elbow"])


# ----------------------------------------------------------------------------------------
# rest posture
# ----------------------------------------------------------------------------------------
def test_rest_posture(humanoid):
    c = RestPosture(humanoid, joint_weights={"r_elbow": 3.0}, posture={"head_pan": 0.2})
    check_criterion_gradient(c, humanoid, configurations=5)
    q = humanoid.q_home.copy()
    q[humanoid.joint_index("head_pan")] = 0.2
    assert c.cost(humanoid.kinematics(q)) == pytest.approx(0.0, abs=1e-15)
    i = humanoid.joint_index("r_elbow")
    q[i] += 0.1
    r = humanoid.q_max[i] - humanoid.q_min[i]
    assert c.cost(humanoid.kinematics(q)) == pytest.approx(0.5 * 3.0 * (0.1 / r) ** 2)
    raw = RestPosture(humanoid, normalize=False, joints=["r_elbow"])
    assert raw.cost(humanoid.kinematics(q)) == pytest.approx(0.5 * 0.1**2)
    with pytest.raises(ParameterError, match="joint_weights"):
        RestPosture(humanoid, joint_weights={"r_elbow": -1.0})
    with pytest.raises(UnknownNameError, match="posture"):
        RestPosture(humanoid, posture={"nope": 0.0})


# ----------------------------------------------------------------------------------------
# collision (eq. 7–15)
# ----------------------------------------------------------------------------------------
def hand_obstacle_robot(offset, radius=0.05, shape=None):
    """A humanoid with a world-fixed obstacle at ``offset`` from the right hand tip (home pose)."""
    robot = fresh()
    kin = robot.kinematics(robot.q_home)
    p = kin.position("r_hand_tip") + np.asarray(offset)
    robot.add_object("obstacle", [Collision(shape or Sphere(radius))], position=p)
    return robot


def zone_configurations(robot, criterion, lo, hi, n=4, seed=0):
    """Configurations near home whose (single) pair distance lies in (lo, hi)."""
    rng = np.random.default_rng(seed)
    out = []
    arm = [
        robot.joint_index(f"r_{j}")
        for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_yaw", "wrist_pitch", "wrist_roll")
    ]
    for _ in range(2000):
        q = robot.q_home.copy()
        q[arm] += rng.uniform(-0.03, 0.03, len(arm))
        q = np.clip(q, robot.q_min, robot.q_max)
        d = criterion.distances(robot.kinematics(q))[0]
        if lo < d < hi:
            out.append(q)
            if len(out) == n:
                return out
    raise AssertionError(f"no configuration with distance in ({lo}, {hi})")


@pytest.mark.parametrize(
    "zone,d,lo,hi",
    [
        ("zero", 0.2, 0.105, 0.3),
        ("parabolic", 0.05, 0.005, 0.095),
        ("linear", -0.02, -0.04, -0.005),
        ("deep", -0.09, -0.15, -0.06),
    ],
)
def test_collision_gradient_in_every_zone(zone, d, lo, hi):
    """Robot hand against a fixed obstacle placed so the distance lands in each zone
    (deep: deeper than the hand capsule's radius)."""
    robot = obstacle_at_distance(d, radius=0.1 if zone == "deep" else 0.05)
    c = CollisionAvoidance(robot, pairs=[["r_hand", "obstacle"]], d_B=0.1, s=50.0, center_weight=0.5)
    qs = zone_configurations(robot, c, lo, hi)
    report = check_criterion_gradient(c, robot, configurations=qs, rtol=1e-5, atol=1e-6)
    v = c.evaluate(robot.kinematics(qs[0]))
    if zone == "zero":
        assert v.cost == 0.0 and not np.any(v.gradient)
    else:
        assert v.cost > 0 and np.linalg.norm(v.gradient) > 0 and report.entries > 0


def obstacle_at_distance(d_target, radius=0.05):
    """A humanoid at home with a sphere obstacle whose closest distance to the right hand is
    ``d_target`` (moved along the contact normal from a first placement)."""
    probe = hand_obstacle_robot((0.0, 0.0, -0.2), radius)
    kin = probe.kinematics(probe.q_home)
    # d_B beyond the probe's distance: a pair farther than d_B is culled, its points inexact
    v = CollisionAvoidance(probe, pairs=[["r_hand", "obstacle"]], d_B=1.0).evaluate(kin)
    n = (v.points_b[0] - v.points_a[0]) / v.distances[0]
    robot = fresh()
    robot.add_object(
        "obstacle", [Collision(Sphere(radius))], position=kin.position("obstacle") + (d_target - v.distances[0]) * n
    )
    return robot


def test_collision_gradient_with_the_hand_axis_inside_a_box():
    """Deep penetration where the capsule's axis crosses the box (the SAT branch)."""
    robot = fresh()
    kin = robot.kinematics(robot.q_home)
    centre = kin.position("r_hand", robot.body("r_hand").collisions[0].p)
    robot.add_object(
        "block", [Collision(Box((0.12, 0.08, 0.1)))], position=centre + (0.02, 0.01, 0.0), rpy=(0.2, 0.1, 0.3)
    )
    c = CollisionAvoidance(robot, pairs=[["r_hand", "block"]], d_B=0.1, s=50.0, center_weight=0.5)
    qs = zone_configurations(robot, c, -0.2, -0.031)  # below −r: the axis is inside the box
    check_criterion_gradient(c, robot, configurations=qs)


def test_collision_cost_follows_eq_7_and_8():
    """The cost of one pair against the closed forms in every zone, and its continuity at
    d_p = 0 and d_p = d_B."""
    d_B, s, kappa = 0.1, 30.0, 0.7

    def cost(d_target):
        robot = obstacle_at_distance(d_target)
        c = CollisionAvoidance(robot, pairs=[["r_hand", "obstacle"]], d_B=d_B, s=s, center_weight=kappa)
        kin = robot.kinematics(robot.q_home)
        hand = robot.body("r_hand").collisions[0].p  # the hand's only shape: its centre
        dc = np.linalg.norm(kin.position("obstacle") - kin.position("r_hand", hand))
        return c.cost(kin), c.distances(kin)[0], dc

    for d in (-0.03, 0.0, 0.04, 0.0999, 0.1001, 0.15):
        H, dd, dc = cost(d)
        assert dd == pytest.approx(d, abs=1e-9)
        if dd < 0:
            expected = s * d_B * (d_B - 2 * dd) + kappa * np.exp(-dc)
        elif dd <= d_B:
            expected = s * (dd - d_B) ** 2 + kappa * (1 - dd / d_B) * np.exp(-dc)
        else:
            expected = 0.0
        assert H == pytest.approx(expected, rel=1e-9, abs=1e-12)
    for edge in (0.0, d_B):
        assert abs(cost(edge - 1e-7)[0] - cost(edge + 1e-7)[0]) < 1e-4


def test_collision_gradient_at_contact_uses_the_normal():
    """At d_p = 0 the closest points coincide; with the centre cost off g_p is C¹ there and
    the gradient (along the contact normal) still matches finite differences."""
    robot = obstacle_at_distance(0.0)
    c = CollisionAvoidance(robot, pairs=[["r_hand", "obstacle"]], center_weight=0.0)
    v = c.evaluate(robot.kinematics(robot.q_home))
    assert abs(v.distances[0]) < 1e-12 and np.allclose(v.points_a[0], v.points_b[0], atol=1e-12)
    assert np.all(np.isfinite(v.gradient)) and np.linalg.norm(v.gradient) > 0
    check_criterion_gradient(c, robot, configurations=[robot.q_home], rtol=1e-4, atol=1e-6)


def test_collision_robot_pairs_held_and_free_objects():
    robot = fresh()
    kin = robot.kinematics(robot.q_home)
    # a cup held in the right hand, a table fixed in the world, a ball moved from outside
    robot.add_object("cup", [Collision(Box((0.06, 0.06, 0.1)))], parent="r_hand", position=(0.0, 0.0, -0.12))
    robot.add_object(
        "table", [Collision(Box((0.6, 1.0, 0.05)))], position=kin.position("r_hand_tip") + (0.2, 0.0, -0.1)
    )
    robot.add_object(
        "ball", [Collision(Sphere(0.08))], position=kin.position("l_hand_tip") + (0.05, 0.0, 0.0), free=True
    )
    c = CollisionAvoidance(
        robot, pairs=[["cup", "table", 2.0], ["l_hand", "ball"]], groups=[ARM, BODY], d_B=0.3, s=20.0
    )
    assert ("cup", "table") in c.pair_names and ("r_forearm", "upper_body") in c.pair_names
    assert ("r_upper_arm", "upper_body") not in c.pair_names  # adjacent (through the shoulder links)
    check_criterion_gradient(c, robot, configurations=6, seed=3)
    v = c.evaluate(robot.kinematics(robot.q_home))
    assert isinstance(v, CollisionValue) and v.distances.shape == (len(c.pair_names),)
    assert v.min_distance == v.distances.min() and v.closest_pair in c.pair_names
    # the held cup moves with the arm joints, the table with nothing
    grad_cup = CollisionAvoidance(robot, pairs=[["cup", "table"]], d_B=0.5).gradient(robot.kinematics(robot.q_home))
    arm = [robot.joint_index(f"r_{j}") for j in ("shoulder_pitch", "elbow", "wrist_pitch")]
    assert np.linalg.norm(grad_cup[arm]) > 0
    assert not np.any(grad_cup[[robot.joint_index(j) for j in ("l_knee", "head_pan")]])


def test_collision_weights_and_validation(humanoid):
    a = CollisionAvoidance(humanoid, groups=[ARM, BODY], d_B=0.4)
    b = CollisionAvoidance(humanoid, groups=[ARM, BODY], d_B=0.4, pair_weights=[["r_hand", "upper_body", 3.0]])
    kin = humanoid.kinematics(humanoid.random_configuration(0))
    va, vb = a.evaluate(kin), b.evaluate(kin)
    single = CollisionAvoidance(humanoid, pairs=[["r_hand", "upper_body"]], d_B=0.4).cost(kin)
    assert vb.cost == pytest.approx(va.cost + 2.0 * single)
    assert CollisionAvoidance(humanoid, groups=[ARM, BODY], d_B=0.4, weight=2.0).cost(kin) == pytest.approx(2 * va.cost)
    with pytest.raises(UnknownNameError, match="r_hnd.*'pairs' of CollisionAvoidance"):
        CollisionAvoidance(humanoid, pairs=[["r_hnd", "upper_body"]])
    with pytest.raises(UnknownNameError, match="'groups'"):
        CollisionAvoidance(humanoid, groups=[["r_hand"], ["uper_body"]])
    with pytest.raises(ParameterError, match="'groups'"):
        CollisionAvoidance(humanoid, groups=[["r_hand"]])
    with pytest.raises(ParameterError, match="d_B"):
        CollisionAvoidance(humanoid, pairs=[["r_hand", "upper_body"]], d_B=0.0)
    with pytest.raises(ParameterError, match="'s'"):
        CollisionAvoidance(humanoid, pairs=[["r_hand", "upper_body"]], s=-1)
    with pytest.raises(ParameterError, match="give body pairs"):
        CollisionAvoidance(humanoid)
    with pytest.raises(ParameterError, match="no pair left"):
        CollisionAvoidance(humanoid, groups=[["r_upper_arm"], ["upper_body"]])
    with pytest.raises(ParameterError, match="no collision geometry"):
        CollisionAvoidance(humanoid, pairs=[["r_hand", "l_hip_yaw_link"]])
    with pytest.raises(ParameterError, match="not one of the criterion's pairs"):
        CollisionAvoidance(humanoid, pairs=[["r_hand", "upper_body"]], pair_weights=[["l_hand", "upper_body", 2]])
    with pytest.raises(ParameterError, match="same body"):
        CollisionAvoidance(humanoid, pairs=[["r_hand", "r_hand"]])


# ----------------------------------------------------------------------------------------
# distance task (eq. 11)
# ----------------------------------------------------------------------------------------
def test_distance_task(humanoid):
    t = DistanceTask(humanoid, effector="r_hand", reference="upper_body", target=0.05)
    check_task_jacobian(t, humanoid, configurations=10)
    kin = humanoid.kinematics(humanoid.random_configuration(2))
    d = t.value(kin)[0]
    p1, p2 = t.closest_points(kin)
    assert np.linalg.norm(p2 - p1) == pytest.approx(abs(d), abs=1e-12)
    c = CollisionAvoidance(humanoid, pairs=[["upper_body", "r_hand"]])
    assert c.distances(kin)[0] == pytest.approx(d, abs=1e-12)
    assert t.target.tolist() == [0.05]
    with pytest.raises(UnknownNameError, match="'reference' of DistanceTask"):
        DistanceTask(humanoid, effector="r_hand", reference="torso")
    with pytest.raises(ParameterError, match="no collision geometry"):
        DistanceTask(humanoid, effector="r_hand_tip", reference="upper_body")
    with pytest.raises(ParameterError, match="same body"):
        DistanceTask(humanoid, effector="r_hand", reference="r_hand")


def test_distance_task_penetrating_an_object():
    robot = hand_obstacle_robot((0.0, 0.0, -0.03), radius=0.06)
    t = DistanceTask(robot, effector="r_hand", reference="obstacle")
    assert t.value(robot.kinematics(robot.q_home))[0] < 0
    check_task_jacobian(t, robot, configurations=[robot.q_home])


# ----------------------------------------------------------------------------------------
# mesh links (convex hulls): the Panda of pybullet_data
# ----------------------------------------------------------------------------------------
PANDA_ARM = ["panda_link5", "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger"]
PANDA_BASE = ["panda_link0", "panda_link1", "panda_link2"]


@pytest.fixture(scope="module")
def panda():
    import os

    import pybullet_data

    from actionframes.model.robot import Robot

    return Robot.from_urdf(os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf"), floating_base=False)


def panda_configurations(panda, criterion, n, seed, low, high):
    """n random configurations whose smallest pair distance lies in (low, high) [m]."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = panda.random_configuration(rng)
        d = criterion.distances(panda.kinematics(q))
        if low < d.min() < high:
            out.append(q)
    return out


def test_collision_gradient_on_mesh_links(panda):
    """Mesh–mesh pairs (hulls), separated and penetrating: the gradient against central
    differences of the cost, with the cull on (d_B below most pair distances)."""
    c = CollisionAvoidance(panda, groups=[PANDA_ARM, PANDA_BASE], d_B=0.15, center_weight=0.5)
    qs = panda_configurations(panda, c, 6, seed=0, low=-0.05, high=0.0) + panda_configurations(
        panda, c, 6, seed=1, low=0.0, high=0.15
    )
    kins = [panda.kinematics(q) for q in qs]
    assert any(c.distances(k).min() < 0 for k in kins) and any(c.distances(k).min() > 0 for k in kins)
    assert any(c.evaluate(k).cost > 0 for k in kins)
    check_criterion_gradient(c, panda, configurations=qs, rtol=1e-4, atol=1e-5)


def test_distance_task_on_mesh_links(panda):
    t = DistanceTask(panda, effector="panda_hand", reference="panda_link0")
    c = CollisionAvoidance(panda, pairs=[["panda_link0", "panda_hand"]], d_B=10.0)
    qs = panda_configurations(panda, c, 8, seed=1, low=-0.05, high=0.6)
    check_task_jacobian(t, panda, configurations=qs, rtol=1e-4, atol=1e-6)
    kin = panda.kinematics(qs[0])
    p1, p2 = t.closest_points(kin)
    assert np.linalg.norm(p2 - p1) == pytest.approx(abs(t.value(kin)[0]), abs=1e-9)
    assert c.distances(kin)[0] == pytest.approx(t.value(kin)[0], abs=1e-12)


def test_collision_criterion_keeps_a_mesh_arm_off_the_torso():
    """The G1 (STL hulls) reaches across in front of its torso: without the criterion the
    elbow goes into the torso; with it the arm stays clear and the hand still arrives."""
    from real_robots import G1_URDF

    from actionframes.control.controller import Controller
    from actionframes.control.trajectory import LinearAttractor
    from actionframes.model.robot import Robot
    from actionframes.plugins.tasks.position import PositionTask

    g1 = Robot.from_urdf(G1_URDF, floating_base=False)
    arm = ["right_elbow_link", "right_wrist_roll_link", "right_wrist_pitch_link", "right_wrist_yaw_link"]
    body = ["torso_link", "pelvis_contour_link"]
    q0 = np.zeros(g1.dof)
    q0[g1.joint_index("right_elbow_joint")] = 1.0
    target = g1.kinematics(q0).position("torso_link") + np.array([0.12, 0.05, 0.0])

    def reach(alpha):
        c = Controller(g1, q0=q0)
        c.add_task(
            "hand",
            PositionTask(g1, effector="right_wrist_yaw_link"),
            target=target,
            trajectory=LinearAttractor(tau=0.5),
        )
        c.add_criterion(JointLimits(g1), alpha=1.0)
        c.add_criterion(CollisionAvoidance(g1, groups=[arm, body], d_B=0.05), alpha=alpha, name="collision")
        rec = c.run(4.0, 0.01)
        return min(r.criteria["collision"].min_distance for r in rec.results), rec.results[-1].goal_error("hand")

    blind, blind_error = reach(0.0)
    clear, error = reach(3.0)
    assert blind < -0.02  # the elbow inside the torso
    assert clear > 0.01
    assert error < 1e-3 and blind_error < 1e-3
