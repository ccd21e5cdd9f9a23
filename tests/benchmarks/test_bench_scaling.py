"""How the cost grows with the number of dofs and with the number of collision pairs.

By dofs, on serial chains of n revolute joints (``bench_setups.chain_urdf``): the forward
pass, the all-body Jacobians, one solver step (a 3-row position task at the tip with the
joint-limit gradient) and one full control step (Kinematics, the tip's position task with
an attractor target, joint-limit avoidance, the solver and the integration).

By collision pairs, on the humanoid: the full control tick of test_bench_control.py with
its collision criterion over 10 to 200 pairs (the robot's own 91 pairs, then its limbs
against eight obstacles standing around it). The criterion alone, by pairs, is in
test_bench_control.py. ``plot_scaling.py`` draws both from the benchmark JSON.

Run: python -m pytest tests/benchmarks/test_bench_scaling.py --benchmark-enable
"""

from __future__ import annotations

import numpy as np
import pytest
from bench_setups import CHAIN_Q0, DT, chain_controller, chain_robot, humanoid_controller

from actionframes.control.solver import Solver
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.position import PositionTask

DOFS = (7, 14, 28, 56, 112)
PAIRS = (10, 20, 50, 100, 200)


@pytest.fixture(scope="module", params=DOFS, ids=[f"{n}dof" for n in DOFS])
def chain(request):
    return chain_robot(request.param)


def test_bench_scaling_forward_pass(benchmark, chain):
    benchmark.group = "scaling: forward pass"
    benchmark.extra_info["dof"] = chain.dof
    q = chain.random_configuration(0)
    kin = benchmark(chain.kinematics, q)
    assert np.isfinite(kin.position(chain.dof)).all()


def test_bench_scaling_all_body_jacobians(benchmark, chain):
    benchmark.group = "scaling: all-body Jacobians"
    benchmark.extra_info["dof"] = chain.dof
    kin = chain.kinematics(chain.random_configuration(0))
    Js = benchmark(kin.body_jacobians)
    assert Js.shape == (chain.dof + 1, 6, chain.dof)


def test_bench_scaling_solver_step(benchmark, chain):
    """One Solver.solve: the tip's 3 position rows, the joint-limit gradient, speed limits."""
    benchmark.group = "scaling: solver step"
    benchmark.extra_info["dof"] = chain.dof
    q = np.full(chain.dof, CHAIN_Q0)
    kin = chain.kinematics(q)
    J = PositionTask(chain, effector=f"l{chain.dof}").jacobian(kin)
    g = JointLimits(chain).evaluate(kin).gradient
    solver = Solver(chain)
    dx = np.array([1e-3, -1e-3, 1e-3])
    solver.solve(J, dx, q=q, dt=DT, gradient=g)  # compiled before it is timed
    res = benchmark(solver.solve, J, dx, q=q, dt=DT, gradient=g)
    assert np.all(np.isfinite(res.dq))


def test_bench_scaling_control_step(benchmark, chain):
    benchmark.group = "scaling: control step"
    benchmark.extra_info["dof"] = chain.dof
    controller = chain_controller(chain)
    r = benchmark(controller.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations
    assert np.all(np.isfinite(r.q))


@pytest.mark.parametrize("pairs", PAIRS)
def test_bench_scaling_control_step_pairs(benchmark, pairs):
    """The humanoid's full control tick with the collision criterion over ``pairs`` pairs."""
    benchmark.group = "scaling: control step by collision pairs"
    controller = humanoid_controller(pairs)
    v = controller.criteria["collision"].evaluate(controller.kinematics)
    benchmark.extra_info["pairs"] = pairs
    benchmark.extra_info["active"] = int(np.sum(v.distances < controller.criteria["collision"].d_B))
    r = benchmark(controller.step, DT)
    benchmark.extra_info["solves"] = r.solver.iterations  # 1 + a re-solve per round of joints locked at a limit
    assert np.all(np.isfinite(r.q))
