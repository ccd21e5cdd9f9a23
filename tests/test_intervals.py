"""Task intervals (Gienger 2006): a component with a target [lo, hi] pulls only while
outside it, blends in continuously near its bounds, and leaves its freedom to the other
tasks inside; in the API and in scenarios."""

from __future__ import annotations

import numpy as np
import pytest

from actionframes.control.controller import INTERVAL_BLEND, Controller, interval_error
from actionframes.errors import ParameterError, ScenarioError
from actionframes.plugins.tasks.angular_momentum import AngularMomentumTask
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01
BOX = ([-0.03, 0.03], [-0.02, 0.02])  # the COM anywhere in a box over the middle of the feet [m]


def test_interval_error_is_zero_inside_the_distance_outside_and_continuous():
    half = np.array([0.1, 0.0])
    for e, expected, a in [(0.0, 0.0, 0.0), (0.05, 0.0, 0.0), (0.1, 0.0, 1.0), (0.25, 0.15, 1.0), (-0.3, -0.2, 1.0)]:
        out, act = interval_error(np.array([e, e]), half)
        assert out[0] == pytest.approx(expected) and act[0] == pytest.approx(a)
        assert out[1] == e and act[1] == 1.0  # a plain component passes through
    # continuous across the bound and the blend zone: no jump between close samples
    es = np.linspace(-0.3, 0.3, 60001)
    outs, acts = zip(*(interval_error(np.array([e]), half[:1]) for e in es))
    outs, acts = np.concatenate(outs), np.concatenate(acts)
    assert np.abs(np.diff(outs)).max() <= 1.001 * (es[1] - es[0])
    assert np.abs(np.diff(acts)).max() < 1e-3
    inside = np.abs(es) < 0.1 * (1 - INTERVAL_BLEND) - 1e-9
    assert np.all(acts[inside] == 0.0) and np.all(outs[inside] == 0.0)


def run(robot, com_target, duration=2.0):
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("com", ComTask(robot, components="xy", reference="support"), target=com_target)
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.35, 0.0, 0.1), trajectory="min_jerk", priority=1)
    return c, c.run(duration, DT)


def test_the_com_stays_in_its_box_and_leaves_the_rest_to_the_reach(robot):
    c, rec = run(robot, BOX)
    com = np.array([r.values["com"] for r in rec.results])
    lo, hi = np.array(BOX).T
    assert np.all(com >= lo - 1e-3) and np.all(com <= hi + 1e-3)
    assert com[:, 0].max() > 0.02  # it used the box
    first = rec.results[0]
    assert np.all(first.solver.activation[12:14] == 0.0)  # at the centre the rows are off
    np.testing.assert_array_equal(first.errors["com"], 0.0)
    assert c.interval("com").tolist() == [0.03, 0.02] and c.interval("hand") is None
    assert rec.results[-1].goal_error("hand") < 1e-3
    assert rec.goal_errors["com"][-1].tolist() == [0.0, 0.0]  # inside: no goal error
    # a point target holds the COM where the box lets the reach move it
    _, plain = run(robot, (0.0, 0.0))
    assert np.abs([r.values["com"] for r in plain.results[5:]]).max() < 1e-3  # (it starts 8.7 mm off)


def test_interval_targets_in_set_target_and_as_bounds(robot):
    c = Controller(robot)
    task = ComTask(robot, components="xy", reference="support")
    c.add_task("com", task, target=np.array([[-0.01, 0.01], [0.0, 0.0]]))
    assert c.interval("com").tolist() == [0.01, 0.0]
    c.set_target("com", ([0.1, 0.2], 0.0))  # the centre moves by the trajectory, the width at once
    np.testing.assert_allclose(c.goals["com"], [0.15, 0.0])
    c.set_target("com", (0.0, 0.0))
    assert c.interval("com") is None


@pytest.mark.parametrize(
    "target, match",
    [
        (([0.1, -0.1], 0.0), "lo <= hi"),
        (([0.0, np.inf], 0.0), "finite"),
        (([0.0, 0.1, 0.2], 0.0), "component 'x'"),
        (([0.0, 0.1],), "2 element"),
        (np.zeros((2, 3)), "shape"),
    ],
)
def test_bad_intervals_are_refused(robot, target, match):
    c = Controller(robot)
    with pytest.raises(ParameterError, match=match):
        c.add_task("com", ComTask(robot, components="xy"), target=target)


def test_velocity_level_tasks_take_no_interval(robot):
    c = Controller(robot)
    with pytest.raises(ParameterError, match="velocity-level"):
        c.add_task("L", AngularMomentumTask(robot), target=([-1.0, 1.0], 0.0, 0.0))


def test_intervals_in_a_scenario(tmp_path):
    from actionframes.scenario.definition import build, load

    text = """
[robot]
name = "humanoid"
[[tasks]]
name = "com"
type = "com"
components = "xyz"
target = [[-0.03, 0.03], [-0.02, 0.02], 0.8]
schedule = [{ time = 0.5, target = [[0.0, 0.04], 0.0, 0.8], duration = 0.5 }]
"""
    f = tmp_path / "s.toml"
    f.write_text(text)
    built = build(load(f))
    np.testing.assert_allclose(built.controller.interval("com"), [0.03, 0.02, 0.0])
    np.testing.assert_allclose(built.controller.goals["com"], [0.0, 0.0, 0.8])
    f.write_text(text.replace("[-0.03, 0.03]", "[0.03, -0.03]"))
    with pytest.raises(ScenarioError, match=r"target\[0\].*lo <= hi"):
        load(f)
    f.write_text(text.replace("[-0.03, 0.03]", "[-0.03, 0.03, 1]"))
    with pytest.raises(ScenarioError, match=r"target\[0\]"):
        load(f)
