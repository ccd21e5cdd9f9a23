"""The humanoid tick's five tasks (both feet ``pose``, COM x, y over the support frame, the
gaze ``position`` in the gaze frame, the hand ``position``; ``bench_setups.humanoid_controller``)
evaluated one by one (value + Jacobian per task, a compiled call each) and as one
``DescriptorPlan`` (one compiled call after the support frame's blocks). Two Kinematics of
the same pose alternate, so nothing is served from a cache; the forward pass is not counted.
The ratio is the plan's median over the one-by-one median.

Run: python -m pytest tests/benchmarks/test_bench_plan.py --benchmark-enable
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from bench_setups import humanoid_controller

from actionframes.control._plan import DescriptorPlan


@pytest.fixture(scope="module")
def tick():
    c = humanoid_controller()
    tasks = list(c.tasks.values())
    kins = [c.robot.kinematics(c.q), c.robot.kinematics(c.q)]
    return tasks, kins


def test_bench_plan_tasks_one_by_one(benchmark, tick):
    benchmark.group = "tick tasks: one by one vs plan"
    tasks, kins = tick
    cycle = itertools.cycle(kins)

    def run():
        kin = next(cycle)
        return [(t.value(kin), t.jacobian(kin)) for t in tasks]

    benchmark(run)


def test_bench_plan_tasks_plan(benchmark, tick):
    benchmark.group = "tick tasks: one by one vs plan"
    benchmark.extra_info["peer"] = "test_bench_plan_tasks_one_by_one"
    tasks, kins = tick
    plan = DescriptorPlan(tasks)
    benchmark.extra_info["rows"] = plan.dim
    cycle = itertools.cycle(kins)
    x, J = benchmark(lambda: plan.evaluate(next(cycle)))
    kin = kins[0]
    np.testing.assert_allclose(x, np.concatenate([t.value(kin) for t in tasks]), atol=1e-14)
    np.testing.assert_allclose(J, np.vstack([t.jacobian(kin) for t in tasks]), atol=1e-14)
