"""The collision criterion's hard minimum distance ``d_min``: kept over a whole run by the
active set of actionframes.control.min_distance (its rows joined to the top priority level) with
the feet held, winning over the feet when they conflict, without effect on pairs beyond
it, its rows against finite differences, the scenario key and bad values."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes.control.controller import Controller
from actionframes.control.min_distance import keep_min_distances
from actionframes.control.solver import Solver
from actionframes.control.trajectory import LinearAttractor
from actionframes.descriptors.criterion import Criterion, CriterionValue, MinDistanceRows
from actionframes.errors import ParameterError, ScenarioError
from actionframes.model.geometry import Collision, Sphere
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask
from actionframes.scenario.definition import build, parse

DT = 0.01
D_MIN = 0.03
PAIR = ["r_hand", "obstacle"]


def obstacle_robot(offset=(0.15, 0.0, 0.0), radius=0.04):
    """A humanoid with a world-fixed sphere at ``offset`` [m] from the right hand tip (home pose)."""
    robot = actionframes.load_robot("humanoid")
    p = robot.kinematics(robot.q_home).position("r_hand_tip") + np.asarray(offset)
    robot.add_object("obstacle", [Collision(Sphere(radius))], position=p)
    return robot


def drive_hand(robot, criterion, alpha, goal_offset=(0.3, 0.0, 0.0), duration=3.0, hand_priority=1, solver=None):
    """Feet at priority 0, the hand tip driven straight to ``goal_offset`` at ``hand_priority``;
    returns the recording and the pair distance of every tick [m] (exact, uncut)."""
    c = Controller(robot, solver=solver)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task(
        "hand",
        hand,
        target=hand.value(c.kinematics) + np.asarray(goal_offset),
        trajectory=LinearAttractor(tau=0.3),
        priority=hand_priority,
    )
    c.add_criterion(criterion, alpha=alpha, name="collision")
    rec = c.run(duration, DT)
    d = np.array([criterion.distances(robot.kinematics(q))[0] for q in rec.q])
    return rec, d


def feet_drift(rec):
    """The largest position [m] and rotation [rad] error of either foot over the run."""
    e = np.array([[r.goal_errors[f] for f in ("l_foot", "r_foot")] for r in rec.results])  # (k, 2, 6)
    return float(np.linalg.norm(e[..., :3], axis=-1).max()), float(np.linalg.norm(e[..., 3:], axis=-1).max())


def feet_step_residual(rec):
    """The largest miss of the feet rows by a tick's linear step, |J_f Δq − Δx_f|∞ [m or rad]."""
    return max(float(np.abs(r.solver.residual[:12]).max()) for r in rec.results)


@pytest.mark.parametrize("damping", [1e-2, "adaptive"])
@pytest.mark.parametrize("alpha", [0.0, 0.05, 1.0])
def test_the_hand_stops_at_d_min_with_the_feet_held(alpha, damping):
    robot = obstacle_robot()
    rec, d = drive_hand(
        robot, CollisionAvoidance(robot, pairs=[PAIR], d_min=D_MIN), alpha, solver=Solver(robot, damping=damping)
    )
    assert d[0] > D_MIN + 0.03
    assert d.min() >= D_MIN - 1e-4, f"{d.min():.5f} m at t = {rec.t[np.argmin(d)]:.2f} s"
    assert d.min() < D_MIN + 1e-3  # it was pressed against the bound
    assert np.all(np.isfinite(rec.q)) and not any(r.solver.capped for r in rec.results)
    # the bounds are solved with the feet's level: its step misses the feet by the damping's
    # share only (4e-6 to 3e-5 with the kernels loaded from the cache, 1.2e-4 with them compiled
    # in the process: where a lower level's saturation flips on the last bits of the solve),
    # against 6.8e-4 with the bounds as a level above the feet
    assert feet_step_residual(rec) < 3e-4
    pos, rot = feet_drift(rec)
    print(
        f"\nd_min figures, damping {damping}, alpha {alpha}: closest distance - d_min {d.min() - D_MIN:+.2e} m, "
        f"feet {pos * 1e3:.3f} mm {rot * 1e3:.3f} mrad, feet rows' step residual {feet_step_residual(rec):.1e}"
    )
    # held to first order (above); what is left is second order in the lower level's steps,
    # which the fixed damping lets grow to the speed limits near its singularity: 0.71-0.88
    # mm, 0.91-1.01 mrad at 1e-2, 0.27-0.37 mm, 0.18-0.22 mrad adaptive (see the user guide)
    bound = 1e-3 if damping == "adaptive" else 1.5e-3
    assert pos < bound and rot < bound, f"feet moved {pos * 1e3:.3f} mm, {rot * 1e3:.3f} mrad"
    # the same drive without d_min goes through the sphere: the test can fail
    _, blind = drive_hand(robot, CollisionAvoidance(robot, pairs=[PAIR]), alpha, solver=Solver(robot, damping=damping))
    assert blind.min() < 0.0


