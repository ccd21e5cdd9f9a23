"""The whole-body controller on the humanoid: reaching with both feet held, the COM over the
support and the arm kept off the body; one Kinematics per tick; smooth activation;
targets, trajectories and free objects."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import actionframes
from actionframes.control.controller import Controller, Recording, StepResult
from actionframes.control.solver import Solver
from actionframes.control.trajectory import JerkLimited, LinearAttractor, MinimumJerk, Schedule
from actionframes.descriptors.criterion import Criterion, CriterionValue
from actionframes.descriptors.task import Task
from actionframes.errors import ConfigurationError, ParameterError, UnknownNameError
from actionframes.model.geometry import Collision, Sphere
from actionframes.model.kinematics import Kinematics
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.linear_momentum import LinearMomentumTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01
ARM = ["r_upper_arm", "r_forearm", "r_hand"]
BODY = ["upper_body", "l_thigh", "r_thigh"]
#: 0.3 m across the front of the body, up and to the left: the straight way runs the
#: forearm into the torso
REACH = 0.3 * np.array([0.051, 0.254, 0.152]) / np.linalg.norm([0.051, 0.254, 0.152])


@pytest.fixture(scope="module")
def robot():
    return actionframes.load_robot("humanoid")


def standing(robot, **kwargs):
    c = Controller(robot, **kwargs)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("com", ComTask(robot, components="xy", reference="support"))
    return c


def reaching(robot, collision_alpha):
    c = standing(robot)
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + REACH, trajectory=LinearAttractor(tau=0.3))
    c.add_criterion(JointLimits(robot), alpha=1.0)
    c.add_criterion(CollisionAvoidance(robot, groups=[ARM, BODY]), alpha=collision_alpha, name="collision")
    return c


def test_humanoid_reaches_while_the_arm_stays_off_the_body(robot):
    c = reaching(robot, collision_alpha=3.0)
    assert np.linalg.norm(c.goals["hand"] - c.targets["hand"]) == pytest.approx(0.3)
    rec = c.run(4.0, DT)
    dmin = np.array([r.criteria["collision"].min_distance for r in rec.results])
    assert dmin.min() > 0.0, f"penetration {dmin.min():.4f} m at t = {rec.t[np.argmin(dmin)]:.2f} s"
    last = rec.results[-1]
    assert last.goal_error("hand") < 1e-3
    for r in rec.results:  # both feet held and the COM over the support, all the way
        assert r.goal_error("l_foot") < 5e-4 and r.goal_error("r_foot") < 5e-4  # [m, rad]
        assert r.goal_error("com") < 1e-3
    assert np.all(np.isfinite(rec.q)) and np.all(rec.q >= robot.q_min) and np.all(rec.q <= robot.q_max)
    assert isinstance(rec, Recording) and rec.goal_errors["hand"].shape == (400, 3)
    # the same reach without the criterion runs the arm into the body: the test can fail
    blind = reaching(robot, collision_alpha=0.0).run(4.0, DT)
    assert min(r.criteria["collision"].min_distance for r in blind.results) < 0.0


class ZeroCriterion(Criterion):
    """A criterion without a form: the compiled tick makes a Kinematics in Python for it."""

    def evaluate(self, kin):
        return CriterionValue(0.0, np.zeros(kin.q.shape[0]))


@pytest.mark.parametrize("python_criterion", [False, True], ids=["all in the call", "a Python criterion"])
def test_one_kinematics_per_tick(robot, monkeypatch, python_criterion):
    c = reaching(robot, collision_alpha=1.0)  # the collision potential is computed in the compiled call
    if python_criterion:
        c.add_criterion(ZeroCriterion(robot))
    c.step(DT)
    calls = []
    original = Kinematics._compute  # a forward pass in Python
    of_pass = Kinematics.of_forward_pass.__func__  # a Kinematics of the compiled call's pass
    per_tick = 1 if python_criterion else 0

    def counting(self, *args, **kwargs):
        calls.append(1)
        return original(self, *args, **kwargs)

    def counting_of_pass(cls, *args, **kwargs):
        calls.append(1)
        return of_pass(cls, *args, **kwargs)

    monkeypatch.setattr(Kinematics, "_compute", counting)
    monkeypatch.setattr(Kinematics, "of_forward_pass", classmethod(counting_of_pass))
    for _ in range(5):
        c.step(DT)
    assert c.compiled and len(calls) == 5 * per_tick
    kin = c.kinematics
    assert c.kinematics is kin and len(calls) == 5 * per_tick + 1  # cached until q changes
    c.step(DT)
    assert len(calls) == 5 * per_tick + 1  # the step reuses it


class _Keeping(Task):
    """A Python task that keeps, each tick, the Kinematics it was given and a view it read."""

    dim = 1

    def __init__(self, robot, **kwargs):
        self.kept: list = []
        super().__init__(robot, **kwargs)

    def value(self, kin):
        self.kept.append((kin, kin.position("r_hand"), kin.q.copy()))
        return kin.position("r_hand")[2:]

    def jacobian(self, kin):
        return kin.translational_jacobian("r_hand")[2:]


def test_a_kinematics_a_python_task_was_given_is_never_changed_by_later_ticks(robot):
    """What a task keeps of a tick (the Kinematics, a pose it read) stays that tick's: the
    arrays are not memory the next call fills again, and each tick has its own object (a
    cache keyed on the Kinematics, as the collision criterion's, stays right)."""
    c = reaching(robot, collision_alpha=1.0)
    keeping = _Keeping(robot)
    c.add_task("kept", keeping, gain=0.5)
    c.step(DT)
    keeping.kept.clear()  # (what adding the task and the first tick asked, at q0)
    for _ in range(6):
        c.step(DT)
    assert len({id(k) for k, _, _ in keeping.kept}) == len(keeping.kept) == 6
    for kin, hand, q in keeping.kept:
        fresh = robot.kinematics(q)
        np.testing.assert_array_equal(kin.q, q)
        np.testing.assert_array_equal(hand, fresh.position("r_hand"))
        np.testing.assert_array_equal(kin.node_positions, fresh.node_positions)
    assert not np.array_equal(keeping.kept[0][1], keeping.kept[-1][1])  # (the hand moved)


def test_activation_ramp_is_smooth(robot):
    def qd_series(duration):
        c = standing(robot)
        hand = PositionTask(robot, effector="r_hand_tip")
        c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.15, 0.0, 0.1), activation=0.0, gain=0.05)
        c.add_criterion(JointLimits(robot), alpha=2.0)
        for _ in range(10):
            c.step(DT)
        c.set_activation("hand", 1.0, duration=duration)
        out = [c.step(DT).qd for _ in range(80)]
        assert c.activation("hand") == 1.0
        return np.array(out)

    smooth = np.linalg.norm(np.diff(qd_series(0.5), axis=0), axis=1).max()
    abrupt = np.linalg.norm(np.diff(qd_series(0.0), axis=0), axis=1).max()
    assert smooth < 0.2 * abrupt


