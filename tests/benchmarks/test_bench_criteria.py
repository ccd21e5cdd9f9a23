"""Benchmarks: cost and gradient of each built-in null-space criterion on the humanoid.

The forward pass is shared and not counted (a criterion reads one Kinematics). The
collision criterion is measured here with the 20 pairs of the control tick; how it grows
with 10, 50 and 200 pairs is in test_bench_control.py, and the whole tick by pairs in
test_bench_scaling.py.

Run: python -m pytest tests/benchmarks --benchmark-enable -k criteria
"""

from __future__ import annotations

import numpy as np
import pytest
from bench_setups import GROUPS

import actionframes
from actionframes import registry

#: benchmark id → (criterion name, parameters)
CRITERIA = {
    "joint_limits": ("joint_limits", {}),
    "rest_posture": ("rest_posture", {}),
    "collision_20_pairs": ("collision", {"groups": GROUPS}),
}


@pytest.fixture(scope="module")
def humanoid():
    return actionframes.load_robot("humanoid")


@pytest.mark.parametrize("case", list(CRITERIA))
def test_bench_criterion(benchmark, humanoid, case):
    benchmark.group = "criteria"
    name, params = CRITERIA[case]
    criterion = registry.load_criterion(name)(humanoid, **params)
    kin = humanoid.kinematics(humanoid.random_configuration(1, margin=0.1))
    v = benchmark(criterion.evaluate, kin)
    assert np.isfinite(v.cost) and v.gradient.shape == (humanoid.dof,)
    if hasattr(v, "distances"):
        benchmark.extra_info["pairs"] = len(v.distances)
