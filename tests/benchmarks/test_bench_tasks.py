"""Benchmarks: value + Jacobian of each built-in task descriptor on the humanoid at home.

The forward pass is shared and not counted: two Kinematics of the home pose alternate, so
every call evaluates afresh (a task computes x and J once per Kinematics), frames
included. Budget (docs/design.md §9, 1 kHz loop): a few µs per task.

Run: python -m pytest tests/benchmarks --benchmark-enable -k tasks
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import actionframes
from actionframes import registry

#: benchmark id → (task name, parameters)
TASKS = {
    "position": ("position", {"effector": "l_hand_tip"}),
    "position_gaze": ("position", {"effector": "r_hand", "reference": "head", "components": "yz"}),
    "position_hand_in_hand_in_head": (
        "position",
        {"effector": "l_hand", "reference": "r_hand", "expressed_in": "head"},
    ),
    "euler": ("euler", {"effector": "l_hand", "reference": "r_hand"}),
    "polar": ("polar", {"effector": "l_hand", "axis": "x", "reference": "head"}),
    "inclination": ("inclination", {"effector": "upper_body"}),
    "com": ("com", {}),
    "com_support": ("com", {"components": "xy", "reference": "support"}),
    "joint": ("joint", {"joints": ["head_pan", "head_tilt"]}),
    "linear_momentum": ("linear_momentum", {}),
    "angular_momentum": ("angular_momentum", {}),
    "pose": ("pose", {"effector": "l_sole"}),
}


@pytest.fixture(scope="module")
def humanoid():
    return actionframes.load_robot("humanoid")


@pytest.mark.parametrize("case", sorted(TASKS))
def test_bench_task_value_and_jacobian(benchmark, humanoid, case):
    benchmark.group = "tasks"
    name, params = TASKS[case]
    task = registry.load_task(name)(humanoid, **params)
    qd = np.full(humanoid.dof, 0.1)
    kins = itertools.cycle([humanoid.kinematics(humanoid.q_home, qd), humanoid.kinematics(humanoid.q_home, qd)])

    def evaluate():
        kin = next(kins)
        return task.value(kin), task.jacobian(kin)

    x, J = benchmark(evaluate)
    assert x.shape == (task.dim,) and J.shape == (task.dim, humanoid.dof)
    assert np.all(np.isfinite(J))


@pytest.mark.parametrize("name", ["euler", "polar", "pose"])
def test_bench_task_error(benchmark, humanoid, name):
    benchmark.group = "task errors"
    task = registry.load_task(name)(humanoid, **TASKS[name][1])
    kin = humanoid.kinematics(humanoid.q_home)
    x = task.value(kin)
    target = x + 0.1
    e = benchmark(task.error, target, x)
    assert e.shape == (task.dim,) and np.linalg.norm(e) > 0
