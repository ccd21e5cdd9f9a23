"""A robot that grows: tasks, criteria, the solver and the controller keep working when
objects are added to the robot after they were made (a free object adds six dofs)."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes.control.controller import Controller
from actionframes.model.geometry import Collision, Sphere
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.criteria.rest_posture import RestPosture
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.joint import JointTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01

CRITERIA = {
    "joint_limits": lambda r: JointLimits(r),
    "rest_posture": lambda r: RestPosture(r),
    "collision": lambda r: CollisionAvoidance(r, groups=[["r_forearm", "r_hand"], ["upper_body", "l_thigh"]]),
}


@pytest.mark.parametrize("name", sorted(CRITERIA))
def test_a_criterion_made_before_an_object_was_added(name):
    robot = actionframes.load_robot("humanoid")
    crit = CRITERIA[name](robot)
    before = crit.evaluate(robot.kinematics(robot.q_home))
    robot.add_object("ball", [Collision(Sphere(0.05))], position=(0.4, -0.2, 1.0), free=True)
    after = crit.evaluate(robot.kinematics(robot.q_home))
    assert after.gradient.shape == (robot.dof,) == (before.gradient.size + 6,)
    np.testing.assert_allclose(after.gradient[: before.gradient.size], before.gradient, atol=1e-12)
    assert after.cost == pytest.approx(before.cost)


def test_a_controller_keeps_running_when_the_robot_grows():
    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("com", ComTask(robot, components="xy", reference="support"), priority=0)
    c.add_task("elbow", JointTask(robot, joints="r_elbow"), priority=1)
    c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), target=(0.3, -0.2, 0.9), priority=1)
    for make in CRITERIA.values():
        c.add_criterion(make(robot))
    c.run(0.1, DT)
    dof = robot.dof
    robot.add_object("ball", [Collision(Sphere(0.05))], position=(0.4, -0.2, 1.0), free=True)
    c.set_object_pose("ball", (0.45, -0.2, 1.0))
    c.add_task(
        "gaze",
        PositionTask(robot, effector="ball", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory="attractor",
        priority=1,
    )
    rec = c.run(1.0, DT)
    assert rec.q.shape[1] == robot.dof == dof + 6
    assert np.all(np.isfinite(rec.q))
    np.testing.assert_allclose(rec.q[-1, dof : dof + 3], (0.45, -0.2, 1.0))  # the object stays where it was put
    assert rec.results[-1].goal_error("hand") < 0.05
    assert np.abs(rec.results[-1].errors["l_foot"]).max() < 1e-3
