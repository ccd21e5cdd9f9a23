"""Links hanging from the same body whose collision shapes overlap within their joints' ranges
are found at the first reset and reported (iCub: its lap belt and hips)."""

from __future__ import annotations

import warnings

import pytest
from real_robots import G1_URDF, ROBOTS

from actionframes import Robot
from actionframes.physics import Simulation
from actionframes.run.runner import physics_model_lines

ICUB = ROBOTS / "icub_description" / "robots" / "icub_reduced.urdf"


def _robot(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Robot.from_urdf(path, floating_base=True)


def test_the_icub_lap_belt_enters_its_hips_within_the_torso_pitch_range():
    robot = _robot(ICUB)
    with Simulation(robot, visuals=False) as sim:
        assert sim.range_overlaps == ()  # found at the first reset
        sim.reset(robot.q_home)
        assert sim.closest_distance("l_hip_1", "torso_1") > 0.001  # apart at the start (1.6 mm)
        found = {o.links: o for o in sim.range_overlaps}
        assert set(found) == {("l_hip_1", "torso_1"), ("r_hip_1", "torso_1")}
        overlap = found[("l_hip_1", "torso_1")]
        assert overlap.depth == pytest.approx(0.040, abs=0.002)
        assert dict(overlap.at)["torso_pitch"] == pytest.approx(robot.q_min[robot.joint_index("torso_pitch")])
        assert "'l_hip_1' and 'torso_1' overlap by up to 40 mm" in str(overlap)
        # the scan leaves the pose as it was set
        assert sim.closest_distance("l_hip_1", "torso_1") > 0.001


def test_none_on_the_g1_and_none_without_self_collision():
    g1 = _robot(G1_URDF)
    with Simulation(g1, visuals=False) as sim:
        sim.reset(g1.q_home)
        assert sim.range_overlaps == ()
    icub = _robot(ICUB)
    with Simulation(icub, visuals=False, self_collision=False) as sim:
        sim.reset(icub.q_home)
        assert sim.range_overlaps == ()


def test_the_overlaps_are_report_lines():
    report = {"simulation": {"range_overlaps": [{"note": "the collision shapes of 'a' and 'b' overlap"}]}}
    assert physics_model_lines(report) == ["the collision shapes of 'a' and 'b' overlap"]