def test_a_task_blended_in_starts_its_trajectory_where_it_is(robot):
    c = standing(robot)
    hand = PositionTask(robot, effector="r_hand_tip")
    x0 = hand.value(c.kinematics).copy()
    c.add_task("hand", hand, target=x0 + (0.1, 0.0, 0.0), trajectory="min_jerk", activation=0.0)
    c.add_task(
        "other_hand",
        PositionTask(robot, effector="l_hand_tip"),
        target=x0 * (1, -1, 1) + (0.1, 0, 0.1),
        trajectory=LinearAttractor(tau=0.1),
    )
    for _ in range(50):  # the other hand's reach moves the body: this hand drifts while off
        c.step(DT)
    x1 = hand.value(c.kinematics).copy()
    assert np.linalg.norm(x1 - x0) > 5e-3
    c.set_activation("hand", 1.0, duration=0.2)
    r = c.step(DT)
    np.testing.assert_allclose(r.targets["hand"], x1, atol=1e-4)  # not the stale x0
    np.testing.assert_allclose(c.goals["hand"], x0 + (0.1, 0.0, 0.0))


#: The largest joint acceleration a smooth whole-body motion of the humanoid may show
#: [rad/s²]. The actuators set the scale: the two hips' 150 N·m on the trunk's ≈ 4.1 kg·m²
#: about the hip axis give at most ≈ 73 rad/s² (less what holding the trunk against
#: gravity takes), the head's 10 N·m on its 0.042 kg·m² ≈ 240 rad/s²; and the balance:
#: L̇ = 4.1 kg·m² · 30 rad/s² ≈ 120 N·m would move the centre of pressure by ≈ 0.26 m,
#: more than the sole's length, were nothing else compensating. The same motion away from
#: the limits peaks at ≈ 8 rad/s²; stopping a joint at its limit within a tick made
#: 1000–2500 rad/s².
MAX_JOINT_ACCELERATION = 30.0


