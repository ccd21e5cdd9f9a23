"""A third-party task written on the public descriptor algebra costs what a built-in of
the same size costs: the sample plugin's ``height`` (1 row, a point's z in a frame) against
the built-in ``position`` with ``components="z"``, on the same bodies and frames, value +
Jacobian on a fresh Kinematics (as in test_bench_tasks.py). The ratio in the table is the
plugin's median over the built-in's (the aim: within 10 %).

Run: python -m pytest tests/benchmarks/test_bench_plugin_task.py --benchmark-enable
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import actionframes
from actionframes import registry

pytest.importorskip(
    "actionframes_example", reason="the sample plugin is not installed (pip install ./examples/plugin_example)"
)

#: id → (height parameters, the built-in position task's)
CASES = {
    "world": (
        {"body": "head", "point": (0.05, 0.0, 0.08)},
        {"effector": "head", "point": (0.05, 0.0, 0.08), "components": "z"},
    ),
    "support": (
        {"body": "head", "reference": "support"},
        {"effector": "head", "reference": "support", "components": "z"},
    ),
}


@pytest.fixture(scope="module")
def humanoid():
    return actionframes.load_robot("humanoid")


def _bench(benchmark, humanoid, task):
    kins = itertools.cycle([humanoid.kinematics(humanoid.q_home), humanoid.kinematics(humanoid.q_home)])

    def evaluate():
        kin = next(kins)
        return task.value(kin), task.jacobian(kin)

    return benchmark(evaluate)


@pytest.mark.parametrize("case", sorted(CASES))
def test_bench_builtin_position_z(benchmark, humanoid, case):
    benchmark.group = "third-party task vs built-in"
    _bench(benchmark, humanoid, registry.load_task("position")(humanoid, **CASES[case][1]))


@pytest.mark.parametrize("case", sorted(CASES))
def test_bench_plugin_height(benchmark, humanoid, case):
    benchmark.group = "third-party task vs built-in"
    benchmark.extra_info["peer"] = f"test_bench_builtin_position_z[{case}]"
    height = registry.load_task("height")(humanoid, **CASES[case][0])
    builtin = registry.load_task("position")(humanoid, **CASES[case][1])
    x, J = _bench(benchmark, humanoid, height)
    kin = humanoid.kinematics(humanoid.q_home)
    np.testing.assert_array_equal(x, builtin.value(kin))
    np.testing.assert_array_equal(J, builtin.jacobian(kin))


def _tick_with(robot, task):
    """The feet, the COM over the support frame and ``task`` (the head's height over the
    support frame), joint limits: a controller on the compiled tick, stepped into place."""
    from actionframes.control.controller import Controller

    c = Controller(robot)
    c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", registry.load_task("pose")(robot, effector="r_sole"))
    c.add_task("com", registry.load_task("com")(robot, components="xy", reference="support"))
    c.add_task("head", task, target=task.value(c.kinematics) - 0.05, trajectory="attractor")
    c.add_criterion(registry.load_criterion("joint_limits")(robot))
    assert c.compiled  # the third-party task is evaluated in the same compiled call as the built-ins
    for _ in range(20):
        c.step(0.01)
    return c


def test_bench_tick_builtin_position_z(benchmark, humanoid):
    benchmark.group = "third-party task vs built-in: the whole tick"
    c = _tick_with(humanoid, registry.load_task("position")(humanoid, **CASES["support"][1]))
    benchmark(c.step, 0.01)


def test_bench_tick_plugin_height(benchmark, humanoid):
    benchmark.group = "third-party task vs built-in: the whole tick"
    benchmark.extra_info["peer"] = "test_bench_tick_builtin_position_z"
    height = registry.load_task("height")(humanoid, **CASES["support"][0])
    c = _tick_with(humanoid, height)
    r = benchmark(c.step, 0.01)
    assert r.errors["head"].shape == (1,) and c.compiled
