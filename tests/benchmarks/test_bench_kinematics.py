"""Benchmarks: URDF load, forward pass, Jacobians, COM — and PyBullet's on the same robot.

Run: python -m pytest tests/benchmarks --benchmark-enable -k kinematics
"""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

import actionframes
from actionframes import robots


@pytest.fixture(scope="module")
def humanoid():
    return actionframes.load_robot("humanoid")


@pytest.fixture(scope="module")
def pybullet_humanoid(humanoid):
    client = pb.connect(pb.DIRECT)
    uid = pb.loadURDF(
        str(humanoid.urdf_path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    links = {
        pb.getJointInfo(uid, j, physicsClientId=client)[12].decode(): j
        for j in range(pb.getNumJoints(uid, physicsClientId=client))
    }
    yield client, uid, links
    pb.disconnect(client)


def test_bench_urdf_load(benchmark):
    benchmark.group = "kinematics"
    benchmark(actionframes.load_robot, "humanoid")


def test_bench_forward_pass(benchmark, humanoid):
    benchmark.group = "kinematics"
    q = humanoid.random_configuration(0)
    kin = benchmark(humanoid.kinematics, q)
    assert np.all(np.isfinite(kin.position("r_hand_tip")))


def test_bench_one_jacobian(benchmark, humanoid):
    benchmark.group = "jacobian"
    kin = humanoid.kinematics(humanoid.random_configuration(0))
    body = humanoid.body_index("r_hand_tip")
    J = benchmark(kin.jacobian, body)
    assert J.shape == (6, humanoid.dof)


def test_bench_all_body_jacobians(benchmark, humanoid):
    benchmark.group = "jacobian"
    kin = humanoid.kinematics(humanoid.random_configuration(0))
    Js = benchmark(kin.body_jacobians)
    assert Js.shape == (len(humanoid.bodies), 6, humanoid.dof)


def test_bench_com_jacobian(benchmark, humanoid):
    benchmark.group = "kinematics"
    kin = humanoid.kinematics(humanoid.random_configuration(0))
    benchmark(kin.com_jacobian)


def test_bench_peer_pybullet_jacobian(benchmark, humanoid, pybullet_humanoid):
    """The peer: PyBullet's calculateJacobian for the same effector (forward pass included)."""
    benchmark.group = "jacobian"
    client, uid, links = pybullet_humanoid
    q = humanoid.random_configuration(0)
    movable = [
        j
        for j in range(pb.getNumJoints(uid, physicsClientId=client))
        if pb.getJointInfo(uid, j, physicsClientId=client)[2] != pb.JOINT_FIXED
    ]
    qs = [float(q[humanoid.joint_index(pb.getJointInfo(uid, j, physicsClientId=client)[1].decode())]) for j in movable]
    zeros = [0.0] * len(qs)
    link = links["r_hand_tip"]
    benchmark(pb.calculateJacobian, uid, link, [0.0, 0.0, 0.0], qs, zeros, zeros, physicsClientId=client)


def test_bench_forward_pass_and_jacobian(benchmark, humanoid):
    """Ours, like for like with the peer: forward pass plus one Jacobian."""
    benchmark.group = "jacobian"
    benchmark.extra_info["peer"] = "test_bench_peer_pybullet_jacobian"
    q = humanoid.random_configuration(0)
    body = humanoid.body_index("r_hand_tip")
    benchmark(lambda: humanoid.kinematics(q).jacobian(body))


def test_registry_lists_the_benchmarked_robot():
    assert "humanoid" in robots.names()