@pytest.mark.parametrize("alpha", [0.0, 1.0])
def test_the_hand_stops_at_d_min_at_one_level_and_with_a_strong_potential(alpha):
    """All tasks at one level (the bounds a level of their own above it), or the hand at
    priority 1 with the potential at full rate: the bound holds."""
    robot = obstacle_robot()
    for priority in (0, 1):
        rec, d = drive_hand(robot, CollisionAvoidance(robot, pairs=[PAIR], d_min=D_MIN), alpha, hand_priority=priority)
        assert d.min() >= D_MIN - 1e-4 and d.min() < D_MIN + 1e-3, (priority, d.min())
        assert not any(r.solver.capped for r in rec.results)
        _, blind = drive_hand(robot, CollisionAvoidance(robot, pairs=[PAIR]), alpha, hand_priority=priority)
        assert blind.min() < 0.0


def feet_and_hand(robot, criterion=None):
    """The feet at priority 0 and the right hand held where it is at priority 1."""
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), priority=1)
    if criterion is not None:
        c.add_criterion(criterion, alpha=0.0, name="collision")
    return c


def test_a_bound_wins_over_the_feet():
    """A sphere beside the left foot, 2 cm closer than its d_min: only the foot can keep the
    bound, and it gives way (a bound wins over the top level it joins) until d ≥ d_min."""
    robot = actionframes.load_robot("humanoid")
    p = robot.kinematics(robot.q_home).position("l_sole") + np.array([0.0, 0.12, 0.03])
    robot.add_object("obstacle", [Collision(Sphere(0.03))], position=p)
    pair = [["l_foot", "obstacle"]]
    (d0,) = CollisionAvoidance(robot, pairs=pair).distances(robot.kinematics(robot.q_home))
    bound = d0 + 0.02
    crit = CollisionAvoidance(robot, pairs=pair, d_min=bound)
    rec = feet_and_hand(robot, crit).run(0.5, DT)
    d = np.array([crit.distances(robot.kinematics(q))[0] for q in rec.q])
    assert d.min() >= bound - 1e-4, d.min() - bound
    assert feet_drift(rec)[0] > 1.5e-2  # the foot moved for it
    assert feet_drift(feet_and_hand(robot).run(0.5, DT))[0] < 1e-5  # and stays without it


def test_the_bound_holds_when_the_robot_grows():
    """A free object added after the criterion (six more dofs): the rows take the new size."""
    robot = obstacle_robot()
    crit = CollisionAvoidance(robot, pairs=[PAIR], d_min=D_MIN)
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task(
        "hand",
        hand,
        target=hand.value(c.kinematics) + np.array([0.3, 0.0, 0.0]),
        trajectory=LinearAttractor(tau=0.3),
        priority=1,
    )
    c.add_criterion(crit, alpha=0.0, name="collision")
    dof = robot.dof
    robot.add_object("ball", [Collision(Sphere(0.05))], position=(0.4, 0.3, 1.0), free=True)
    rec = c.run(1.0, DT)
    assert rec.q.shape[1] == dof + 6
    d = np.array([crit.distances(robot.kinematics(q))[0] for q in rec.q])
    assert d.min() >= D_MIN - 1e-4 and d.min() < D_MIN + 1e-3


def test_pairs_beyond_d_min_are_unaffected():
    robot = obstacle_robot(offset=(0.1, -0.1, 0.0))  # beside the way of the hand
    with_bound = CollisionAvoidance(robot, pairs=[PAIR], d_min=0.01)
    rec, d = drive_hand(robot, with_bound, 1.0, goal_offset=(0.2, 0.0, 0.0), duration=1.0)
    ref, d_ref = drive_hand(
        robot, CollisionAvoidance(robot, pairs=[PAIR]), 1.0, goal_offset=(0.2, 0.0, 0.0), duration=1.0
    )
    assert d.min() > 0.01 and d.min() < 0.01 + with_bound.d_B  # near enough to be checked, never bound
    np.testing.assert_allclose(rec.q, ref.q, rtol=0.0, atol=1e-12)


