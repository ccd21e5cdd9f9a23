"""The compiled tick (actionframes.control._tick) against the tick task by task, and the
joint-space quadratic form of the criteria it evaluates itself."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.control.controller import Controller
from actionframes.control.solver import Solver
from actionframes.descriptors.criterion import Criterion, CriterionValue, JointQuadratic
from actionframes.descriptors.task import Task
from actionframes.errors import ConfigurationError, ParameterError
from actionframes.model.geometry import Collision, Sphere
from actionframes.testing import ConformanceError, ReferenceSolver, check_criterion_gradient

GROUPS = [["r_upper_arm", "r_forearm", "r_hand"], ["upper_body", "l_thigh", "r_thigh", "head"]]


def _run(compiled: bool, priority: int = 0, ticks: int = 60) -> tuple[Controller, list]:
    """A tick with every row kind the compiled call forms: a derived frame (support), a
    frame of its own (gaze), an interval target, a gain, a task off, a task blending in,
    three generators, the joint-space quadratics at α ≠ 1, the collision criterion
    evaluated in Python, an acceleration bound; with ``priority=1`` the gaze and the hand
    are a level below the others."""
    robot = actionframes.load_robot("humanoid")
    robot.add_object("ball", [Collision(Sphere(0.03))], position=(1.0, 0.2, 1.0))
    make = Solver if compiled else ReferenceSolver
    c = Controller(robot, solver=make(robot, acceleration_limit=300.0, damping=0.02))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    c.add_task("com", load("com")(robot, components="xy", reference="support"), target=([-0.02, 0.02], 0.0))
    c.add_task(
        "gaze",
        load("position")(robot, effector="ball", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory="attractor",
        gain=0.5,
        priority=priority,
    )
    hand = load("position")(robot, effector="r_hand_tip", weight=(1.0, 2.0, 0.5))
    c.add_task(
        "hand", hand, target=hand.value(c.kinematics) + (0.15, 0.05, 0.2), trajectory="min_jerk", priority=priority
    )
    c.add_task("tilt", load("euler")(robot, effector="upper_body"), activation=0.0)
    c.add_criterion(registry.load_criterion("rest_posture")(robot), alpha=0.1)
    c.add_criterion(registry.load_criterion("joint_limits")(robot), alpha=1.0)
    c.add_criterion(registry.load_criterion("collision")(robot, groups=GROUPS), alpha=3.0, name="collision")
    assert c.compiled is compiled  # the path under test is taken
    records = []
    for k in range(ticks):
        if k == 20:
            c.set_activation("tilt", 1.0, duration=0.2)
        if k == 30:
            c.set_alpha("collision", 2.0)
        records.append(c.step(0.01))
    return c, records


@pytest.mark.parametrize("priority", [0, 1], ids=["one level", "two levels"])
def test_the_compiled_tick_equals_the_tick_task_by_task(priority):
    (cc, fast), (cs, slow) = _run(True, priority), _run(False, priority)
    assert cc.compiled and not cs.compiled
    for a, b in zip(fast, slow):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.qd, b.qd, rtol=0, atol=1e-10)
        for name in a.errors:
            np.testing.assert_allclose(a.errors[name], b.errors[name], rtol=0, atol=1e-12)
            np.testing.assert_allclose(a.values[name], b.values[name], rtol=0, atol=1e-12)
            np.testing.assert_allclose(a.targets[name], b.targets[name], rtol=0, atol=1e-12)
            assert a.activations[name] == b.activations[name]
        assert list(a.costs) == list(b.costs) == ["RestPosture", "JointLimits", "collision"]
        for name in a.criteria:
            assert a.costs[name] == pytest.approx(b.costs[name], rel=1e-12, abs=1e-15)
            np.testing.assert_allclose(a.criteria[name].gradient, b.criteria[name].gradient, rtol=0, atol=1e-12)
        sa, sb = a.solver, b.solver
        for field in ("dq", "requested", "achieved", "activation", "task_motion", "nullspace_motion"):
            np.testing.assert_allclose(getattr(sa, field), getattr(sb, field), rtol=0, atol=1e-12, err_msg=field)
        assert (sa.locked, sa.iterations, sa.capped) == (sb.locked, sb.iterations, sb.capped)
        assert sa.speed_scale == pytest.approx(sb.speed_scale, abs=1e-12)
        assert sa.damping == sb.damping
    assert fast[-1].goal_error("hand") < 0.5 * fast[0].goal_error("hand")  # it moved
    assert fast[5].solver.requested.size == 12 + 2 + 2 + 3  # the tilt's rows are left out at activation 0
    assert fast[25].solver.requested.size == 12 + 2 + 2 + 3 + 3  # ... and blend in


def test_every_tick_is_compiled_unless_the_solver_solves_in_its_own_way():
    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("hand", load("position")(robot, effector="r_hand_tip"))
    assert c.compiled
    c.add_criterion(registry.load_criterion("collision")(robot, groups=GROUPS, d_min=0.01))  # hard bounds too
    assert c.compiled
    c.add_criterion(registry.load_criterion("joint_limits")(robot))
    assert c.compiled
    d = Controller(robot)
    d.add_task("height", _Height(robot))  # a task off the algebra: evaluated in Python, rows passed in
    assert d.compiled
    d.step(0.01)
    assert Controller(robot, solver=_PlainSubclass(robot)).compiled  # a subclass keeps Solver's solve
    e = Controller(robot, solver=ReferenceSolver(robot))  # a solve of its own: the tick task by task
    e.add_task("height", _Height(robot))
    assert not e.compiled
    e.step(0.01)


class _PlainSubclass(Solver):
    """A Solver subclass that does not change the solve."""


class _Height(Task):
    """A third party's task in numpy: the z of a body's origin (one row), ``value`` and
    ``jacobian`` of its own."""

    dim = 1

    def __init__(self, robot, body: str = "r_hand", **kwargs):
        self.body = body
        super().__init__(robot, **kwargs)

    def value(self, kin):
        return kin.position(self.body)[2:]

    def jacobian(self, kin):
        return kin.translational_jacobian(self.body)[2:]


class _Spread(Task):
    """Six rows in numpy, with an error of its own (a damped difference): both hands'
    positions relative to the head."""

    dim = 6

    def value(self, kin):
        head = kin.position("head")
        return np.concatenate([kin.position("r_hand") - head, kin.position("l_hand") - head])

    def jacobian(self, kin):
        h = kin.translational_jacobian("head")
        return np.concatenate([kin.translational_jacobian("r_hand") - h, kin.translational_jacobian("l_hand") - h])

    def error(self, target, value):
        return 0.8 * (np.asarray(target) - np.asarray(value))


class _OwnError(Task):
    """A task on the algebra (the built-in position) whose error is not the standard one."""

    def __init__(self, robot):
        self.inner = registry.load_task("position")(robot, effector="l_hand_tip", components="xz")
        self.dim = 2
        super().__init__(robot)
        self.algebra = self.inner.algebra

    def value(self, kin):
        return self.inner.value(kin)

    def jacobian(self, kin):
        return self.inner.jacobian(kin)

    def error(self, target, value):
        return np.tanh(np.asarray(target) - np.asarray(value))


def _mixed(reference: bool, priority: int, ticks: int = 40, follow: list | None = None) -> tuple[Controller, list]:
    """Plan tasks mixed with tasks evaluated in Python (a numpy task of one and of six rows,
    one with its own error on the algebra, the joint and momentum tasks, a distance
    recorded only), with an interval on one, gains, a ramp, priorities, a criterion with
    hard minimum distances. (No acceleration bound: with it, the solver's rounding in the
    compiled call and in Python, 1e-14 apart, grows past 1e-12 in this scene within 40
    ticks; the test above has one.) With ``follow`` (another run's records), each tick starts
    from the state that run had before it, so that the two are compared tick by tick."""
    robot = actionframes.load_robot("humanoid")
    robot.add_object("ball", [Collision(Sphere(0.05))], position=(0.35, -0.25, 0.75))
    sv = (ReferenceSolver if reference else Solver)(robot, damping=0.02)
    c = Controller(robot, solver=sv)
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("height", _Height(robot), target=([0.85, 0.95],), priority=priority)
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    c.add_task("spread", _Spread(robot), gain=0.5, priority=priority, activation=0.0)
    c.add_task("own", _OwnError(robot), priority=priority)
    hand = load("position")(robot, effector="r_hand_tip")
    c.add_task(
        "hand", hand, target=hand.value(c.kinematics) + (0.1, -0.05, 0.1), trajectory="min_jerk", priority=priority
    )
    c.add_task(
        "elbow", load("joint")(robot, joints=["l_elbow"]), target=(0.6,), trajectory="attractor", priority=priority
    )
    c.add_task("momentum", load("linear_momentum")(robot, components="xy"), target=(0.0, 0.0), activation=0.0)
    c.add_task("spin", load("angular_momentum")(robot), activation=0.0)
    c.add_task("clearance", load("distance")(robot, effector="r_hand", reference="ball"), activation=0.0)
    c.add_criterion(registry.load_criterion("joint_limits")(robot), alpha=0.5)
    c.add_criterion(registry.load_criterion("collision")(robot, groups=GROUPS, d_min=0.01), alpha=1.0)
    assert c.compiled is not reference
    records = []
    for k in range(ticks):
        if k == 10:
            c.set_activation("spread", 1.0, duration=0.1)
        if follow is not None and k > 0:
            c.set_q(follow[k - 1].q)
            c._qd = follow[k - 1].qd.copy()  # (the momenta read q̇; set_q would zero it)
        records.append(c.step(0.01))
    return c, records


@pytest.mark.parametrize("priority", [0, 1], ids=["one level", "two levels"])
def test_tasks_evaluated_in_python_enter_the_compiled_tick_as_the_reference_tick_has_them(priority):
    # with two levels, tick by tick from the same states: over a run, a saturation of the
    # lower level hinges on the last bits of the solve (compiled into the call, or called
    # from Python, and whether a kernel was compiled in this process or loaded from the
    # cache), and the two runs part after a few ticks
    ticks = 40 if priority == 0 else 14
    cc, fast = _mixed(False, priority, ticks)
    _, slow = _mixed(True, priority, ticks, follow=fast if priority else None)
    python = cc.evaluated_in_python()
    # the built-ins joint, momenta and distance are compiled
    assert set(python["tasks"]) == {"height", "spread", "own"}
    assert "no 'algebra'" in python["tasks"]["height"] and "error is its own" in python["tasks"]["own"]
    for a, b in zip(fast, slow):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.qd, b.qd, rtol=0, atol=1e-10)
        for name in a.errors:
            # a momentum is J q̇ [kg m/s], q̇ = Δq/Δt: its rounding is q̇'s times the mass
            tol = 1e-9 if cc.tasks[name].velocity_level else 1e-12
            np.testing.assert_allclose(a.errors[name], b.errors[name], rtol=0, atol=tol, err_msg=name)
            np.testing.assert_allclose(a.values[name], b.values[name], rtol=0, atol=tol, err_msg=name)
            assert a.activations[name] == b.activations[name]
        sa, sb = a.solver, b.solver
        for field in ("dq", "requested", "achieved", "activation", "task_motion", "nullspace_motion"):
            np.testing.assert_allclose(getattr(sa, field), getattr(sb, field), rtol=0, atol=1e-12, err_msg=field)
        assert (sa.locked, sa.iterations, sa.capped) == (sb.locked, sb.iterations, sb.capped)
    assert fast[5].solver.requested.size == 12 + 1 + 2 + 3 + 1  # the spread and the velocity-level tasks are off
    assert fast[-1].solver.requested.size == 12 + 1 + 6 + 2 + 3 + 1  # ... the spread blended in
    assert fast[-1].solver.activation[14] < 1.0 or priority == 0  # (still blending in)
    assert abs(fast[-1].values["elbow"][0] - 0.6) < abs(fast[0].values["elbow"][0] - 0.6)  # it moved


def _clearance(reference: bool, ticks: int = 40) -> tuple[Controller, list]:
    """The right hand kept at a clearance from a ball (an active distance task, the tick
    without collision potentials) while it is driven toward it with a lower weight, and an
    object's distance to the other hand recorded. (One priority level: with two, a lower
    level's saturation hinges on the last bits of the solve, see above.)"""
    robot = actionframes.load_robot("humanoid")
    tip = robot.kinematics(robot.q_home).position("r_hand_tip")
    robot.add_object("ball", [Collision(Sphere(0.05))], position=tip + (0.2, 0.0, 0.0))
    robot.add_object("cup", [Collision(Sphere(0.03))], position=(0.3, 0.3, 0.9))
    c = Controller(robot, solver=(ReferenceSolver if reference else Solver)(robot, damping=0.02))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    hand = load("position")(robot, effector="r_hand_tip", weight=0.1)
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.3, 0.0, 0.0), trajectory="attractor")
    c.add_task(
        "clearance",
        load("distance")(robot, effector="r_hand", reference="ball"),
        target=(0.08,),
        trajectory="attractor",
    )
    c.add_task("cup", load("distance")(robot, effector="cup", reference="l_hand"), activation=0.0)
    assert c.compiled is not reference
    return c, [c.step(0.01) for _ in range(ticks)]