def test_a_joint_reaching_its_limit_does_not_jerk_the_body(robot):
    """The demo's motion at 1 kHz with the ball placed low: looking at it drives head_tilt
    into its upper limit after ≈ 0.6 s and the trunk has to bend over to take over the
    gaze. The joints approach their limits smoothly (no step in q̇), the limits are never
    exceeded, and the tasks are still achieved."""
    r = actionframes.load_robot("humanoid")
    r.add_object("ball", [Collision(Sphere(0.04))], position=(0.36, -0.18, 0.9), free=True)
    c = standing(r)
    c.add_task(
        "gaze",
        PositionTask(r, effector="ball", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory=MinimumJerk(1.0),
    )
    c.add_task("hand", PositionTask(r, effector="r_hand_tip"), trajectory=MinimumJerk(1.2))
    dt = 1e-3
    qs, qds = [], []
    for k in range(1500):
        if k == 300:
            c.set_target("hand", (0.26, -0.24, 0.94))
        res = c.step(dt)
        qs.append(res.q)
        qds.append(res.qd)
    q, qd = np.array(qs), np.array(qds)
    real = [j.index for j in r.joints if j.controlled and not j.virtual]
    accel = np.abs(np.diff(qd[:, real], axis=0)) / dt
    worst = np.unravel_index(accel.argmax(), accel.shape)
    tilt = r.joint_index("head_tilt")
    assert r.q_max[tilt] - q[:, tilt].max() < 0.03  # it got (next to) there
    assert np.all(q >= r.q_min) and np.all(q <= r.q_max)
    assert accel.max() < MAX_JOINT_ACCELERATION, (
        f"{r.joint_names[real[worst[1]]]}: {accel.max():.0f} rad/s² at t = {(worst[0] + 1) * dt:.3f} s"
    )
    assert np.linalg.norm(res.values["gaze"]) < 1e-3 and res.goal_error("hand") < 1e-3
    for name in ("l_foot", "r_foot", "com"):
        assert res.goal_error(name) < 1e-4


def test_activation_zero_removes_the_task(robot):
    c = standing(robot)
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.1, 0.0, 0.0), activation=0.0)
    r = c.step(DT)
    assert r.activations["hand"] == 0.0 and r.solver.requested.shape == (14,)
    assert np.linalg.norm(r.errors["hand"]) == pytest.approx(0.1)
    with pytest.raises(ParameterError, match="activation"):
        c.set_activation("hand", 1.5)


def test_targets_durations_and_trajectory_kinds(robot):
    c = standing(robot)
    hand = PositionTask(robot, effector="r_hand_tip")
    x0 = hand.value(c.kinematics).copy()
    c.add_task("hand", hand)
    np.testing.assert_allclose(c.goals["hand"], x0)  # no target: hold the current value
    c.set_target("hand", x0 + (0.1, 0.0, 0.05), duration=1.0, trajectory="min_jerk")
    halfway = None
    for k in range(120):
        r = c.step(DT)
        if k == 49:
            halfway = r.targets["hand"]
    np.testing.assert_allclose(halfway, x0 + 0.5 * np.array([0.1, 0.0, 0.05]), atol=2e-3)
    assert r.goal_error("hand") < 1e-3
    c.set_target("hand", x0, trajectory=JerkLimited(max_velocity=0.2, max_acceleration=1.0, max_jerk=5.0))
    speeds = [np.linalg.norm(c.step(DT).targets["hand"] - c.targets["hand"]) for _ in range(5)]
    assert np.all(np.isfinite(speeds))
    rec = c.run(2.0, DT)
    assert rec.results[-1].goal_error("hand") < 1e-3
    assert np.abs(np.diff(rec.goal_errors["hand"], axis=0)).max() / DT < 0.2 * np.sqrt(3) + 1e-6


def test_schedule_of_targets(robot):
    c = standing(robot)
    hand = PositionTask(robot, effector="r_hand_tip")
    x0 = hand.value(c.kinematics).copy()
    a, b = x0 + (0.08, 0.0, 0.0), x0 + (0.08, 0.0, 0.1)
    c.add_task("hand", hand, trajectory=Schedule([(0.5, a), (1.0, b)]))
    np.testing.assert_allclose(c.goals["hand"], b)
    results = [c.step(DT) for _ in range(150)]
    np.testing.assert_allclose(results[49].targets["hand"], a, atol=1e-9)  # t = 0.5 s
    np.testing.assert_allclose(results[99].targets["hand"], b, atol=1e-9)  # t = 1.0 s
    assert results[-1].goal_error("hand") < 1e-3
    # a schedule given later starts then; a plain goal replaces the rest of it
    c.set_target("hand", trajectory=Schedule([(x0, 0.4)], durations=True))
    c.run(0.6, DT)
    np.testing.assert_allclose(c.targets["hand"], x0, atol=1e-9)
    c.set_target("hand", a)
    assert c.run(1.5, DT).results[-1].goal_error("hand") < 1e-3
    with pytest.raises(ParameterError, match="own targets"):
        c.set_target("hand", a, trajectory=Schedule([(0.5, a)]))
    with pytest.raises(ParameterError, match="give a target"):
        c.set_target("hand")
    with pytest.raises(ParameterError, match="elements"):
        c.add_task("head", PositionTask(robot, effector="head", components="z"), trajectory=Schedule([(0.5, a)]))


