"""Benchmarks of whole-body control: one full control tick of the humanoid, its parts, the
collision criterion by number of pairs, and our distance kernels against PyBullet.

The full tick (docs/design.md §9 budget: ≤ 100 µs): both feet held by 6d ``pose`` tasks, the COM's
x, y over the support frame, gaze y, z on an object (a ``position`` task in the ``gaze``
frame), the right hand's x, y, z, joint-limit avoidance and collision avoidance over 20
body pairs; one Kinematics, the solver and the integration included (the set-up is
``bench_setups.humanoid_controller``; the tick with more pairs is in test_bench_scaling.py);
the same tick in two priority levels (feet and COM above gaze and hand), and with a hard
minimum distance ``d_min`` of 1 cm on its pairs (no bound active: what keeping it costs),
and with adaptive damping.

Run: python -m pytest tests/benchmarks/test_bench_control.py --benchmark-enable
     (add --benchmark-json=BENCH.json, then python tests/benchmarks/table.py BENCH.json)
"""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest
from bench_setups import DT, collision_setup, humanoid_controller
from scipy.spatial.transform import Rotation

from actionframes.collision import distance as D
from actionframes.control.solver import Solver
from actionframes.spatial import matrix_to_quaternion


@pytest.fixture(scope="module")
def controller():
    return humanoid_controller()


