"""The random long run (examples/random_long_run.py) in a short form: random, often
unreachable hand targets with fast re-goaling and an often impossible gaze, at 1 kHz."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "examples" / "random_long_run.py"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("random_long_run", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # (its dataclass looks itself up there)
    spec.loader.exec_module(module)
    return module


def test_priorities_and_an_acceleration_bound_keep_the_robot_sane(script):
    rep = script.run(steps=2000, dt=0.001, seed=1, acceleration_limit=500.0)
    assert rep.non_finite == 0 and rep.limit_violations == 0
    assert rep.feet_drift < 1e-3  # [m or rad]
    assert rep.com_drift < 5e-3  # [m]
    assert rep.max_qdd <= 500.0 * (1 + 1e-9)  # [rad/s²]
    assert rep.cap_share < 0.01
    assert rep.target_excursion <= 0.01 + 1e-9  # MinimumJerk's overshoot bound [m]


def test_without_them_the_same_run_drags_the_feet_and_chatters(script):
    rep = script.run(steps=600, dt=0.001, seed=1, priorities=False, acceleration_limit=None)
    assert rep.non_finite == 0 and rep.limit_violations == 0
    assert rep.feet_drift > 1e-2 and rep.max_qdd > 2000.0


def test_the_default_bound_holds_the_accelerations(script):
    rep = script.run(steps=2000, dt=0.001, seed=1)  # a scenario's default bound: 500 rad/s² for the humanoid
    assert rep.non_finite == 0 and rep.limit_violations == 0 and rep.feet_drift < 1e-3
    assert rep.max_qdd <= 500.0 * (1 + 1e-9)  # [rad/s²]; 1.05e4 without a bound