def test_distance_tasks_are_computed_in_the_compiled_tick_as_the_reference_tick_has_them():
    cc, fast = _clearance(False)
    _, slow = _clearance(True)
    assert not cc.evaluated_in_python()["tasks"]
    for a, b in zip(fast, slow):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        for name in ("clearance", "cup", "hand"):
            np.testing.assert_allclose(a.values[name], b.values[name], rtol=0, atol=1e-12, err_msg=name)
            np.testing.assert_allclose(a.errors[name], b.errors[name], rtol=0, atol=1e-12, err_msg=name)
        for field in ("dq", "requested", "achieved"):
            np.testing.assert_allclose(getattr(a.solver, field), getattr(b.solver, field), rtol=0, atol=1e-12)
    d = [r.values["clearance"][0] for r in fast]
    assert d[0] > 0.1 and abs(d[-1] - 0.08) < abs(d[0] - 0.08)  # the hand approached the clearance


def test_a_momentum_in_another_frame_and_a_joint_task_on_a_floating_bodys_angle_are_evaluated_in_python():
    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    load = registry.load_task
    c.add_task("spin", load("angular_momentum")(robot, expressed_in="upper_body"))
    c.add_task("yaw", load("joint")(robot, joints=["base_rz", "r_elbow"]))
    c.add_task("elbow", load("joint")(robot, joints=["r_elbow"]))
    assert set(c.evaluated_in_python()["tasks"]) == {"spin", "yaw"}
    assert "'spin'" in c.explain() and "'elbow'" not in c.explain()
    c.step(0.01)


