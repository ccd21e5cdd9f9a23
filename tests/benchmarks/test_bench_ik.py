"""Inverse kinematics against PyBullet's ``calculateInverseKinematics``, side by side.

Both sides get the same URDF, the same effector, the same start q0 and the same target
p* (0.1–0.15 m away from the effector's position at q0); both solve position only, one
effector, with damped least squares:

- the KUKA iiwa (7 dofs, fixed base), effector ``lbr_iiwa_link_7``;
- the humanoid's right hand tip, ``r_hand_tip``. PyBullet's IK treats the base as fixed,
  so the humanoid is loaded with ``floating_base=False`` on our side (29 dofs) and with
  ``useFixedBase=True`` at the same base pose in PyBullet.

What is compared:

- **one iteration**: PyBullet with ``maxNumIterations=1`` (one damped least squares step
  of its Buss IK library, its forward pass and Jacobian included, plus the call) against
  one iteration of ours: the forward pass (``robot.kinematics``), the ``PositionTask``'s
  value, error and Jacobian, one ``Solver.solve`` (weighted damped least squares,
  λ = 0.01 m, the joint limits kept; no speed limit) of the error clamped to 0.1 m, and
  the update of q.
- **to tolerance**: from q0 until |p − p*| < 1e-4 m. PyBullet: one call with
  ``maxNumIterations=1000, residualThreshold=1e-4``; ours: the iteration above, repeated
  until the error is below 1e-4 m. The iterations each needed and the final residual
  (measured with our forward pass for both) are in ``extra_info``.

Differences that remain: PyBullet's iterations take small steps (it needs over a hundred
of them here), ours are full damped Gauss–Newton steps of at most 0.1 m (a handful);
PyBullet ignores the joint limits here (the null-space lists are not given), ours keeps
them. When ``currentPositions`` is given, PyBullet reads the target in the frame of its
base — the base link's inertial frame, ``getBasePositionAndOrientation`` — so the world
target is transformed into that frame first.

Run: python -m pytest tests/benchmarks/test_bench_ik.py --benchmark-enable
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pytest

import actionframes
from actionframes import Robot, robots
from actionframes.control.solver import Solver
from actionframes.plugins.tasks.position import PositionTask

TOL = 1e-4  # [m]
MAX_STEP = 0.1  # [m] the task-space step of one of our iterations is clamped to this length
CASES = {
    "kuka": ("kuka_iiwa", "lbr_iiwa_link_7", (0.1, -0.1, 0.1)),
    "humanoid_hand": ("humanoid", "r_hand_tip", (0.1, 0.05, 0.15)),
}


@dataclass
class IKCase:
    robot: Robot
    task: PositionTask
    solver: Solver
    q0: np.ndarray
    target: np.ndarray  # world [m]
    client: int
    uid: int
    link: int
    order: list[int]  # our joint index of each of PyBullet's movable joints, in its order
    local_target: list[float]  # the target in PyBullet's base (inertial) frame

    def residual(self, q) -> float:
        return float(np.linalg.norm(self.robot.kinematics(q).position(self.task.effector) - self.target))

    def from_pybullet(self, solution) -> np.ndarray:
        q = self.q0.copy()
        q[self.order] = solution
        return q


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    name, effector, offset = CASES[request.param]
    robot = actionframes.load_robot(name, floating_base=False)
    desc = robots.get(name)
    task = PositionTask(robot, effector=effector)
    q0 = robot.q_home.copy()
    target = task.value(robot.kinematics(q0)) + np.array(offset)
    client = pb.connect(pb.DIRECT)
    try:
        uid = pb.loadURDF(
            str(robot.urdf_path),
            basePosition=desc.base_pose.xyz,
            baseOrientation=pb.getQuaternionFromEuler(desc.base_pose.rpy),
            useFixedBase=True,
            physicsClientId=client,
        )
        infos = [
            pb.getJointInfo(uid, j, physicsClientId=client) for j in range(pb.getNumJoints(uid, physicsClientId=client))
        ]
        link = next(i[0] for i in infos if i[12].decode() == effector)
        order = [robot.joint_index(i[1].decode()) for i in infos if i[2] != pb.JOINT_FIXED]
        assert sorted(order) == list(range(robot.dof))
        pos, orn = pb.getBasePositionAndOrientation(uid, physicsClientId=client)
        R = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        local = (R.T @ (target - np.array(pos))).tolist()
        c = IKCase(robot, task, Solver(robot, speed_fraction=None), q0, target, client, uid, link, order, local)
        yield request.param, c
    finally:
        pb.disconnect(client)


def _step(c: IKCase, q: np.ndarray, kin, e: np.ndarray, norm: float) -> np.ndarray:
    if norm > MAX_STEP:
        e = e * (MAX_STEP / norm)
    return q + c.solver.solve(c.task.jacobian(kin), e, q=q, dt=1.0).dq


def our_iteration(c: IKCase, q: np.ndarray) -> tuple[np.ndarray, float]:
    """One IK iteration of ours: q + Δq, and |e| at q."""
    kin = c.robot.kinematics(q)
    e = c.task.error(c.target, c.task.value(kin))
    norm = float(np.sqrt(e @ e))
    return _step(c, q, kin, e, norm), norm


def our_ik(c: IKCase, tol: float = TOL, max_iterations: int = 1000) -> tuple[np.ndarray, int]:
    """Iterate from q0 until |e| < tol; returns q and the number of solver steps."""
    q = c.q0
    for i in range(max_iterations):
        kin = c.robot.kinematics(q)
        e = c.task.error(c.target, c.task.value(kin))
        norm = float(np.sqrt(e @ e))
        if norm < tol:
            return q, i
        q = _step(c, q, kin, e, norm)
    return q, max_iterations


def pybullet_ik(c: IKCase, iterations: int, tol: float = TOL):
    return pb.calculateInverseKinematics(
        c.uid,
        c.link,
        c.local_target,
        currentPositions=c.q0[c.order].tolist(),
        maxNumIterations=iterations,
        residualThreshold=tol,
        physicsClientId=c.client,
    )


def pybullet_iterations(c: IKCase, solution, limit: int = 1000) -> int:
    """How many of PyBullet's iterations gave ``solution`` (bisection on maxNumIterations)."""
    lo, hi = 1, limit
    while lo < hi:
        mid = (lo + hi) // 2
        if np.allclose(pybullet_ik(c, mid), solution, atol=0.0, rtol=0.0):
            hi = mid
        else:
            lo = mid + 1
    return lo


