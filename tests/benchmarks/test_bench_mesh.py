"""Benchmarks of mesh collision geometry: the cost per mesh pair (convex hulls, GJK/EPA)
and 200 mesh pairs of a humanoid with the bounding-sphere cull.

- Panda (pybullet_data, OBJ hulls of 18–260 vertices): its 45 non-adjacent link pairs at
  a random configuration, every pair computed (no cull), in the compiled kernel alone
  (all pairs, and split into the separated and the penetrating ones) and through
  ``BodyPairs.compute``; the peer is PyBullet's getClosestPoints on the same pairs (the
  robot's joints reset, then one call per pair).
- G1 (STL hulls of up to 2000 vertices, cylinders, spheres): 200 pairs of arms, torso,
  head and legs at a random configuration, exactly and with the cull at 5 cm, and the
  collision criterion (d_B = 5 cm: the cull on) over the same 200 pairs.

Aim (issue #11): ≤ 2 µs per mesh pair. ``us_per_pair`` in the table is the median over
the number of pairs.

Run: python -m pytest tests/benchmarks/test_bench_mesh.py --benchmark-enable
     (add --benchmark-json=BENCH.json, then python tests/benchmarks/table.py BENCH.json)
"""

from __future__ import annotations

import os

import numpy as np
import pybullet as pb
import pybullet_data
import pytest
from real_robots import G1_URDF

from actionframes.collision import distance as D
from actionframes.model.robot import Robot
from actionframes.plugins.criteria.collision import CollisionAvoidance

PANDA_URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")


def non_adjacent_pairs(robot):
    names = D.collision_bodies(robot)
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if not D.adjacent(robot, a, b)]


@pytest.fixture(scope="module")
def panda():
    robot = Robot.from_urdf(PANDA_URDF, floating_base=False)
    pairs = non_adjacent_pairs(robot)
    q = robot.random_configuration(np.random.default_rng(0))
    return robot, pairs, D.BodyPairs(robot, pairs), q


@pytest.fixture(scope="module")
def g1():
    robot = Robot.from_urdf(G1_URDF, floating_base=False)
    pairs = non_adjacent_pairs(robot)[:200]
    assert len(pairs) == 200
    q = robot.random_configuration(np.random.default_rng(1))
    return robot, pairs, D.BodyPairs(robot, pairs), q


def kernel_call(bp, kin, cutoff):
    """The compiled body-pair kernel alone, with its output arrays made once."""
    k, n = len(bp), bp.n_shapes
    out = (
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty(k),
        np.empty((k, 3)),
        np.empty((k, 3)),
        np.empty((k, 3)),
        np.empty(k, dtype=np.int64),
    )
    args = (kin.node_rotations, kin.node_positions, *bp.kernel_arguments(), float(cutoff), *out)
    return lambda: D.body_pairs_kernel(*args), out


def per_pair(benchmark, n):
    benchmark.extra_info["pairs"] = n
    if benchmark.stats is not None:  # None when benchmarks are disabled (a plain test run)
        benchmark.extra_info["us_per_pair"] = benchmark.stats.stats.median * 1e6 / n


def test_bench_mesh_panda_kernel(benchmark, panda):
    robot, pairs, bp, q = panda
    benchmark.group = "mesh pairs: Panda, 45 hull pairs"
    benchmark.extra_info["peer"] = "test_bench_mesh_panda_pybullet"
    call, out = kernel_call(bp, robot.kinematics(q), np.inf)
    benchmark(call)
    per_pair(benchmark, len(pairs))
    assert np.all(out[-1] >= 0)  # every pair computed


@pytest.mark.parametrize("side", ["separated", "penetrating"])
def test_bench_mesh_panda_kernel_by_sign(benchmark, panda, side):
    """The same configuration's pairs split by the sign of their distance: GJK alone, and
    GJK then EPA."""
    robot, pairs, bp, q = panda
    benchmark.group = "mesh pairs: Panda, 45 hull pairs"
    kin = robot.kinematics(q)
    d = bp.compute(kin).distances
    chosen = [p for p, x in zip(pairs, d) if (x > 0) == (side == "separated")]
    assert len(chosen) >= 5
    call, out = kernel_call(D.BodyPairs(robot, chosen), kin, np.inf)
    benchmark(call)
    per_pair(benchmark, len(chosen))
    assert np.all((out[2] > 0) == (side == "separated"))


def test_bench_mesh_panda_compute(benchmark, panda):
    robot, pairs, bp, q = panda
    benchmark.group = "mesh pairs: Panda, 45 hull pairs"
    kin = robot.kinematics(q)
    r = benchmark(bp.compute, kin)
    per_pair(benchmark, len(pairs))
    assert np.all(np.isfinite(r.distances))


def test_bench_mesh_panda_pybullet(benchmark, panda):
    """PyBullet: the robot's joints reset, then getClosestPoints per link pair."""
    robot, pairs, bp, q = panda
    benchmark.group = "mesh pairs: Panda, 45 hull pairs"
    client = pb.connect(pb.DIRECT)
    try:
        uid = pb.loadURDF(PANDA_URDF, useFixedBase=True, physicsClientId=client)
        link = {pb.getBodyInfo(uid, physicsClientId=client)[0].decode(): -1}
        movable = []
        for j in range(pb.getNumJoints(uid, physicsClientId=client)):
            info = pb.getJointInfo(uid, j, physicsClientId=client)
            link[info[12].decode()] = j
            if info[2] != pb.JOINT_FIXED:
                movable.append((j, robot.joint_index(info[1].decode())))
        index = [(link[a], link[b]) for a, b in pairs]

        def route():
            for j, i in movable:
                pb.resetJointState(uid, j, float(q[i]), physicsClientId=client)
            return [pb.getClosestPoints(uid, uid, 10.0, a, b, physicsClientId=client) for a, b in index]

        res = benchmark(route)
        per_pair(benchmark, len(pairs))
        # PyBullet's URDF hulls keep a 1 mm margin each: the distances differ by 2 mm
        theirs = np.array([min(x[8] for x in r) for r in res])
        np.testing.assert_allclose(theirs + 0.002, bp.compute(robot.kinematics(q)).distances, atol=1e-3)
    finally:
        pb.disconnect(client)


@pytest.mark.parametrize("cutoff", [np.inf, 0.05], ids=["exact", "cull_5cm"])
def test_bench_mesh_g1_200_pairs(benchmark, g1, cutoff):
    robot, pairs, bp, q = g1
    benchmark.group = "mesh pairs: G1, 200 pairs"
    call, out = kernel_call(bp, robot.kinematics(q), cutoff)
    benchmark(call)
    per_pair(benchmark, len(pairs))
    benchmark.extra_info["culled"] = int(np.sum(out[-1] < 0))
    benchmark.extra_info["hull_vertices"] = bp.n_hull_vertices


def test_bench_mesh_g1_criterion_200_pairs(benchmark, g1):
    """The collision criterion's cost and gradient over the 200 pairs (d_B = 5 cm)."""
    robot, pairs, bp, q = g1
    benchmark.group = "mesh pairs: G1, 200 pairs"
    c = CollisionAvoidance(robot, pairs=[list(p) for p in pairs], d_B=0.05)
    kin = robot.kinematics(q)
    v = benchmark(c.evaluate, kin)
    per_pair(benchmark, len(pairs))
    assert np.all(np.isfinite(v.gradient))