def test_a_wrong_compiled_form_is_named():
    from actionframes.descriptors.task_form import TaskForm

    robot = actionframes.load_robot("humanoid")

    class Wrong(_Height):
        def compiled_form(self):
            return TaskForm("joint", dofs=np.array([0, 1]))  # two rows; the task has one

    c = Controller(robot)
    c.add_task("wrong", Wrong(robot))
    with pytest.raises(ConfigurationError, match=r"task 'wrong' \(Wrong\): compiled_form has 2 row"):
        c.step(0.01)


def test_a_python_task_of_the_wrong_shape_is_named():
    robot = actionframes.load_robot("humanoid")

    class Flat(_Height):
        def jacobian(self, kin):
            return np.zeros(robot.dof)  # (dof,), not (1, dof)

    c = Controller(robot)
    c.add_task("flat", Flat(robot))
    with pytest.raises(ConfigurationError, match=r"task 'flat' \(Flat\): its jacobian has shape"):
        c.step(0.01)


class _Quadratic(Criterion):
    """½ k (q_j − c)² on one joint, declared as such; ``wrong`` gives a form of twice the stiffness."""

    def __init__(self, robot, joint: str, centre: float, k: float, wrong: bool = False):
        super().__init__(robot)
        self.j = robot.joint_index(joint)
        self.c, self.k = centre, k
        self.wrong = wrong

    def evaluate(self, kin):
        d = kin.q[self.j] - self.c
        g = np.zeros(kin.q.shape[0])
        g[self.j] = self.k * d
        return CriterionValue(0.5 * self.k * d * d, g)

    def joint_quadratic(self):
        k = 2 * self.k if self.wrong else self.k
        return JointQuadratic(np.array([self.j]), np.array([self.c]), np.array([k]))