def test_free_object_and_gaze(robot):
    r = actionframes.load_robot("humanoid")
    r.add_object("ball", [Collision(Sphere(0.04))], position=(1.0, 0.0, 1.0), free=True)
    c = Controller(r, solver=Solver(r))
    c.add_task(
        "gaze",
        PositionTask(r, effector="ball", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory=MinimumJerk(0.5),
    )
    c.run(1.5, DT)
    assert np.linalg.norm(c.step(DT).values["gaze"]) < 1e-3
    c.set_object_pose("ball", (1.0, 0.5, 1.2), (0.0, 0.0, 0.3))
    kin = c.kinematics
    np.testing.assert_allclose(kin.position("ball"), (1.0, 0.5, 1.2), atol=1e-12)
    ball = [r.joint_index(f"ball_{s}") for s in ("x", "y", "z", "rx", "ry", "rz")]
    before = c.q[ball]
    c.set_target("gaze", (0.0, 0.0))
    rec = c.run(2.0, DT)
    assert np.linalg.norm(rec.results[-1].values["gaze"]) < 1e-3  # the head followed the ball
    np.testing.assert_array_equal(c.q[ball], before)  # the controller never moves the object
    with pytest.raises(ParameterError, match="not a free object"):
        c.set_object_pose("head", (0, 0, 0))


def test_velocity_level_task(robot):
    c = standing(robot)
    c.add_task("momentum", LinearMomentumTask(robot, components="z"), target=(0.0,))
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.0, 0.0, 0.1), trajectory="attractor")
    rec = c.run(0.5, DT)
    assert np.all(np.isfinite(rec.qd))
    P = [
        LinearMomentumTask(robot, components="z").jacobian(robot.kinematics(q)) @ qd
        for q, qd in zip(rec.q[:-1], rec.qd[1:])
    ]
    assert np.abs(P).max() < 0.5  # [kg m/s]: the vertical momentum is held near zero


def test_step_result_and_run(robot):
    c = reaching(robot, collision_alpha=1.0)
    r = c.step(DT)
    assert isinstance(r, StepResult) and r.t == pytest.approx(DT)
    assert set(r.errors) == {"l_foot", "r_foot", "com", "hand"} and r.errors["hand"].shape == (3,)
    assert set(r.costs) == {"JointLimits", "collision"}
    assert r.solver.requested.shape == r.solver.achieved.shape == (17,)
    np.testing.assert_allclose(r.qd * DT, r.solver.dq, atol=1e-15)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.t = 0.0
    with pytest.raises(ValueError):
        r.q[0] = 1.0
    q = c.q
    with pytest.raises(ValueError):
        q[0] = 1.0
    with pytest.raises(TypeError):
        c.targets["hand"] = np.zeros(3)
    n = []
    rec = c.run(1.0, DT, callback=lambda res: n.append(res.t) or len(n) == 7)
    assert len(rec.results) == 7 and rec.q.shape == (7, robot.dof) and rec.costs["collision"].shape == (7,)


def test_validation(robot):
    c = standing(robot)
    with pytest.raises(ParameterError, match="exists already"):
        c.add_task("com", ComTask(robot))
    with pytest.raises(ParameterError, match="target of task 'hand'"):
        c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), target=(0.1, 0.2))
    with pytest.raises(UnknownNameError, match="hnd"):
        c.set_target("hnd", (0, 0, 0))
    with pytest.raises(ParameterError, match="gain"):
        c.add_task("hand", PositionTask(robot, effector="r_hand_tip"), gain=0.0)
    other = actionframes.load_robot("humanoid")
    with pytest.raises(ParameterError, match="another robot"):
        c.add_task("hand", PositionTask(other, effector="r_hand_tip"))
    with pytest.raises(ParameterError, match="another robot"):
        c.add_criterion(JointLimits(other))
    q = robot.q_home.copy()
    q[robot.joint_index("r_knee")] = -1.0
    with pytest.raises(ConfigurationError, match="r_knee"):
        Controller(robot, q0=q)
    with pytest.raises(ParameterError, match="dt"):
        c.step(0.0)
    with pytest.raises(UnknownNameError, match="trajectory kind"):
        c.set_target("com", (0.0, 0.0), trajectory="spline")
    c.remove_task("com")
    assert list(c.tasks) == ["l_foot", "r_foot"]
    assert "Controller" in repr(c)