class FixedRows(Criterion):
    """A criterion with no cost that asks for the fixed bounds J Δq ≥ b."""

    def __init__(self, robot, J, b):
        super().__init__(robot)
        self.rows = MinDistanceRows(J, b)

    def evaluate(self, kin):
        return CriterionValue(0.0, np.zeros(kin.q.shape[0]))

    def min_distance_rows(self, kin):
        return self.rows


def bounded_least_squares(H, g, C, d, active):
    """The minimiser of ½ xᵀHx − gᵀx subject to C[active] x = d[active] (KKT), with the
    multipliers of the active rows."""
    Ca = C[active]
    r = Ca.shape[0]
    K = np.block([[H, Ca.T], [Ca, np.zeros((r, r))]])
    sol = np.linalg.solve(K, np.concatenate([g, d[active]]))
    return sol[: H.shape[0]], -sol[H.shape[0] :]


@pytest.mark.parametrize(
    "mix,shift,binding", [(0.2, 0.5, [True, False]), (0.2, 1.5, [False, True]), (1.0, 1.5, [True, True])]
)
def test_the_step_is_the_bounded_minimiser(mix, shift, binding):
    """Against an independent solution of the top level's problem, min ½|A Δq − a|² +
    ½λ² ΔqᵀWΔq subject to J_d Δq ≥ b (its KKT system, over the active sets): both bounds
    are violated by the plain step; at the minimiser the first, the second or both bind
    (the other released). The level below repeats rows of the top one: it adds nothing."""
    robot = actionframes.load_robot("humanoid")
    solver = Solver(robot, limit_zone=0.0, limit_rate=None, speed_fraction=None)
    kin = robot.kinematics(robot.q_home)
    cols, n = solver.cols, robot.dof
    rng = np.random.default_rng(7)
    A = np.zeros((12, n))
    A[:, cols] = rng.normal(size=(12, cols.size))
    a = rng.normal(size=12) * 1e-3
    J, dx = np.vstack([A, A[:3]]), np.concatenate([a, a[:3]])
    Jd = np.zeros((2, n))
    Jd[0, cols] = rng.normal(size=cols.size)
    Jd[1, cols] = Jd[0, cols] + mix * rng.normal(size=cols.size)
    first = solver.solve(J, dx, q=kin.q, dt=DT, levels=[12, 3])
    H = A[:, cols].T @ A[:, cols] + solver.damping**2 * np.diag(solver.W[cols])
    g, C = A[:, cols].T @ a, Jd[:, cols]
    b = C @ first.dq[cols] + np.array([4e-3, 0.0])
    x1, _ = bounded_least_squares(H, g, C, b, [True, False])
    b[1] += shift * (C[1] @ x1 - C[1] @ first.dq[cols])
    assert np.all(C @ first.dq[cols] < b - 1e-4)  # both violated by the plain step
    found = []
    for active in ([True, False], [False, True], [True, True]):
        x, mu = bounded_least_squares(H, g, C, b, np.array(active))
        if np.all(mu > 0) and np.all(C @ x >= b - 1e-15):  # the KKT conditions
            found.append((active, x))
    ((active, x),) = found  # one minimiser: the problem is strictly convex
    assert active == binding
    res = keep_min_distances(solver, first, kin, [FixedRows(robot, Jd, b)], J, dx, None, None, [12, 3], DT, None, None)
    assert not res.capped and res.locked == ()
    assert np.all(Jd @ res.dq >= b - 1e-7)
    np.testing.assert_allclose(res.dq[cols], x, rtol=0, atol=1e-6 * np.abs(x).max())
    assert res.achieved.shape == (15,) and res.activation.shape == (15,)  # the tasks' rows only
    np.testing.assert_allclose(res.achieved, J @ res.dq, atol=1e-15)