def test_a_third_party_quadratic_is_compiled_and_checked():
    robot = actionframes.load_robot("humanoid")
    check_criterion_gradient(_Quadratic(robot, "r_elbow", 0.3, 2.0))
    with pytest.raises(ConformanceError, match="joint_quadratic disagrees with evaluate"):
        check_criterion_gradient(_Quadratic(robot, "r_elbow", 0.3, 2.0, wrong=True))
    for name in ("joint_limits", "rest_posture"):  # the built-ins give theirs, and pass
        criterion = registry.load_criterion(name)(robot)
        assert isinstance(criterion.joint_quadratic(), JointQuadratic)
        check_criterion_gradient(criterion)
    # the compiled tick uses the form: the elbow is pulled to its centre as evaluate would pull it
    j = robot.joint_index("r_elbow")
    centre = 0.5 * (robot.q_min[j] + robot.q_max[j])
    c = Controller(robot)
    c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
    c.add_criterion(_Quadratic(robot, "r_elbow", centre, 50.0), alpha=1.0, name="elbow")
    assert c.compiled
    q0 = c.q[j]
    for _ in range(200):
        r = c.step(0.01)
    assert abs(c.q[j] - centre) < 0.05 * abs(q0 - centre)
    assert r.costs["elbow"] == pytest.approx(r.criteria["elbow"].cost)


