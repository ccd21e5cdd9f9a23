"""DescriptorPlan: many algebra-built tasks in one compiled call give exactly what each task gives."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.errors import ParameterError
from actionframes.plan import DescriptorPlan, algebra_of
from actionframes.relative import RelativeKinematics

TASKS = [
    ("pose", {"effector": "l_sole"}),
    ("pose", {"effector": "r_hand", "point": (0.05, 0, 0), "reference": "support"}),
    ("com", {"components": "xy", "reference": "support"}),
    ("com", {"root": "l_shoulder_pitch_link", "reference": "upper_body", "expressed_in": "head"}),
    ("position", {"effector": "r_hand_tip"}),
    ("position", {"effector": "l_hand", "reference": "r_hand", "expressed_in": "support", "components": "zx"}),
    ("position", {"effector": "head", "reference": "gaze", "components": "yz"}),
    ("euler", {"effector": "l_hand", "reference": "r_hand"}),
    ("euler", {"effector": "l_hand", "reference": "r_hand", "expressed_in": "head"}),
    ("polar", {"effector": "l_hand", "axis": "x", "reference": "support"}),
    ("inclination", {"effector": "upper_body"}),
]


@pytest.fixture(scope="module")
def robot():
    return actionframes.load_robot("humanoid")


def test_plan_equals_the_tasks_one_by_one(robot):
    tasks = [registry.load_task(name)(robot, **params) for name, params in TASKS]
    plan = DescriptorPlan(tasks)
    assert plan.dim == sum(t.dim for t in tasks)
    for seed in range(3):
        kin = robot.kinematics(robot.random_configuration(seed))
        x, J = plan.evaluate(kin)
        for task, rows in zip(tasks, plan.slices):
            np.testing.assert_allclose(x[rows], task.value(kin), rtol=0, atol=1e-14, err_msg=repr(task))
            np.testing.assert_allclose(J[rows], task.jacobian(kin), rtol=0, atol=1e-14, err_msg=repr(task))


def test_every_builtin_on_the_algebra_declares_it(robot):
    for name, params in TASKS:
        rel, flavour = algebra_of(registry.load_task(name)(robot, **params))
        assert isinstance(rel, RelativeKinematics) and flavour in ("position", "euler", "pose", "polar", "inclination")
    assert algebra_of(registry.load_task("joint")(robot, joints="head_pan")) is None


def test_plan_refuses_what_it_cannot_evaluate(robot):
    with pytest.raises(ParameterError, match="JointTask declares no 'algebra'"):
        DescriptorPlan([registry.load_task("joint")(robot, joints="head_pan")])
    with pytest.raises(ParameterError, match="at least one task"):
        DescriptorPlan([])
    other = actionframes.load_robot("humanoid")
    with pytest.raises(ParameterError, match="another robot"):
        DescriptorPlan([registry.load_task("com")(robot), registry.load_task("com")(other)])


def test_a_third_party_task_on_the_algebra_joins_the_plan(robot):
    pytest.importorskip("actionframes_example", reason="the sample plugin is not installed")
    height = registry.load_task("height")(robot, body="head", reference="support")
    hand = registry.load_task("position")(robot, effector="r_hand_tip")
    plan = DescriptorPlan([hand, height])
    kin = robot.kinematics(robot.random_configuration(8))
    x, J = plan.evaluate(kin)
    np.testing.assert_allclose(x[plan.slices[1]], height.value(kin), atol=1e-14)
    np.testing.assert_allclose(J[plan.slices[1]], height.jacobian(kin), atol=1e-14)


def test_the_controller_evaluates_its_algebra_tasks_in_one_plan(robot):
    from actionframes.controller import Controller

    c = Controller(robot)
    feet = [registry.load_task("pose")(robot, effector=f) for f in ("l_sole", "r_sole")]
    hand = registry.load_task("position")(robot, effector="r_hand_tip")
    joint = registry.load_task("joint")(robot, joints="head_pan")
    for name, task in zip(("l", "r", "hand", "head"), (*feet, hand, joint)):
        c.add_task(name, task)
    kin = c.kinematics
    c.step(0.01)
    bases = [t._cache[1].base for t in (*feet, hand)]  # one call served all three: views of one x
    assert bases[0] is not None and all(b is bases[0] for b in bases)
    assert all(t._cache[0] is kin for t in (*feet, hand)) and joint._cache[1].base is not bases[0]
    c.remove_task("r")  # a new plan for the new set of tasks
    kin = c.kinematics
    c.step(0.01)
    assert feet[1]._cache[0] is not kin and feet[0]._cache[0] is kin and hand._cache[0] is kin