def test_min_distance_rows_against_finite_differences():
    robot = obstacle_robot()
    c = CollisionAvoidance(robot, pairs=[PAIR, ["l_hand", "obstacle"]], d_min=[[*PAIR, D_MIN]])
    assert np.isnan(c.d_min[1]) and c.d_min[0] == D_MIN
    rng = np.random.default_rng(3)
    arm = [robot.joint_index(f"r_{j}") for j in ("shoulder_pitch", "shoulder_roll", "elbow", "wrist_pitch")]
    for _ in range(4):
        q = robot.q_home.copy()
        q[arm] += rng.uniform(-0.1, 0.1, len(arm))
        rows = c.min_distance_rows(robot.kinematics(q))
        Jd, b = rows.J, rows.b
        assert Jd.shape == (1, robot.dof)  # the left hand has no bound
        d = c.distances(robot.kinematics(q))[0]
        assert b[0] == pytest.approx(D_MIN - d, abs=1e-12)
        h = 1e-6
        for j in arm:
            qp, qm = q.copy(), q.copy()
            qp[j] += h
            qm[j] -= h
            fd = (c.distances(robot.kinematics(qp))[0] - c.distances(robot.kinematics(qm))[0]) / (2 * h)
            assert Jd[0, j] == pytest.approx(fd, abs=1e-6)
        kin = robot.kinematics(q)  # after evaluate at the same Kinematics: its distances, the same rows
        c.evaluate(kin)
        again = c.min_distance_rows(kin)
        np.testing.assert_allclose(again.J, Jd, rtol=0, atol=1e-15)
        np.testing.assert_allclose(again.b, b, rtol=0, atol=1e-15)
    # a pair farther than d_min + d_B gives no row
    far = CollisionAvoidance(obstacle_robot(offset=(0.6, 0.0, 0.0)), pairs=[PAIR], d_min=D_MIN)
    rows = far.min_distance_rows(far.robot.kinematics(far.robot.q_home))
    assert rows.J.shape == (0, far.robot.dof) and rows.b.shape == (0,)
    rows = CollisionAvoidance(robot, pairs=[PAIR]).min_distance_rows(robot.kinematics(robot.q_home))
    assert rows.J.shape == (0, robot.dof) and rows.b.shape == (0,)


def test_d_min_as_a_scenario_key():
    """The hand driven into a sphere by a scenario: the bound holds, and the key is checked."""
    humanoid = actionframes.load_robot("humanoid")
    tip = humanoid.kinematics(humanoid.q_home).position("r_hand_tip")
    text = f"""
[robot]
name = "humanoid"
[[objects]]
name = "obstacle"
shape = "sphere"
radius = 0.04
position = {(tip + (0.15, 0.0, 0.0)).tolist()}
[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"
[[tasks]]
name = "reach"
type = "position"
effector = "r_hand_tip"
target = {(tip + (0.3, 0.0, 0.0)).tolist()}
trajectory = "attractor"
priority = 1
[[criteria]]
type = "collision"
pairs = [["r_hand", "obstacle"]]
alpha = 0.0
d_min = 0.02
"""
    built = build(parse(text))
    (crit,) = [c for c in built.criteria if isinstance(c, CollisionAvoidance)]
    assert crit.d_min.tolist() == [0.02]
    rec = built.controller.run(2.0, DT)
    d = np.array([crit.distances(built.robot.kinematics(q))[0] for q in rec.q])
    assert d.min() >= 0.02 - 1e-4 and d.min() < 0.02 + 1e-3
    with pytest.raises(ScenarioError, match="d_min"):
        build(parse(text.replace("d_min = 0.02", "d_min = -0.02")))


@pytest.mark.parametrize(
    "d_min,match",
    [
        (-0.01, r"'d_min' must be finite and >= 0"),
        (float("nan"), r"'d_min' must be finite"),
        (True, r"'d_min' must be a number"),
        ("0.02", r"'d_min' must be a number \[m\] or"),
        ([["r_hand", "obstacle", "0.02"]], r"'d_min' of pair .* must be a number"),
        ([["r_hand", "l_hand", 0.02]], r"'d_min' names pair \('r_hand', 'l_hand'\), which is not one of"),
        ([["r_hand", "obstacle", -1.0]], r"'d_min' of pair \('r_hand', 'obstacle'\) must be finite and >= 0"),
        ([["r_hand", "obstacle", False]], r"'d_min' of pair .* must be a number"),
        ([["r_hand", 0.02]], r"'d_min' takes \[body_a, body_b, x\] entries"),
        ({("r_hand", "obstacle"): float("nan")}, r"'d_min' of pair"),
    ],
)
def test_bad_d_min(d_min, match):
    robot = obstacle_robot()
    with pytest.raises(ParameterError, match=match):
        CollisionAvoidance(robot, pairs=[PAIR], d_min=d_min)