def test_the_quadratic_of_floating_angles_is_left_to_evaluate():
    """On a floating body's angles the gradient is turned into body rates: no form."""
    robot = actionframes.load_robot("humanoid")
    rest = registry.load_criterion("rest_posture")(robot, joints=["base_rx", "r_elbow"])
    assert rest.joint_quadratic() is None


def test_a_non_finite_criterion_is_named_on_the_compiled_path():
    robot = actionframes.load_robot("humanoid")

    class Bad(Criterion):
        def evaluate(self, kin):
            return CriterionValue(0.0, np.full(kin.q.shape[0], np.nan))

    c = Controller(robot)
    c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
    c.add_criterion(Bad(robot), name="bad")
    assert c.compiled
    q = c.q
    with pytest.raises(ConfigurationError, match=r"criterion 'bad' \(gradient not finite\)"):
        c.step(0.01)
    np.testing.assert_array_equal(c.q, q)  # nothing was stepped


def _push(compiled: bool) -> list:
    """The right hand driven into a sphere it must keep 3 cm from (``d_min``), the feet a
    level above: most ticks leave the bound alone, the ones that press on it solve again."""
    robot = actionframes.load_robot("humanoid")
    tip = robot.kinematics(robot.q_home).position("r_hand_tip")
    robot.add_object("ball", [Collision(Sphere(0.04))], position=tip + (0.15, 0.0, 0.0))
    make = Solver if compiled else ReferenceSolver
    c = Controller(robot, solver=make(robot))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    hand = load("position")(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.3, 0.0, 0.0), trajectory="attractor", priority=1)
    criterion = registry.load_criterion("collision")(robot, pairs=[["r_hand", "ball"]], d_min=0.03)
    c.add_criterion(criterion, alpha=0.05, name="collision")
    c.add_criterion(registry.load_criterion("joint_limits")(robot))
    assert c.compiled is compiled
    return [(c.step(0.01), float(criterion.distances(c.kinematics)[0])) for _ in range(150)]


def test_the_compiled_tick_keeps_hard_minimum_distances_as_the_tick_task_by_task():
    fast, slow = _push(True), _push(False)
    bounded = 0
    for (a, da), (b, db) in zip(fast, slow):
        # the bounded ticks agree; of the first solve of a tick, whose saturations of the
        # lower level can change with the rounding of the compiled call, only the count differs
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-10)
        assert da == pytest.approx(db, abs=1e-10)
        bounded += da < 0.03 + 1e-3
    assert bounded > 10  # the hand was held at the bound (within 1 mm)
    assert min(d for _, d in fast) > 0.03 - 1e-4  # and kept