@pytest.mark.parametrize(
    "call, param",
    [
        (lambda c: c.run(float("nan"), 0.01), "duration"),
        (lambda c: c.run(float("inf"), 0.01), "duration"),
        (lambda c: c.run(-1.0, 0.01), "duration"),
        (lambda c: c.run(1.0, 0), "dt"),
        (lambda c: c.run(1.0, float("nan")), "dt"),
        (lambda c: c.run("1", None), "dt"),
        (lambda c: c.run(1.0, 0.01, callback=3), "callback"),
        (lambda c: c.step("fast"), "dt"),
        (lambda c: c.step(float("inf")), "dt"),
        (lambda c: c.step(-0.01), "dt"),
        (lambda c: c.step(True), "dt"),
        (lambda c: c.step(None), "dt"),
    ],
)
def test_run_and_step_check_their_inputs(call, param):
    c = Controller(actionframes.load_robot("humanoid"))
    with pytest.raises(ParameterError, match=f"Controller.(run|step): {param}"):
        call(c)


@pytest.mark.parametrize("gradient, got", [(np.zeros(3), r"shape \(3,\)"), ("up", "a non-numeric value")])
def test_a_criterion_with_a_wrong_gradient_is_named(robot, gradient, got):
    from actionframes.descriptors.criterion import Criterion, CriterionValue

    class Broken(Criterion):
        def evaluate(self, kin):
            return CriterionValue(0.0, gradient)

    c = Controller(robot)
    c.add_criterion(Broken(robot), name="broken")
    with pytest.raises(ConfigurationError, match=rf"criterion 'broken' gave a gradient of {got}; it must have shape"):
        c.step(DT)


def test_a_non_finite_task_or_criterion_is_named_not_solved(robot):
    """NaN from a criterion made q NaN silently; inf in a Jacobian hung the solver."""
    from actionframes.descriptors.criterion import Criterion, CriterionValue
    from actionframes.descriptors.task import Task

    class NanGradient(Criterion):
        def evaluate(self, kin):
            g = np.zeros(kin.q.shape[0])
            g[10] = np.nan
            return CriterionValue(0.0, g)

    class InfJacobian(Task):
        dim = 1
        component_names = ("x",)

        def value(self, kin):
            return np.zeros(1)

        def jacobian(self, kin):
            J = np.zeros((1, kin.q.shape[0]))
            J[0, 8] = np.inf
            return J

    c = Controller(robot)
    c.add_criterion(NanGradient(robot), name="nan")
    with pytest.raises(ConfigurationError, match=r"not finite at t=0 s: criterion 'nan' \(gradient not finite\)"):
        c.step(DT)
    c = Controller(robot)
    c.add_task("hand", PositionTask(robot, effector="r_hand_tip"))
    c.add_task("bad", InfJacobian(robot), target=(0.1,))
    with pytest.raises(ConfigurationError, match=r"not finite at t=0 s: task 'bad' \(Jacobian not finite\)"):
        c.step(DT)
    assert np.array_equal(c.q, robot.q_home)  # nothing moved


def test_a_target_beyond_the_range_of_the_step_is_refused_naming_the_task(robot):
    """Finite but overflowing: the step's products would leave the range of floats."""
    c = Controller(robot)
    c.add_task("feet", PoseTask(robot, effector="l_sole"))
    c.add_task("far", PositionTask(robot, effector="r_hand_tip"), target=(1e200, 0.0, 0.0))
    with pytest.raises(ConfigurationError, match=r"task 'far' \(error beyond 1e150\)") as err:
        c.step(DT)
    assert "'feet'" not in str(err.value)
    assert np.array_equal(c.q, robot.q_home)


@pytest.mark.parametrize("dt", [0.0, -0.01, float("nan"), True])
def test_the_tick_task_by_task_refuses_a_bad_dt_by_name(robot, dt):
    c = Controller(robot)
    with pytest.raises(ParameterError, match="Controller.step_task_by_task.*dt"):
        c.step_task_by_task(dt)
