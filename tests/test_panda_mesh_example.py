"""The Panda example: mesh collision avoidance keeps the arm off its own base while the hand
reaches beside it; without the criterion the same reach runs into the base."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))

import panda_mesh_self_avoidance as panda  # noqa: E402


@pytest.fixture(scope="module")
def runs():
    return panda.run()


def test_the_criterion_keeps_the_mesh_arm_off_the_base(runs):
    blind, avoiding = runs
    assert not blind.avoid and avoiding.avoid
    assert blind.distance.min() < -0.01  # the straight reach: the fingers 2 cm into the base
    assert avoiding.distance.min() > 0.02  # with the criterion: clear by more than 2 cm all the way
    for r in runs:  # the hand reaches the point either way: the avoidance is in the null space
        assert r.hand_error < 1e-3
        assert np.all(np.isfinite(r.q))


def test_the_example_runs_and_draws(tmp_path, capsys):
    assert panda.main(["--pictures", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "with the criterion" in out and (tmp_path / "panda_mesh_self_avoidance.png").is_file()
    assert (EXAMPLES / "pictures" / "panda_mesh_self_avoidance.png").is_file()


def test_a_hard_minimum_distance_holds_between_mesh_links(runs):
    """The same reach with the potential off and ``d_min`` = 2 cm on the arm-base mesh pairs:
    the fingers stop at the bound (the blind reach goes 2 cm into the base)."""
    from actionframes.control.controller import Controller
    from actionframes.control.trajectory import LinearAttractor
    from actionframes.plugins.criteria.collision import CollisionAvoidance
    from actionframes.plugins.criteria.joint_limits import JointLimits
    from actionframes.plugins.tasks.position import PositionTask

    robot = panda.make_robot()
    c = Controller(robot, q0=panda.HOME)
    c.add_task(
        "hand", PositionTask(robot, effector="panda_hand"), target=panda.TARGET, trajectory=LinearAttractor(tau=0.5)
    )
    c.add_criterion(JointLimits(robot), alpha=1.0)
    bounded = CollisionAvoidance(robot, groups=[panda.ARM, panda.BASE], d_B=panda.D_B, d_min=0.02)
    c.add_criterion(bounded, alpha=0.0, name="collision")
    rec = c.run(panda.DURATION, panda.DT)
    d = np.array([bounded.distances(robot.kinematics(q)).min() for q in rec.q])
    assert d.min() >= 0.02 - 1e-4 and d.min() < 0.021  # pressed against the bound, not through it
    assert runs[0].distance.min() < -0.01  # the same reach without: into the base