def test_bench_ik_pybullet_iteration(benchmark, case):
    name, c = case
    benchmark.group = f"ik iteration: {name}"
    sol = benchmark(pybullet_ik, c, 1)
    assert c.residual(c.from_pybullet(sol)) < c.residual(c.q0)


def test_bench_ik_ours_iteration(benchmark, case):
    name, c = case
    benchmark.group = f"ik iteration: {name}"
    benchmark.extra_info["peer"] = f"test_bench_ik_pybullet_iteration[{name}]"
    q, _ = benchmark(our_iteration, c, c.q0)
    assert c.residual(q) < c.residual(c.q0)


def test_bench_ik_pybullet_to_tolerance(benchmark, case):
    name, c = case
    benchmark.group = f"ik to 1e-4 m: {name}"
    sol = benchmark(pybullet_ik, c, 1000)
    q = c.from_pybullet(sol)
    benchmark.extra_info["iterations"] = pybullet_iterations(c, sol)
    benchmark.extra_info["residual_m"] = c.residual(q)
    assert c.residual(q) < 1.5 * TOL  # its residual is checked on its own forward pass


def test_bench_ik_ours_to_tolerance(benchmark, case):
    name, c = case
    benchmark.group = f"ik to 1e-4 m: {name}"
    benchmark.extra_info["peer"] = f"test_bench_ik_pybullet_to_tolerance[{name}]"
    q, iterations = benchmark(our_ik, c)
    benchmark.extra_info["iterations"] = iterations
    benchmark.extra_info["residual_m"] = c.residual(q)
    assert iterations < 1000 and c.residual(q) < TOL
    assert np.all(q >= c.robot.q_min) and np.all(q <= c.robot.q_max)