def test_targets_and_alpha_changed_every_tick_take_effect():
    """A new goal each tick keeps the compiled tick as it is (only a change of a target's
    intervals makes it again); an interval set, then taken back, and α set to 0 all act."""
    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    hand = registry.load_task("position")(robot, effector="r_hand_tip")
    c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
    c.add_task("hand", hand)
    c.add_criterion(registry.load_criterion("rest_posture")(robot), name="rest")
    x0 = hand.value(c.kinematics)
    for k in range(5):  # streamed goals
        c.set_target("hand", x0 + (0.01 * k, 0.0, 0.0))
        r = c.step(0.01)
        np.testing.assert_allclose(r.errors["hand"], r.targets["hand"] - r.values["hand"], atol=1e-15)
    x = r.values["hand"]
    c.set_target("hand", [[x[0] - 0.05, x[0] + 0.05], x[1], x[2]])  # inside the interval in x
    r = c.step(0.01)
    assert r.errors["hand"][0] == 0.0 and c.interval("hand") is not None
    c.set_target("hand", x + (0.1, 0.0, 0.0))  # plain again
    r = c.step(0.01)
    assert r.errors["hand"][0] > 0.05 and c.interval("hand") is None
    c.set_alpha("rest", 0.0)
    r = c.step(0.01)
    np.testing.assert_array_equal(r.solver.nullspace_motion[robot.joint_index("l_elbow")], 0.0)
    assert c.compiled


@pytest.mark.parametrize(
    "joints, centre, stiffness, match",
    [
        ([0.5], [0.0], [1.0], "dof indices"),
        ([1, 2], [0.0], [1.0, 1.0], "one length"),
        ([3, 3], [0.0, 0.0], [1.0, 1.0], "distinct"),
        ([-1], [0.0], [1.0], "distinct dof indices >= 0"),
        ([1], [np.nan], [1.0], "finite"),
        ([1], [0.0], [-2.0], ">= 0"),
        (["a"], [0.0], [1.0], "dof indices"),
    ],
)
def test_a_bad_joint_quadratic_is_refused(joints, centre, stiffness, match):
    with pytest.raises(ParameterError, match=match):
        JointQuadratic(joints, centre, stiffness)


def test_a_joint_quadratic_beyond_the_robot_is_named():
    robot = actionframes.load_robot("humanoid")

    class Far(_Quadratic):
        def joint_quadratic(self):
            return JointQuadratic([robot.dof + 3], [0.0], [1.0])

    class Odd(_Quadratic):
        def joint_quadratic(self):
            return (self.j, self.c, self.k)

    for cls, match in (
        (Far, r"criterion 'far' \(Far\): joint_quadratic names dof"),
        (Odd, r"criterion 'odd' \(Odd\): joint_quadratic returned tuple"),
    ):
        c = Controller(robot)
        c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
        c.add_criterion(cls(robot, "r_elbow", 0.0, 1.0), name=cls.__name__.lower())
        with pytest.raises(ConfigurationError, match=match):
            c.step(0.01)


def test_the_kinematics_after_a_tick_with_python_tasks_is_the_calls_own_forward_pass_and_exact():
    """The call computes the forward pass at the q after the tick for the next tick's
    Python tasks; it is the one a Kinematics of that q computes."""
    from actionframes.model.kinematics import Kinematics

    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
    c.add_task("height", _Height(robot), target=(0.8,))
    for _ in range(3):
        c.step(0.01)
        kin, fresh = c.kinematics, Kinematics(robot, c.q, c.qd, base_velocity="body")
        assert kin.q is c._q  # made from the call's outputs, not computed again
        for body in robot.body_names:
            np.testing.assert_array_equal(kin.rotation(body), fresh.rotation(body))
            np.testing.assert_array_equal(kin.position(body), fresh.position(body))
        np.testing.assert_array_equal(kin.joint_axes, fresh.joint_axes)
        np.testing.assert_array_equal(kin.joint_anchors, fresh.joint_anchors)
        assert not kin.joint_axes.flags.writeable
    c.set_q(robot.q_home)  # a new q: a Kinematics of its own
    assert c.kinematics.q is not c._q
    np.testing.assert_array_equal(c.kinematics.q, robot.q_home)


