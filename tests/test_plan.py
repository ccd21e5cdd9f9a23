"""DescriptorPlan: many algebra-built tasks in one compiled call give exactly what each task gives."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.control._plan import DescriptorPlan, algebra_of
from actionframes.descriptors.relative import RelativeKinematics
from actionframes.errors import ParameterError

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


#: The plan (compiled) and a task (numpy) compute the same quantities in different orders, so
#: they agree to some hundred roundings of the largest magnitude involved, not to the last
#: bit (and a compiled kernel can round differently as compiled or loaded from the cache).
ROUNDING = 1e-13


def assert_same(got, want, what):
    want = np.asarray(want)
    scale = max(1.0, float(np.abs(want).max(initial=0.0)))
    np.testing.assert_allclose(got, want, rtol=0, atol=ROUNDING * scale, err_msg=what)


def test_plan_equals_the_tasks_one_by_one(robot):
    tasks = [registry.load_task(name)(robot, **params) for name, params in TASKS]
    plan = DescriptorPlan(tasks)
    assert plan.dim == sum(t.dim for t in tasks)
    for seed in range(3):
        kin = robot.kinematics(robot.random_configuration(seed))
        x, J = plan.evaluate(kin)
        for task, rows in zip(tasks, plan.slices):
            assert_same(x[rows], task.value(kin), repr(task))
            assert_same(J[rows], task.jacobian(kin), repr(task))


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
    assert_same(x[plan.slices[1]], height.value(kin), "height")
    assert_same(J[plan.slices[1]], height.jacobian(kin), "height")


def test_a_plan_primes_its_algebra_tasks_from_one_call_and_the_controller_compiles_them_all(robot):
    from actionframes.control.controller import Controller

    feet = [registry.load_task("pose")(robot, effector=f) for f in ("l_sole", "r_sole")]
    hand = registry.load_task("position")(robot, effector="r_hand_tip")
    joint = registry.load_task("joint")(robot, joints="head_pan")
    plan = DescriptorPlan([*feet, hand, joint], given=True)  # the joint task: off the algebra, given
    assert plan.reasons[:3] == [None, None, None] and "no 'algebra'" in plan.reasons[3]
    kin = robot.kinematics(robot.q_home)
    plan.prime(kin)
    bases = [t._cache[1].base for t in (*feet, hand)]  # one call served all three: views of one x
    assert bases[0] is not None and all(b is bases[0] for b in bases)
    assert all(t._cache[0] is kin for t in (*feet, hand)) and joint._cache[1].base is not bases[0]
    x, J = plan.evaluate(kin)
    np.testing.assert_array_equal(x[plan.slices[3]], joint.value(kin))  # the given rows, from the task
    np.testing.assert_array_equal(J[plan.slices[3]], joint.jacobian(kin))
    c = Controller(robot)
    for name, task in zip(("l", "r", "hand", "head"), (*feet, hand, joint)):
        c.add_task(name, task)
    c.step(0.01)
    assert c.compiled and c.evaluated_in_python()["tasks"] == {}  # the joint task by its compiled form


def test_the_plan_computes_every_standard_error_in_its_call(robot):
    tasks = [registry.load_task(name)(robot, **params) for name, params in TASKS]
    plan = DescriptorPlan(tasks)
    assert plan.standard_errors
    rng = np.random.default_rng(3)
    for seed in range(3):
        kin = robot.kinematics(robot.random_configuration(seed))
        xc = plan.evaluate(kin).x + rng.normal(0.0, 0.3, plan.dim)
        x, J, e = plan.evaluate_errors(kin, xc)
        for task, rows in zip(tasks, plan.slices):
            assert_same(e[rows], task.error(xc[rows], x[rows]), repr(task))
    with pytest.raises(ParameterError, match=rf"xc must have shape \({plan.dim},\)"):
        plan.evaluate_errors(kin, xc[:-1])


class _HalfError(registry.load_task("position")):  # a task on the algebra with an error of its own
    def error(self, target, value):
        return 0.5 * (np.asarray(target) - np.asarray(value))


def test_a_task_with_an_error_of_its_own_keeps_it(robot):
    from actionframes.control.controller import Controller

    own = _HalfError(robot, effector="r_hand_tip")
    plan = DescriptorPlan([registry.load_task("com")(robot), own])
    assert not plan.standard_errors
    with pytest.raises(ParameterError, match="an error of its own"):
        plan.evaluate_errors(robot.kinematics(robot.q_home), np.zeros(plan.dim))
    c = Controller(robot)
    c.add_task("com", registry.load_task("com")(robot))
    c.add_task("hand", own, target=own.value(c.kinematics) + (0.1, 0.0, 0.0))
    r = c.step(0.01)
    np.testing.assert_allclose(r.errors["hand"], (0.05, 0.0, 0.0), atol=1e-12)  # halved: its own error was used


def _reach(robot, whole: bool, monkeypatch):
    """The tick with every task in one plan call (the compiled tick), or (``whole=False``)
    the reference tick task by task."""
    from actionframes.control import controller as C
    from actionframes.testing import ReferenceSolver

    c = C.Controller(robot) if whole else C.Controller(robot, solver=ReferenceSolver(robot))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    c.add_task("com", load("com")(robot, components="xy", reference="support"), target=([-0.02, 0.02], 0.0))
    c.add_task(
        "gaze",
        load("polar")(robot, effector="head", axis="x"),
        target=(1.4, 0.3),
        priority=1,
        gain=0.5,
        trajectory="min_jerk",
    )
    c.add_task(
        "hand",
        load("position")(robot, effector="r_hand_tip"),
        target=(0.35, -0.2, 0.9),
        priority=1,
        trajectory="attractor",
    )
    c.add_task("tilt", load("euler")(robot, effector="upper_body"), activation=0.0, priority=1)
    records = []
    for k in range(60):
        if k == 20:
            c.set_activation("tilt", 1.0, duration=0.2)
        records.append(c.step(0.01))
    assert c.compiled is whole  # the path under test was taken
    return records


def test_the_tick_from_one_plan_call_equals_the_tick_task_by_task(robot, monkeypatch):
    """Intervals, gains, priorities, a task off and blending in, several trajectories."""
    whole, single = _reach(robot, True, monkeypatch), _reach(robot, False, monkeypatch)
    for a, b in zip(whole, single):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        for name in a.errors:
            np.testing.assert_allclose(a.errors[name], b.errors[name], rtol=0, atol=1e-12)
            np.testing.assert_allclose(a.values[name], b.values[name], rtol=0, atol=1e-12)
            assert a.activations[name] == b.activations[name]
    assert whole[-1].goal_error("hand") < whole[0].goal_error("hand")  # it moved