def test_bench_control_step(benchmark, controller):
    benchmark.group = "control tick"
    benchmark.extra_info["rows"] = int(sum(t.dim for t in controller.tasks.values()))
    benchmark.extra_info["pairs"] = len(controller.criteria["collision"].pair_names)
    r = benchmark(controller.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations  # 1 + a re-solve per round of joints locked at a limit
    assert np.all(np.isfinite(r.q))


@pytest.fixture(scope="module")
def two_level_controller():
    """The same tick with the feet and the COM at priority 0, the gaze and the hand at 1."""
    c = humanoid_controller()
    c.set_priority("gaze", 1)
    c.set_priority("hand", 1)
    for _ in range(20):
        c.step(DT)
    return c


def test_bench_control_step_two_levels(benchmark, two_level_controller):
    benchmark.group = "control tick"
    c = two_level_controller
    benchmark.extra_info["rows"] = int(sum(t.dim for t in c.tasks.values()))
    benchmark.extra_info["levels"] = 2
    r = benchmark(c.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations
    assert np.all(np.isfinite(r.q))


@pytest.fixture(scope="module")
def d_min_controller():
    """The same tick with a hard minimum distance of 1 cm on its 20 pairs (none active)."""
    c = humanoid_controller(d_min=0.01)
    for _ in range(20):
        c.step(DT)
    return c


def test_bench_control_step_d_min(benchmark, d_min_controller):
    benchmark.group = "control tick"
    benchmark.extra_info["d_min"] = 0.01
    r = benchmark(d_min_controller.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations
    assert np.all(np.isfinite(r.q))


@pytest.fixture(scope="module")
def adaptive_controller():
    """The same tick with adaptive damping (its smallest singular value tested each solve)."""
    c = humanoid_controller()
    c.solver = Solver(c.robot, damping="adaptive")
    for _ in range(20):
        c.step(DT)
    return c


def test_bench_control_step_adaptive(benchmark, adaptive_controller):
    benchmark.group = "control tick"
    benchmark.extra_info["damping"] = "adaptive"
    r = benchmark(adaptive_controller.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations
    assert np.all(np.isfinite(r.q))


# -- the parts of the tick, for the profile ----------------------------------------------------
def test_bench_control_kinematics(benchmark, controller):
    benchmark.group = "control tick parts"
    q = controller.q
    benchmark(controller.robot.kinematics, q)


def test_bench_control_tasks(benchmark, controller):
    """value + Jacobian + error of the five tasks on a fresh Kinematics (FK included)."""
    benchmark.group = "control tick parts"
    robot, q, tasks = controller.robot, controller.q, list(controller.tasks.values())
    targets = [controller.targets[n] for n in controller.tasks]

    def run():
        kin = robot.kinematics(q)
        for t, x in zip(tasks, targets):
            t.jacobian(kin)
            t.error(x, t.value(kin))

    benchmark(run)


def test_bench_control_criteria(benchmark, controller):
    benchmark.group = "control tick parts"
    kin = controller.kinematics
    crits = list(controller.criteria.values())
    benchmark(lambda: [c.evaluate(kin) for c in crits])


def test_bench_control_solver(benchmark, controller):
    benchmark.group = "control tick parts"
    kin = controller.kinematics
    J = np.concatenate([t.jacobian(kin) for t in controller.tasks.values()])
    dx = np.random.default_rng(0).normal(size=J.shape[0]) * 1e-3
    g = sum(c.evaluate(kin).gradient for c in controller.criteria.values())
    res = benchmark(controller.solver.solve, J, dx, q=controller.q, dt=DT, gradient=g)
    assert np.all(np.isfinite(res.dq))


# -- the collision criterion by number of pairs (bench_setups.collision_setup) -----------------
@pytest.mark.parametrize("pairs", [10, 20, 50, 100, 200])
def test_bench_collision_criterion(benchmark, pairs):
    benchmark.group = "collision criterion"
    c, kin = collision_setup(pairs)
    v = c.evaluate(kin)
    benchmark.extra_info["pairs"] = pairs
    benchmark.extra_info["active"] = int(np.sum(v.distances < c.d_B))
    r = benchmark(c.evaluate, kin)
    assert np.isfinite(r.cost)


# -- distance: ours against routing the same query through PyBullet --------------------------
K = 20


@pytest.fixture(scope="module")
def capsule_box_pairs():
    rng = np.random.default_rng(1)
    da = np.c_[rng.uniform(0.03, 0.08, K), rng.uniform(0.05, 0.15, K), np.zeros(K)]
    db = rng.uniform(0.05, 0.2, (K, 3))
    Ra = Rotation.random(K, random_state=1).as_matrix()
    Rb = Rotation.random(K, random_state=2).as_matrix()
    pa = rng.uniform(-0.3, 0.3, (K, 3))
    pbb = rng.uniform(-0.3, 0.3, (K, 3))
    return np.full(K, D.CAPSULE), da, Ra, pa, np.full(K, D.BOX), db, Rb, pbb


def test_bench_distance_ours_20_capsule_box(benchmark, capsule_box_pairs):
    benchmark.group = "distance: 20 capsule/box pairs"
    benchmark.extra_info["peer"] = "test_bench_distance_pybullet_20_capsule_box"
    r = benchmark(D.closest_points_batch, *capsule_box_pairs)
    assert len(r) == K


def test_bench_distance_pybullet_20_capsule_box(benchmark, capsule_box_pairs):
    """The PyBullet route: both bodies' poses reset, then getClosestPoints, per pair."""
    benchmark.group = "distance: 20 capsule/box pairs"
    ta, da, Ra, pa, tb, db, Rb, pbb = capsule_box_pairs
    client = pb.connect(pb.DIRECT)
    try:
        A, B = [], []
        for i in range(K):
            s = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=da[i, 0], height=2 * da[i, 1], physicsClientId=client)
            A.append(pb.createMultiBody(0, s, physicsClientId=client))
            s = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=db[i].tolist(), physicsClientId=client)
            B.append(pb.createMultiBody(0, s, physicsClientId=client))
        for b in A + B:
            pb.changeDynamics(b, -1, collisionMargin=0.0, physicsClientId=client)
        qa = [matrix_to_quaternion(R).tolist() for R in Ra]
        qb = [matrix_to_quaternion(R).tolist() for R in Rb]
        pal, pbl = pa.tolist(), pbb.tolist()

        def route():
            out = []
            for i in range(K):
                pb.resetBasePositionAndOrientation(A[i], pal[i], qa[i], physicsClientId=client)
                pb.resetBasePositionAndOrientation(B[i], pbl[i], qb[i], physicsClientId=client)
                out.append(pb.getClosestPoints(A[i], B[i], 1.0, physicsClientId=client))
            return out

        res = benchmark(route)
        ours = D.closest_points_batch(*capsule_box_pairs).distances
        theirs = np.array([min(x[8] for x in r) if r else np.inf for r in res])
        close = ours < 1.0
        np.testing.assert_allclose(theirs[close], ours[close], atol=1e-6)
    finally:
        pb.disconnect(client)