def test_a_tick_after_set_q_makes_its_own_forward_pass():
    """The call keeps the forward pass it ended with (made for the next tick's Python tasks)
    and does not make it again when the next q is that q; a q set in between gets its own:
    every tick equals the tick task by task, the compiled hand task's value too."""
    robot = actionframes.load_robot("humanoid")

    def controller():
        c = Controller(robot)
        c.add_task("l_foot", registry.load_task("pose")(robot, effector="l_sole"))
        c.add_task("hand", registry.load_task("position")(robot, effector="r_hand_tip"), activation=0.0)
        c.add_task("height", _Height(robot), target=(0.8,))
        return c

    fast, slow = controller(), controller()
    j = robot.joint_index("r_elbow")
    for k in range(12):
        if k % 3 == 2:
            q = fast.q.copy()
            q[j] += 0.05
            fast.set_q(q)
            slow.set_q(q)
        a, b = fast.step(0.01), slow.step_task_by_task(0.01)
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        for name in ("hand", "height"):
            np.testing.assert_allclose(a.values[name], b.values[name], rtol=0, atol=1e-12, err_msg=name)
    assert fast.compiled and set(fast.evaluated_in_python()["tasks"]) == {"height"}


def _literal_part_indices(source: str) -> list[str]:
    """The reads of packed parts by a literal index in ``source``: ``int_part(ints, 3)``, a
    part taken by a loop over positions (``[int_part(ints, k) for k in range(11)]``), ``io[5]``."""
    import ast

    found = []
    for node in ast.walk(ast.parse(source)):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("int_part", "float_part", "_work_part", "part")
        ):
            if isinstance(node.args[-1], ast.Constant):
                found.append(f"{node.lineno}: {ast.unparse(node)}")
        if (
            isinstance(node, (ast.ListComp, ast.GeneratorExp))
            and isinstance(node.elt, ast.Call)
            and isinstance(node.elt.func, ast.Name)
            and node.elt.func.id in ("int_part", "float_part")
            and any(isinstance(g.iter, ast.Call) and ast.unparse(g.iter.func) == "range" for g in node.generators)
        ):
            found.append(f"{node.lineno}: {ast.unparse(node)}")
        if (
            isinstance(node, ast.Subscript)
            and isinstance(node.value, ast.Name)
            and node.value.id in ("given", "p", "io", "fo")
            and isinstance(node.slice, ast.Constant)
        ):
            found.append(f"{node.lineno}: {ast.unparse(node)}")
    return found


def test_the_tick_reads_its_packed_layouts_by_name():
    """No literal part index in actionframes.control._tick and the collision potential: the parts of
    the packed inputs, the workspace, ``given``'s head, the parameters and a potential's
    geometry are read through their layouts (``INTS.row``, ``WORK.J``, ``GIVEN.slots``,
    ``PARAM.dt``, ``GEOMETRY_INTS.pairs``), written once each."""
    from pathlib import Path

    from actionframes.collision import potential as collision_potential
    from actionframes.control import _tick as tick

    for module in (tick, collision_potential):
        found = _literal_part_indices(Path(module.__file__).read_text(encoding="utf-8"))
        assert not found, f"literal part indices in {module.__name__}:\n" + "\n".join(found)
    assert _literal_part_indices(
        "a = int_part(ints, 3)\nb = [float_part(i, f, k) for k in range(6)]\nc = io[5]\nd = int_part(ints, INTS.row)\n"
    ) == ["1: int_part(ints, 3)", "2: [float_part(i, f, k) for k in range(6)]", "3: io[5]"]
    assert collision_potential.GEOMETRY_INTS.pairs == len(collision_potential.GEOMETRY_INT_PARTS) - 1
    assert tick.INTS.row == tick.INT_PARTS.index("row") and len(tick.INTS) == len(tick.INT_PARTS)
    assert tick.PARAM.next_kinematics == len(tick.PARAMETERS) - 1
