"""Strict task priorities: one level is the paper's eq. 4–5, two levels are the textbook
recursion (Siciliano–Slotine with the metric W), a lower level never disturbs a higher one
(also at the joint limits), and an unreachable reach at priority 1 leaves the planted feet
and the COM in place while getting as close as a constrained optimiser (SciPy's SLSQP)
says the feet and COM allow."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from actionframes.control.controller import Controller
from actionframes.control.solver import NULLSPACE_ZONE, Solver
from actionframes.control.trajectory import LinearAttractor
from actionframes.errors import ParameterError
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01
FAR = np.array((1.5, -0.5, 1.2))  # 1.5 m from the right hand: out of reach with the feet planted
FREE = dict(lock_limits=False, limit_rate=None, limit_zone=0.0, speed_fraction=None)  # the plain formulas


def stacked(robot, q):
    kin = robot.kinematics(q)
    tasks = [
        PoseTask(robot, effector="l_sole"),
        PoseTask(robot, effector="r_sole"),
        ComTask(robot),
        PositionTask(robot, effector="r_hand_tip"),
    ]
    return np.concatenate([t.jacobian(kin) for t in tasks])  # 12 + 3 rows, then 3


def dls(J, Winv, dx, lam):
    """W⁻¹Jᵀ(JW⁻¹Jᵀ + λ²E)⁻¹ Δx and its projector E − W⁻¹Jᵀ(JW⁻¹Jᵀ + λ²E)⁻¹J."""
    G = Winv[:, None] * J.T
    Minv = np.linalg.inv(J @ G + lam**2 * np.eye(J.shape[0]))
    return G @ Minv @ dx, np.eye(J.shape[1]) - G @ Minv @ J


def test_one_level_is_eq_4_5(robot):
    """levels=[m] gives the plain solve, which is eq. 4–5 with damping (closed form)."""
    q = robot.random_configuration(3, margin=0.3)
    J = stacked(robot, q)
    rng = np.random.default_rng(1)
    dx, g = rng.normal(size=J.shape[0]) * 1e-3, rng.normal(size=robot.dof)
    s = Solver(robot, **FREE)
    one = s.solve(J, dx, q=q, dt=DT, gradient=g, levels=[J.shape[0]])
    plain = s.solve(J, dx, q=q, dt=DT, gradient=g)
    np.testing.assert_array_equal(one.dq, plain.dq)
    cols, Winv = s.cols, 1.0 / s.W[s.cols]
    step, N = dls(J[:, cols], Winv, dx, s.damping)
    expected = step + N @ (-DT * Winv * g[cols])
    np.testing.assert_allclose(one.dq[cols], expected, atol=1e-12)


def nullspace_lambda(M, lam_n):
    """The projectors' damping of a level of M = J P Jᵀ: 0 while its smallest singular value
    is at least NULLSPACE_ZONE·λ_N, rising smoothly to λ_N as it goes to 0."""
    zone = NULLSPACE_ZONE * lam_n
    smin = np.sqrt(max(np.linalg.eigvalsh(M)[0], 0.0))
    return 0.0 if smin >= zone else lam_n * np.sqrt(1.0 - (smin / zone) ** 2)


@pytest.mark.parametrize("singular", [False, True], ids=["regular", "near-singular top level"])
def test_two_levels_are_the_recursive_null_space_solution(robot, singular):
    """q̇ = q̇₁ + (J₂N₁)^{#W,λ}(Δx₂ − J₂q̇₁) + N₂z, N_k with the null-space damping λ_N
    near a level's singularity only: for a top level far from one (exact projector) and for
    one with two almost parallel rows (damped)."""
    q = robot.random_configuration(4, margin=0.3)
    J = stacked(robot, q)
    if singular:  # the COM's z row almost the y row: a smallest singular value of ~1e-4
        J[14] = J[13] + 1e-4 * J[12]
    rng = np.random.default_rng(2)
    dx, g = rng.normal(size=J.shape[0]) * 1e-3, rng.normal(size=robot.dof)
    s = Solver(robot, **FREE)
    res = s.solve(J, dx, q=q, dt=DT, gradient=g, levels=[15, 3], nullspace=True)
    cols, Winv = s.cols, 1.0 / s.W[s.cols]
    J1, J2 = J[:15, cols], J[15:, cols]
    q1, _ = dls(J1, Winv, dx[:15], s.damping)
    lam1 = nullspace_lambda((J1 * Winv) @ J1.T, s.nullspace_damping)
    assert (lam1 > 0.5 * s.nullspace_damping) if singular else lam1 == 0.0
    _, N1 = dls(J1, Winv, np.zeros(15), lam1)
    P1 = N1 * Winv  # N₁W⁻¹, symmetric
    M2 = J2 @ P1 @ J2.T
    q2 = P1 @ J2.T @ np.linalg.solve(M2 + s.damping**2 * np.eye(3), dx[15:] - J2 @ q1)
    lam2 = nullspace_lambda(M2, s.nullspace_damping)
    N2 = N1 - P1 @ J2.T @ np.linalg.solve(M2 + lam2**2 * np.eye(3), J2 @ N1)
    expected = q1 + q2 + N2 @ (-DT * Winv * g[cols])
    np.testing.assert_allclose(res.dq[cols], expected, atol=1e-10)
    np.testing.assert_allclose(res.N[np.ix_(cols, cols)], N2, atol=1e-10)
    # the levels' null space: to rounding away from a singularity, to the order of λ_N near one
    assert np.abs(J[:15] @ res.N).max() < (1e-4 if singular else 1e-9)


@pytest.mark.parametrize("limits", [False, True], ids=["free", "joint limits"])
def test_a_lower_level_does_not_disturb_a_higher_one(robot, limits):
    """The feet and COM achieve the same with and without a large, conflicting hand
    request below them; at one level the hand takes its share from them."""
    q = robot.q_home
    J = stacked(robot, q)
    dx = np.zeros(18)
    dx[:15] = np.random.default_rng(3).normal(size=15) * 1e-4
    dx[15:] = (0.3, -0.1, 0.2)  # far more than one tick can give
    s = Solver(robot, **({} if limits else FREE))
    alone = s.solve(J[:15], dx[:15], q=q, dt=DT)
    s.reset()
    two = s.solve(J, dx, q=q, dt=DT, levels=[15, 3])
    s.reset()
    one = s.solve(J, dx, q=q, dt=DT)
    # a higher level away from its singularities has an exact projector: nothing leaks
    # (with the damping λ_N everywhere: 1.6e-5 free, 1.4e-6 at the joint limits)
    assert np.abs(two.achieved[:15] - alone.achieved).max() < 1e-10
    assert np.abs(one.achieved[:15] - alone.achieved).max() > 1e-3  # the plain solve gives way
    assert np.linalg.norm(two.achieved[15:]) > 1e-3  # and the hand still moves
    if limits:
        assert np.all(q + two.dq <= robot.q_max + 1e-12) and np.all(q + two.dq >= robot.q_min - 1e-12)


def reach(robot, priority, dt=DT, duration=3.0):
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("com", ComTask(robot))
    c.add_task(
        "hand",
        PositionTask(robot, effector="r_hand_tip"),
        target=FAR,
        trajectory=LinearAttractor(tau=0.3),
        priority=priority,
    )
    c.add_criterion(JointLimits(robot), alpha=1.0)
    start = {n: c.tasks[n].value(c.kinematics) for n in ("l_foot", "r_foot", "com")}
    rec = c.run(duration, dt)
    drift = {n: max(np.abs(c.tasks[n].error(x, r.values[n])).max() for r in rec.results) for n, x in start.items()}
    return c, rec, drift


def constrained_optimum(robot):
    """The closest the hand gets to FAR with the feet and COM where they start and the
    joints in their limits: SciPy's SLSQP from the home pose."""
    up = [PoseTask(robot, effector="l_sole"), PoseTask(robot, effector="r_sole"), ComTask(robot)]
    hand = PositionTask(robot, effector="r_hand_tip")
    q0 = robot.q_home.copy()
    x0 = [t.value(robot.kinematics(q0)) for t in up]
    cols = np.flatnonzero(robot.controlled)

    def kin(v):
        q = q0.copy()
        q[cols] = v
        return robot.kinematics(q)

    def cost(v):
        k = kin(v)
        e = hand.value(k) - FAR
        return 0.5 * e @ e, (hand.jacobian(k).T @ e)[cols]

    res = minimize(
        cost,
        q0[cols],
        jac=True,
        method="SLSQP",
        bounds=list(zip(robot.q_min[cols], robot.q_max[cols])),
        constraints=[
            dict(
                type="eq",
                fun=lambda v: np.concatenate([t.error(x, t.value(kin(v))) for t, x in zip(up, x0)]),
                jac=lambda v: -np.concatenate([t.jacobian(kin(v)) for t in up])[:, cols],
            )
        ],
        options=dict(maxiter=500, ftol=1e-10),
    )
    assert res.success, res.message
    return float(np.linalg.norm(hand.value(kin(res.x)) - FAR))


def test_feet_and_com_hold_under_an_unreachable_reach(robot):
    c, rec, drift = reach(robot, priority=1)
    assert max(drift["l_foot"], drift["r_foot"]) < 1e-3  # [m] and [rad]
    assert drift["com"] < 5e-3
    final = float(np.linalg.norm(rec.results[-1].values["hand"] - FAR))
    best = constrained_optimum(robot)
    assert final < best + 5e-3, (final, best)  # as close as the feet and COM allow
    assert np.all(np.isfinite(rec.q))
    assert np.all(rec.q <= robot.q_max + 1e-12) and np.all(rec.q >= robot.q_min - 1e-12)


def test_at_one_level_the_same_reach_drags_the_feet(robot):
    """The same run with every task at priority 0: the reach pulls the feet and COM away."""
    _, _, drift = reach(robot, priority=0, duration=1.0)
    assert max(drift["l_foot"], drift["r_foot"]) > 1e-2
    assert drift["com"] > 5e-2


def test_priorities_are_validated(robot):
    c = Controller(robot)
    for bad in (-1, 1.5, True, "high", None):
        with pytest.raises(ParameterError, match="priority of task 'hand'"):
            c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), priority=bad)
    c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), priority=2)
    assert c.priority("hand") == 2
    c.set_priority("hand", 0)
    assert c.priority("hand") == 0
    s = Solver(robot)
    J = np.zeros((3, robot.dof))
    for bad in ([2], [1, -1, 3], [1.5, 1.5], "3"):
        with pytest.raises(ParameterError, match="levels"):
            s.solve(J, np.zeros(3), q=robot.q_home, dt=DT, levels=bad)


def test_priority_in_a_scenario(tmp_path):
    from actionframes.errors import ScenarioError
    from actionframes.scenario.definition import build, load

    text = """
[robot]
name = "humanoid"
[[tasks]]
name = "l_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "hand"
type = "position"
effector = "r_hand_tip"
priority = 1
"""
    f = tmp_path / "s.toml"
    f.write_text(text)
    built = build(load(f))
    assert built.controller.priority("hand") == 1 and built.controller.priority("l_foot") == 0
    f.write_text(text.replace("priority = 1", "priority = -1"))
    with pytest.raises(ScenarioError, match="priority"):
        load(f)
