"""The whole-body solver: null space (J·N ≈ 0, task values kept, criteria descended), the
range-proportional metric, damping, activation blending, joint position and speed limits,
and finite output for any input (hypothesis)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import actionframes
from actionframes.control.solver import Solver, SolveResult
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01


@pytest.fixture(scope="module")
def tasks(robot):
    return [
        PoseTask(robot, effector="l_sole"),
        PoseTask(robot, effector="r_sole"),
        ComTask(robot, components="xy", reference="support"),
        PositionTask(robot, effector="r_hand_tip"),
    ]


def stack(tasks, kin):
    return np.concatenate([t.jacobian(kin) for t in tasks]), np.concatenate([t.value(kin) for t in tasks])


def inner_configuration(robot, seed):
    return robot.random_configuration(seed, margin=0.1)


# ----------------------------------------------------------------------------------------
# null space
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_JN_vanishes_and_N_is_a_projector(robot, tasks, seed):
    q = inner_configuration(robot, seed)
    kin = robot.kinematics(q)
    J, _ = stack(tasks, kin)
    exact = Solver(robot, damping=0.0).solve(J, np.zeros(J.shape[0]), q=q, dt=DT, nullspace=True)
    N = exact.N
    assert np.abs(J @ N).max() < 1e-9
    np.testing.assert_allclose(N @ N, N, atol=1e-9)
    # N W⁻¹ is symmetric positive semidefinite: the null-space step descends any criterion
    NW = N @ np.diag(1.0 / Solver(robot).W)
    np.testing.assert_allclose(NW, NW.T, atol=1e-9)
    assert np.linalg.eigvalsh(0.5 * (NW + NW.T)).min() > -1e-9
    # with damping λ, J·N is of the order λ²/σ²
    damped = Solver(robot, damping=1e-3).solve(J, np.zeros(J.shape[0]), q=q, dt=DT, nullspace=True)
    assert np.abs(J @ damped.N).max() < 1e-3


@pytest.mark.parametrize("seed", range(5))
def test_nullspace_motion_keeps_the_tasks_and_lowers_the_joint_limit_cost(robot, tasks, seed):
    q = inner_configuration(robot, seed)
    kin = robot.kinematics(q)
    J, x0 = stack(tasks, kin)
    jl = JointLimits(robot)
    v = jl.evaluate(kin)
    res = Solver(robot, damping=0.0, speed_fraction=None).solve(
        J, np.zeros(J.shape[0]), q=q, dt=DT, gradient=v.gradient, alpha=1.0
    )
    step = res.dq
    assert np.linalg.norm(step) > 0 and not res.locked
    np.testing.assert_allclose(step, res.nullspace_motion, atol=1e-15)
    changes = []
    for eps in (1.0, 0.1):
        kin_e = robot.kinematics(q + eps * step)
        _, x = stack(tasks, kin_e)
        err = np.concatenate(
            [
                t.error(x_t, x0_t)
                for t, x_t, x0_t in zip(
                    tasks,
                    np.split(x, np.cumsum([t.dim for t in tasks])[:-1]),
                    np.split(x0, np.cumsum([t.dim for t in tasks])[:-1]),
                )
            ]
        )
        changes.append(np.linalg.norm(err))
        # the joint-limit cost does not rise
        assert jl.cost(kin_e) <= v.cost + 1e-15
    # second order: ten times smaller step, a hundred times smaller change of the tasks
    assert changes[1] < 0.02 * changes[0] + 1e-13
    assert changes[0] < 1e-3 * np.linalg.norm(step) + 1e-12
    assert jl.cost(robot.kinematics(q + step)) < v.cost


# ----------------------------------------------------------------------------------------
# metric
# ----------------------------------------------------------------------------------------
def test_metric_is_range_proportional(robot):
    s = Solver(robot)
    real = [j.index for j in robot.joints if not j.virtual]
    r = (robot.q_max - robot.q_min)[real]
    Winv = 1.0 / s.W[real]
    np.testing.assert_allclose(Winv / Winv.mean(), r / r.mean(), rtol=1e-12)
    assert Winv.mean() == pytest.approx(1.0)
    assert s.joint_weights["base_x"] == 1.0 and s.joint_weights["base_rz"] == 1.0
    # a 1-row task moving two joints alike is shared in proportion to their ranges
    i, k = robot.joint_index("r_shoulder_pitch"), robot.joint_index("head_tilt")
    J = np.zeros((1, robot.dof))
    J[0, [i, k]] = 1.0
    q = robot.q_home
    dq = Solver(robot, damping=0.0).solve(J, [0.01], q=q, dt=DT).dq
    assert dq[i] / dq[k] == pytest.approx((robot.q_max[i] - robot.q_min[i]) / (robot.q_max[k] - robot.q_min[k]))
    assert dq[i] + dq[k] == pytest.approx(0.01)


def test_metric_overrides(robot):
    s = Solver(robot, joint_weights={"base_*": 10.0, "r_elbow": 0.5}, base_weights=(2.0, 3.0))
    w = s.joint_weights
    assert w["base_x"] == w["base_rz"] == 10.0 and w["r_elbow"] == 0.5
    s2 = Solver(robot, base_weights=(2.0, 3.0))
    assert s2.joint_weights["base_y"] == 2.0 and s2.joint_weights["base_ry"] == 3.0
    with pytest.raises(UnknownNameError, match="r_elbw"):
        Solver(robot, joint_weights={"r_elbw": 1.0})
    with pytest.raises(ParameterError, match="joint_weights"):
        Solver(robot, joint_weights={"r_elbow": 0.0})
    with pytest.raises(ParameterError, match="damping"):
        Solver(robot, damping="lots")
    with pytest.raises(ParameterError, match="speed_fraction"):
        Solver(robot, speed_fraction=2.0)


def test_uncontrolled_dofs_stay_put():
    robot = actionframes.load_robot("humanoid")
    from actionframes.model.geometry import Collision, Sphere

    robot.add_object("ball", [Collision(Sphere(0.1))], position=(0.5, 0.0, 0.8), free=True)
    task = PositionTask(robot, effector="ball", reference="r_hand_tip")  # moves only through the arm
    kin = robot.kinematics(robot.q_home)
    res = Solver(robot).solve(task.jacobian(kin), [0.01, 0.0, 0.0], q=robot.q_home, dt=DT)
    ball = [robot.joint_index(f"ball_{s}") for s in ("x", "y", "z", "rx", "ry", "rz")]
    assert not np.any(res.dq[ball]) and np.linalg.norm(res.dq) > 0


# ----------------------------------------------------------------------------------------
# damping, weights, activation
# ----------------------------------------------------------------------------------------
def stretched(robot):
    q = robot.q_home.copy()
    for j in ("r_elbow", "r_wrist_pitch", "r_wrist_yaw", "r_wrist_roll", "r_shoulder_roll", "r_shoulder_yaw"):
        q[robot.joint_index(j)] = 0.0
    return q


def test_damping_keeps_singular_and_conflicting_tasks_bounded(robot):
    q = stretched(robot)
    kin = robot.kinematics(q)
    arm = PositionTask(robot, effector="r_hand_tip", reference="upper_body")  # stretched: singular
    J = arm.jacobian(kin)
    along = -arm.value(kin) / np.linalg.norm(arm.value(kin))  # pull along the arm: out of reach
    for damping in (0.0, 1e-2, "adaptive"):
        res = Solver(robot, damping=damping, speed_fraction=None).solve(J, -0.05 * along, q=q, dt=DT)
        assert np.all(np.isfinite(res.dq))
        assert np.linalg.norm(res.dq) < 100.0
    s = Solver(robot, damping=0.05, speed_fraction=None)
    res = s.solve(J, -0.05 * along, q=q, dt=DT)
    assert np.linalg.norm(np.sqrt(s.W) * res.dq) <= 0.05 / (2 * 0.05) + 1e-9  # |J#| ≤ 1/(2λ) in the metric W
    assert np.linalg.norm(res.achieved) < 0.05 and res.tracking_ratio < 1.0
    adaptive = Solver(robot, damping="adaptive").solve(J, -0.05 * along, q=q, dt=DT)
    assert adaptive.damping > 1e-3  # damping rose near the singularity
    J_home = PositionTask(robot, effector="r_hand_tip").jacobian(robot.kinematics(robot.q_home))
    relaxed = Solver(robot, damping="adaptive").solve(J_home, -0.05 * along, q=robot.q_home, dt=DT)
    assert relaxed.damping == pytest.approx(1e-3)
    # two tasks asking opposite things of the same point: finite, a compromise
    hand = PositionTask(robot, effector="r_hand_tip")
    J2 = np.concatenate([hand.jacobian(kin), hand.jacobian(kin)])
    res = Solver(robot).solve(J2, [0.02, 0, 0, -0.02, 0, 0], q=q, dt=DT)
    assert np.all(np.isfinite(res.dq)) and np.abs(res.achieved).max() < 1e-3


def test_task_weights_decide_conflicts(robot):
    kin = robot.kinematics(robot.q_home)
    hand = PositionTask(robot, effector="r_hand_tip", components="x")
    J2 = np.concatenate([hand.jacobian(kin)] * 2)
    res = Solver(robot, damping=0.01).solve(J2, [0.02, -0.02], q=robot.q_home, dt=DT, task_weights=[10.0, 1.0])
    assert res.achieved[0] > 0.01  # the heavier row wins
    even = Solver(robot, damping=0.01).solve(J2, [0.02, -0.02], q=robot.q_home, dt=DT)
    assert abs(even.achieved[0]) < 1e-6


def test_activation_blends_continuously(robot, tasks):
    q = inner_configuration(robot, 7)
    kin = robot.kinematics(q)
    J, _ = stack(tasks, kin)
    m = J.shape[0]
    rng = np.random.default_rng(0)
    dx = rng.normal(size=m) * 0.005
    g = JointLimits(robot).gradient(kin)
    s = Solver(robot, speed_fraction=None)
    hand = slice(m - 3, m)

    def dq(a):
        act = np.ones(m)
        act[hand] = a
        return s.solve(J, dx, q=q, dt=DT, gradient=g, activation=act).dq

    grid = np.linspace(0.0, 1.0, 201)
    steps = np.array([dq(a) for a in grid])
    # continuous everywhere, ends included: the change shrinks in proportion to Δa
    for a0 in (0.0, 0.25, 0.5, 0.9, 0.99, 1.0):
        sign = -1.0 if a0 == 1.0 else 1.0
        coarse = np.linalg.norm(dq(a0 + sign * 1e-3) - dq(a0))
        finer = np.linalg.norm(dq(a0 + sign * 1e-5) - dq(a0))
        assert finer < 0.03 * coarse + 1e-13, a0
    assert np.all(np.isfinite(steps))
    # a = 0: as if the rows were not there; a = 1: the plain solution
    without = s.solve(J[:-3], dx[:-3], q=q, dt=DT, gradient=g).dq
    np.testing.assert_allclose(steps[0], without, atol=1e-12)
    np.testing.assert_allclose(steps[-1], s.solve(J, dx, q=q, dt=DT, gradient=g).dq, atol=1e-15)
    # an isolated row achieves the fraction a of its request (up to damping)
    one = PositionTask(robot, effector="head", components="z")
    r = Solver(robot, damping=0.0).solve(one.jacobian(kin), [0.01], q=q, dt=DT, activation=[0.3])
    assert r.achieved[0] == pytest.approx(0.003, rel=1e-9)


# ----------------------------------------------------------------------------------------
# limits
# ----------------------------------------------------------------------------------------
def test_joint_at_its_limit_is_locked_and_the_rest_resolved(robot):
    q = robot.q_home.copy()
    e = robot.joint_index("r_elbow")
    q[e] = robot.q_max[e]  # straight
    kin = robot.kinematics(q)
    hand = PositionTask(robot, effector="r_hand_tip", reference="upper_body")
    J = hand.jacobian(kin)
    # ask for the motion that the elbow alone would give by extending further
    col = J[:, e]
    dx = 0.01 * col / np.linalg.norm(col)
    res = Solver(robot, damping=1e-4).solve(J, dx, q=q, dt=DT)
    assert "r_elbow" in res.locked and res.iterations >= 2
    assert q[e] + res.dq[e] <= robot.q_max[e]
    np.testing.assert_allclose(res.achieved, dx, atol=1e-5)  # the other arm joints take over


def shared_reach(robot, solver, *, speed=3.0, duration=1.0, dt=1e-3, tilt=0.25):
    """A 1-row task x = q_shoulder + q_tilt (r_shoulder_pitch and head_tilt) moved at
    ``speed`` [rad/s], head_tilt starting at ``tilt`` [rad]: by the metric head_tilt takes
    1/6 of the motion and would run into its upper limit (0.52 rad) after ≈ 0.5 s; the
    shoulder can take everything. Returns both joints' speeds and the achieved task speed
    per tick, and the last q."""
    i, k = robot.joint_index("r_shoulder_pitch"), robot.joint_index("head_tilt")
    J = np.zeros((1, robot.dof))
    J[0, [i, k]] = 1.0
    q = robot.q_home.copy()
    q[k] = tilt
    speeds, achieved = [], []
    for _ in range(int(round(duration / dt))):
        r = solver.solve(J, [speed * dt], q=q, dt=dt)
        q = q + r.dq
        assert q[k] <= robot.q_max[k]
        speeds.append(r.dq[[i, k]] / dt)
        achieved.append(r.achieved[0] / dt)
    return np.array(speeds), np.array(achieved), q


def test_a_joint_meeting_its_limit_slows_down_smoothly_and_hands_over_its_share(robot):
    dt = 1e-3
    k = robot.joint_index("head_tilt")
    speeds, achieved, q = shared_reach(robot, Solver(robot), dt=dt)
    accel = np.abs(np.diff(speeds, axis=0)).max() / dt
    # head_tilt starts at 0.5 rad/s and is slowed to a tenth of that short of its limit,
    # the shoulder taking over, while the task moves at its 3 rad/s all the way
    assert speeds[0, 1] == pytest.approx(0.5, rel=1e-3) and speeds[-1, 1] < 0.05
    assert robot.q_max[k] - q[k] > 0.0
    np.testing.assert_allclose(achieved, 3.0, rtol=1e-3)
    assert accel < 2.0  # [rad/s²]: q̇ changes smoothly
    # braking alone (no weighting): the joint decelerates on its braking bound, at k·q̇ at most
    speeds, achieved, q = shared_reach(robot, Solver(robot, limit_zone=0.0), dt=dt)
    assert np.abs(np.diff(speeds, axis=0)).max() / dt <= 10.0 * 0.5 * 1.01
    np.testing.assert_allclose(achieved, 3.0, rtol=1e-3)
    assert 0.0 < robot.q_max[k] - q[k] < 0.01
    # the plain lock at the limit: q̇ of both joints jumps by 0.5 rad/s within a tick
    speeds, achieved, q = shared_reach(robot, Solver(robot, limit_rate=None, limit_zone=0.0), dt=dt)
    assert np.abs(np.diff(speeds, axis=0)).max() / dt > 0.3 / dt
    assert q[k] == robot.q_max[k]


def test_braking_bound_and_margin(robot):
    dt = 1e-3
    k = robot.joint_index("head_tilt")
    J = np.zeros((1, robot.dof))
    J[0, k] = 1.0  # head_tilt alone: it must give way to its bound
    for margin in (0.0, 0.05):
        s = Solver(robot, limit_rate=20.0, limit_margin=margin, limit_zone=0.0)
        q = robot.q_home.copy()
        q[k] = robot.q_max[k] - margin - 0.1
        for _ in range(50):
            r = s.solve(J, [0.01], q=q, dt=dt)  # 10 rad/s asked
            assert r.locked == ("head_tilt",)
            gap = robot.q_max[k] - margin - q[k]
            assert r.dq[k] == pytest.approx(20.0 * dt * gap, rel=1e-12)  # the distance shrinks by (1 − kΔt)
            q = q + r.dq
        assert q[k] < robot.q_max[k] - margin
    # within the margin, or on the limit: held, not pushed out
    q = robot.q_home.copy()
    q[k] = robot.q_max[k] - 0.01
    r = Solver(robot, limit_margin=0.05).solve(J, [0.01], q=q, dt=dt)
    assert r.dq[k] == 0.0 and "head_tilt" in r.locked
    r = Solver(robot, limit_margin=0.05).solve(J, [-0.001], q=q, dt=dt)
    assert r.dq[k] == pytest.approx(-0.001, rel=1e-3) and not r.locked  # moving away is free
    # the bound holds both ways and for any Δt: kΔt ≥ 1 brakes onto the limit itself
    q[k] = robot.q_min[k] + 0.1
    r = Solver(robot, limit_zone=0.0).solve(J, [-1.0], q=q, dt=dt)
    assert r.dq[k] == pytest.approx(-10.0 * dt * 0.1) and r.locked == ("head_tilt",)
    r = Solver(robot, limit_zone=0.0).solve(J, [-1.0], q=q, dt=0.5)
    assert r.dq[k] == pytest.approx(-0.1) and q[k] + r.dq[k] >= robot.q_min[k]


def test_weighting_acts_toward_the_limit_only(robot):
    i, k = robot.joint_index("r_shoulder_pitch"), robot.joint_index("head_tilt")
    J = np.zeros((1, robot.dof))
    J[0, [i, k]] = 1.0
    q = robot.q_home.copy()
    s = Solver(robot, damping=0.0, speed_fraction=None)
    nominal = s.W[i] / s.W[k]  # head_tilt's share relative to the shoulder's, W⁻¹ ratio
    b = s.limit_zone
    for d in (0.3, 0.15, 0.05, 0.01):
        q[k] = robot.q_max[k] - d
        up = s.solve(J, [1e-4], q=q, dt=0.01).dq
        down = s.solve(J, [-1e-4], q=q, dt=0.01).dq
        f = 1.0 if d >= b else d * d / (d * d + (b - d) ** 2)
        assert up[k] / up[i] == pytest.approx(nominal * f, rel=1e-9)  # W_kk = W⁰_kk (1 + ((b − d)/d)²)
        assert down[k] / down[i] == pytest.approx(nominal, rel=1e-9)  # moving away: nominal
        assert up[i] + up[k] == pytest.approx(1e-4) and down[i] + down[k] == pytest.approx(-1e-4)


def _objective_gradient(s, J, dx, q, dt, g, a):
    """∂F/∂Δq of the solver's objective (see the solver's docstring) on the controlled
    columns, with the bounds, as documented; for the KKT check below."""
    robot = s.robot
    c = s.cols
    Jc = J[:, c]
    W0 = s.W[c]
    B = np.sqrt(a)[:, None] * Jc
    D = (1.0 - a) * (Jc**2 / W0).sum(axis=1) + s.damping**2
    du = np.maximum(robot.q_max[c] - q[c] - s.limit_margin, 0.0)
    dl = np.maximum(q[c] - robot.q_min[c] - s.limit_margin, 0.0)
    b = s.limit_zone

    def f(d):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(d < b, d * d / (d * d + (b - d) ** 2), 1.0)

    k = min(1.0, s.limit_rate * dt)
    hi = np.minimum(k * du, np.maximum(robot.q_max[c] - q[c], 0.0))
    lo = np.maximum(-k * dl, np.minimum(robot.q_min[c] - q[c], 0.0))
    fup, fdn = f(du), f(dl)

    def grad(x):
        fx = np.where(x > 0, fup, fdn)
        Wx = np.where(x != 0, W0 / np.where(fx > 0, fx, 1.0), 0.0)
        r = (B @ x - np.sqrt(a) * dx) / D
        scale = np.abs(Wx * x) + np.abs(dt * g[c]) + np.abs(B.T) @ ((np.abs(B) @ np.abs(x) + np.abs(dx)) / D)
        return Wx * x + dt * g[c] + B.T @ r, scale

    return grad, lo, hi


@pytest.mark.parametrize("seed", range(40))
def test_the_step_is_the_constrained_minimiser(robot, tasks, seed):
    """KKT conditions of the strictly convex objective under the bounds: zero gradient on
    the free joints, pointing outward on the held ones; whatever the order in which the
    joints met their bounds, the step is the unique minimiser."""
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng)
    near = rng.random(robot.dof) < 0.25  # a quarter of the joints in their weighting zone
    near &= np.isfinite(robot.q_max - robot.q_min)  # (the base's rotation has no limits)
    lower = rng.random(robot.dof) < 0.5
    q = np.where(near & lower, robot.q_min + rng.uniform(0, 0.2, robot.dof), q)
    q = np.where(near & ~lower, robot.q_max - rng.uniform(0, 0.2, robot.dof), q)
    kin = robot.kinematics(q)
    J, _ = stack(tasks + [PositionTask(robot, effector="head")], kin)
    dx = rng.normal(size=J.shape[0]) * 0.005
    g = JointLimits(robot).gradient(kin) * rng.uniform(0, 3)
    a = rng.uniform(0.3, 1.0, J.shape[0]) if seed % 2 else np.ones(J.shape[0])
    s = Solver(robot, speed_fraction=None)
    res = s.solve(J, dx, q=q, dt=DT, gradient=g, activation=a)
    assert res.iterations < 24  # converged (well before the solver's cap)
    grad, lo, hi = _objective_gradient(s, J, dx, q, DT, g, a)
    x = res.dq[s.cols]
    G, size = grad(x)
    tol = 1e-7 * size + 1e-12
    at_hi = x >= hi - 1e-12
    at_lo = x <= lo + 1e-12
    free = ~at_hi & ~at_lo
    assert np.all(lo - 1e-15 <= x) and np.all(x <= hi + 1e-15)
    assert np.all(np.abs(G[free]) <= tol[free])
    assert np.all(G[at_hi & ~at_lo] <= tol[at_hi & ~at_lo])
    assert np.all(G[at_lo & ~at_hi] >= -tol[at_lo & ~at_hi])
    held = {robot.joints[int(s.cols[j])].name for j in np.flatnonzero((at_hi | at_lo) & (hi > lo))}
    assert set(res.locked) <= held | {robot.joints[int(s.cols[j])].name for j in np.flatnonzero(hi == lo)}


def test_limit_parameters_are_validated(robot):
    for kwargs, word in (
        ({"limit_rate": 0.0}, "limit_rate"),
        ({"limit_rate": -1.0}, "limit_rate"),
        ({"limit_rate": float("inf")}, "limit_rate"),
        ({"limit_margin": -0.1}, "limit_margin"),
        ({"limit_zone": float("nan")}, "limit_zone"),
        ({"limit_zone": "wide"}, "limit_zone"),
    ):
        with pytest.raises(ParameterError, match=word):
            Solver(robot, **kwargs)
    s = Solver(robot, limit_rate=None, limit_zone=0.0, limit_margin=0.01)
    assert s.limit_rate is None and s.limit_zone == 0.0 and s.limit_margin == 0.01
    assert "limit_rate=None" in repr(s)


def test_speed_limits_scale_the_step(robot, tasks):
    kin = robot.kinematics(robot.q_home)
    J, _ = stack(tasks, kin)
    dx = np.zeros(J.shape[0])
    dx[-3:] = [0.5, 0.0, 0.0]  # half a metre in one tick
    res = Solver(robot).solve(J, dx, q=robot.q_home, dt=DT)
    ratio = np.abs(res.dq) / (robot.velocity_limits * DT)
    assert res.speed_scale < 1.0
    assert ratio[np.isfinite(ratio)].max() == pytest.approx(1.0)
    half = Solver(robot, speed_fraction=0.5).solve(J, dx, q=robot.q_home, dt=DT)
    assert (np.abs(half.dq) / (robot.velocity_limits * DT))[6:].max() == pytest.approx(0.5)


def test_input_validation(robot):
    s = Solver(robot)
    with pytest.raises(ParameterError, match="shape"):
        s.solve(np.zeros((2, 3)), [0, 0], q=robot.q_home, dt=DT)
    with pytest.raises(ParameterError, match="dx"):
        s.solve(np.zeros((2, robot.dof)), [0], q=robot.q_home, dt=DT)
    with pytest.raises(ParameterError, match="dt"):
        s.solve(np.zeros((2, robot.dof)), [0, 0], q=robot.q_home, dt=0.0)
    res = s.solve(np.zeros((0, robot.dof)), [], q=robot.q_home, dt=DT, gradient=np.ones(robot.dof))
    assert isinstance(res, SolveResult) and np.linalg.norm(res.dq) > 0  # criteria alone


# ----------------------------------------------------------------------------------------
# finite and inside the limits, whatever comes in
# ----------------------------------------------------------------------------------------
SOLVERS = {}


def _solver(robot, kind):
    if kind not in SOLVERS:
        SOLVERS[kind] = Solver(robot, damping={"damped": 1e-2, "undamped": 0.0, "adaptive": "adaptive"}[kind])
    return SOLVERS[kind]


@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    seed=st.integers(0, 2**31 - 1),
    reach=st.floats(0.0, 3.0),
    stretch=st.booleans(),
    at_limits=st.booleans(),
    kind=st.sampled_from(["damped", "undamped", "adaptive"]),
    alpha=st.floats(0.0, 50.0),
)
def test_solver_output_is_finite_and_inside_the_limits(robot, tasks, seed, reach, stretch, at_limits, kind, alpha):
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng)
    if stretch:
        q = np.where(
            np.isin(
                np.arange(robot.dof), [robot.joint_index(j) for j in ("r_elbow", "r_wrist_pitch", "r_shoulder_roll")]
            ),
            0.0,
            q,
        )
    if at_limits:  # some joints exactly on a limit
        pick = (rng.random(robot.dof) < 0.3) & np.isfinite(robot.q_max - robot.q_min)
        q = np.where(pick, np.where(rng.random(robot.dof) < 0.5, robot.q_min, robot.q_max), q)
    kin = robot.kinematics(q)
    J, x = stack(tasks, kin)
    dx = rng.normal(size=J.shape[0]) * 0.01
    dx[-3:] = rng.normal(size=3) * reach  # up to metres away: unreachable
    g = JointLimits(robot).gradient(kin) + _collision(robot).gradient(kin)
    levels = {1: [12, J.shape[0] - 12], 3: [12, 2, J.shape[0] - 14]}.get(seed % 4)  # priorities, in half the cases
    res = _solver(robot, kind).solve(
        J,
        dx,
        q=q,
        dt=DT,
        gradient=g,
        alpha=alpha,
        levels=levels,
        activation=rng.uniform(0, 1, J.shape[0]) if seed % 3 == 0 else None,
    )
    assert np.all(np.isfinite(res.dq)) and np.all(np.isfinite(res.achieved))
    q1 = q + res.dq
    assert np.all(q1 >= robot.q_min) and np.all(q1 <= robot.q_max)
    v = robot.velocity_limits * DT
    assert np.all(np.abs(res.dq) <= v * (1 + 1e-12))


_COLLISION = {}


def _collision(robot):
    if "c" not in _COLLISION:
        _COLLISION["c"] = CollisionAvoidance(
            robot, groups=[["r_upper_arm", "r_forearm", "r_hand"], ["upper_body", "l_thigh", "r_thigh"]]
        )
    return _COLLISION["c"]


def test_an_acceleration_limit_bounds_the_change_of_the_step(robot, tasks):
    """|Δq − q̇Δt| ≤ a_max Δt² per joint (and the speed limits hold) whatever the request,
    except where a joint must brake for its position limit."""
    a_max, dt = 500.0, 0.001
    s = Solver(robot, acceleration_limit=a_max)
    rng = np.random.default_rng(5)
    for seed in range(20):
        q = inner_configuration(robot, seed)
        J, _ = stack(tasks, robot.kinematics(q))
        dx = rng.normal(size=J.shape[0]) * 0.05  # far more than a tick can give
        qd = rng.normal(size=robot.dof) * 0.5
        for levels in (None, [12, J.shape[0] - 12]):
            res = s.solve(J, dx, q=q, dt=dt, qd=qd, levels=levels)
            change = np.abs(res.dq - qd * dt)[s.cols]
            assert np.all(change <= a_max * dt * dt * (1 + 1e-9) + 1e-15), (seed, levels, change.max() / dt**2)
            assert np.all(np.abs(res.dq[s.cols]) <= s._vmax_dt(dt) * (1 + 1e-12) + 1e-15)
    plain = Solver(robot).solve(J, dx, q=q, dt=dt)
    assert np.abs(plain.dq[s.cols] / dt**2).max() > a_max  # without it, the step jumps
    with pytest.raises(ParameterError, match="acceleration_limit"):
        Solver(robot, acceleration_limit=0.0)
    with pytest.raises(ParameterError, match="qd"):
        s.solve(J, dx, q=q, dt=dt, qd=np.zeros(3))


@pytest.mark.parametrize("what", ["J", "dx", "gradient"])
def test_non_finite_inputs_are_refused(what):
    robot = actionframes.load_robot("humanoid")
    J, dx, g = np.zeros((1, robot.dof)), np.zeros(1), np.zeros(robot.dof)
    {"J": J[0], "dx": dx, "gradient": g}[what][0] = np.nan
    with pytest.raises(ParameterError, match=f"{what} must be finite"):
        Solver(robot).solve(J, dx, q=robot.q_home, dt=0.01, gradient=g)


@pytest.mark.parametrize("culprit", ["J", "dx", "gradient", "q", "activation", "task_weights", "alpha"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_input_is_named(robot, culprit, bad):
    """One compiled call checks all the inputs; the error still names the one at fault."""
    n, m = robot.dof, 3
    args = {
        "J": np.full((m, n), 0.1),
        "dx": np.full(m, 1e-3),
        "gradient": np.full(n, 0.01),
        "q": robot.random_configuration(0, margin=0.1),
        "activation": np.ones(m),
        "task_weights": np.ones(m),
        "alpha": 1.0,
    }
    if culprit == "alpha":
        args["alpha"] = bad
    else:
        args[culprit] = args[culprit].copy()
        args[culprit].reshape(-1)[-1] = bad
    J, dx, q = args.pop("J"), args.pop("dx"), args.pop("q")
    # (a NaN weight fails the check for weights > 0 first, which names it too)
    said = "must be > 0" if culprit == "task_weights" and np.isnan(bad) else "must be finite"
    with pytest.raises(ParameterError, match=rf"Solver.solve: {culprit} {said}"):
        Solver(robot).solve(J, dx, q=q, dt=DT, **args)


# ----------------------------------------------------------------------------------------
# the step does not depend on what the solver solved before
# ----------------------------------------------------------------------------------------
#: Solver settings of the history test: damping 0 (the exact solution, where a wrong set
#: shows most), damped, adaptive, with an acceleration bound (the bounds then exclude 0).
HISTORY_SOLVERS = {
    "undamped": {"damping": 0.0},
    "damped": {},
    "adaptive": {"damping": "adaptive"},
    "accelerating": {"acceleration_limit": 200.0},
}
HISTORY_LEVELS = (None, [12, 5], [6, 8, 3])
HISTORY_STATES = 48


def _history_states(robot, tasks):
    """Unrelated states (J, dx, q, qd, gradient): random configurations with a quarter of
    the joints in their weighting zone, requests from 0.3 mm to 30 mm per tick, so that
    from a few to most joints end on a bound."""
    if _STATES:
        return _STATES
    rng = np.random.default_rng(2910)
    out = _STATES
    finite = np.isfinite(robot.q_max - robot.q_min)
    for _ in range(HISTORY_STATES):
        q = robot.random_configuration(rng)
        near = (rng.random(robot.dof) < 0.25) & finite
        lower = rng.random(robot.dof) < 0.5
        q = np.where(near & lower, robot.q_min + rng.uniform(0, 0.2, robot.dof), q)
        q = np.where(near & ~lower, robot.q_max - rng.uniform(0, 0.2, robot.dof), q)
        kin = robot.kinematics(q)
        J, _ = stack(tasks, kin)
        dx = rng.normal(size=J.shape[0]) * 10 ** rng.uniform(-3.5, -1.5)
        qd = rng.normal(size=robot.dof) * 0.5
        out.append((J, dx, q, qd, JointLimits(robot).gradient(kin) * rng.uniform(0, 3)))
    return out


def _history_step(solver, state, levels):
    J, dx, q, qd, g = state
    return solver.solve(J, dx, q=q, dt=DT, gradient=g, levels=levels, qd=qd)


def test_a_right_guess_is_kept_and_a_wrong_one_repaired(robot, tasks):
    """The same state solved again (the warm start is that state's own held joints: a right
    guess, verified and kept, in fewer solves) and a state after an unrelated one (whose
    held joints are a wrong guess) both give the cold step."""
    rng = np.random.default_rng(29)
    cold_solves = warm_solves = held = 0
    previous = None
    for _ in range(20):
        q = robot.random_configuration(rng)
        kin = robot.kinematics(q)
        J, _ = stack(tasks, kin)
        dx = rng.normal(size=J.shape[0]) * 0.01
        g = JointLimits(robot).gradient(kin)
        cold = Solver(robot, damping=0.0).solve(J, dx, q=q, dt=DT, gradient=g)
        s = Solver(robot, damping=0.0)
        s.solve(J, dx, q=q, dt=DT, gradient=g)
        again = s.solve(J, dx, q=q, dt=DT, gradient=g)
        np.testing.assert_allclose(again.dq, cold.dq, rtol=0, atol=1e-12)
        cold_solves += cold.iterations
        warm_solves += again.iterations
        held += len(cold.locked)
        if previous is not None:
            s.solve(**previous)
            np.testing.assert_allclose(s.solve(J, dx, q=q, dt=DT, gradient=g).dq, cold.dq, rtol=0, atol=1e-12)
        previous = {"J": J, "dx": -dx, "q": q, "dt": DT, "gradient": -g}
    assert held > 20 and warm_solves < cold_solves


@settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    kind=st.sampled_from(sorted(HISTORY_SOLVERS)),
    levels=st.sampled_from(range(len(HISTORY_LEVELS))),
    sequence=st.lists(st.integers(0, HISTORY_STATES - 1), min_size=2, max_size=6),
)
def test_a_shared_solver_gives_every_state_the_step_of_a_fresh_one(robot, tasks, kind, levels, sequence):
    """A solver reused over unrelated states (a reset, set_state, an IK loop over many
    starts) steps exactly as a fresh solver on each: the warm start is only a guess."""
    settings_ = HISTORY_SOLVERS[kind]
    lv = HISTORY_LEVELS[levels]
    history_states = _history_states(robot, tasks)
    shared = Solver(robot, **settings_)
    for i in sequence:
        key = (kind, levels, i)
        if key not in _FRESH:
            _FRESH[key] = _history_step(Solver(robot, **settings_), history_states[i], lv)
        fresh = _FRESH[key]
        got = _history_step(shared, history_states[i], lv)
        np.testing.assert_allclose(got.dq, fresh.dq, rtol=0, atol=1e-12, err_msg=f"state {i} of {sequence}")


_FRESH: dict = {}
_STATES: list = []


@pytest.mark.parametrize(
    ("culprit", "big"),
    [("J", 1e200), ("J", 1e160), ("dx", 1e305), ("gradient", 1e305), ("task_weights", 1e305), ("alpha", 1e305)],
)
def test_inputs_whose_products_overflow_are_refused_and_named(robot, culprit, big):
    """Finite inputs whose products leave the floats' range (a Jacobian of 1e200 entries
    gives NaN steps otherwise) are refused, the error naming them; the same inputs scaled
    into range are solved."""
    n, m = robot.dof, 3
    args = {
        "J": np.full((m, n), 0.1),
        "dx": np.full(m, 1e-3),
        "gradient": np.full(n, 0.01),
        "task_weights": np.ones(m),
        "alpha": 1.0,
    }
    q = robot.random_configuration(0, margin=0.1)
    fine = Solver(robot).solve(args.pop("J"), args.pop("dx"), q=q, dt=DT, **args)
    assert np.all(np.isfinite(fine.dq))
    args = {
        "J": np.full((m, n), 0.1),
        "dx": np.full(m, 1e-3),
        "gradient": np.full(n, 0.01),
        "task_weights": np.ones(m),
        "alpha": 1.0,
    }
    args[culprit] = args[culprit] * big
    J, dx = args.pop("J"), args.pop("dx")
    with pytest.raises(ParameterError, match=rf"Solver.solve: the products of .*{culprit} \(largest"):
        Solver(robot).solve(J, dx, q=q, dt=DT, **args)
    with pytest.raises(ParameterError, match=culprit):
        Solver(robot).solve(J, dx, q=q, dt=DT, levels=[1, 2], **args)


ONE_SIGNATURE = """
import numpy as np

import actionframes
from actionframes.control import solver as S

robot = actionframes.load_robot("planar_arm")
sv = S.Solver(robot)
rng = np.random.default_rng(0)
for writable in (True, False, True):
    J, dx, g = rng.normal(size=(2, robot.dof)), rng.normal(size=2) * 1e-3, rng.normal(size=robot.dof)
    q, w, a = robot.q_home.copy(), np.ones(2), np.full(2, 0.5)
    for v in (J, dx, g, q, w, a):
        v.flags.writeable = writable
    sv.solve(J, dx, q=q, dt=0.01, gradient=g, task_weights=w, activation=a)
    sv.solve(J, dx, q=q, dt=0.01)
    sv.solve(J, dx, q=q, dt=0.01, gradient=g, levels=[1, 1])
print(len(S.solve_kernel.signatures), len(S._inputs_fit.signatures), len(S.levels_kernel.signatures))
"""


def test_the_solver_compiles_each_kernel_once_whatever_the_inputs_write_flags():
    """numba compiles a kernel again for every combination of its array arguments' write
    flags (a minute of compiling each for the solver's); the solver passes them all read-only."""
    done = subprocess.run([sys.executable, "-c", ONE_SIGNATURE], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["1", "1", "1"], done.stdout
