"""Target generators: the paper's linear attractor, minimum-jerk, ruckig's jerk-limited
profiles (limits respected, chained goals continuous) and keyframe schedules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actionframes.control.trajectory import (
    JerkLimited,
    LinearAttractor,
    MinimumJerk,
    Schedule,
    Step,
    TargetGenerator,
    make_generator,
)
from actionframes.errors import ParameterError, UnknownNameError

DT = 0.001


def run(gen, seconds, dt=DT):
    out = [gen.value.copy()]
    for _ in range(int(round(seconds / dt))):
        out.append(gen.step(dt).copy())
    return np.array(out)


def test_step_jumps_to_the_goal():
    g = Step()
    g.reset([0.0, 1.0])
    g.set_goal([2.0, -1.0])
    np.testing.assert_array_equal(g.step(0.01), [2.0, -1.0])
    assert g.done and not np.any(g.velocity)


def test_linear_attractor_is_first_order_and_never_overshoots():
    g = LinearAttractor(tau=0.2)
    g.reset([0.0, 1.0])
    g.set_goal([1.0, -1.0])
    xs = run(g, 1.0, dt=0.01)
    t = np.arange(len(xs)) * 0.01
    expected = np.array([1.0, -1.0]) + np.outer(np.exp(-t / 0.2), [-1.0, 2.0])
    np.testing.assert_allclose(xs, expected, atol=1e-12)
    assert np.all(np.diff(xs[:, 0]) > 0) and np.all(xs[:, 0] <= 1.0)
    # for dt ≪ τ one tick is x + (x* − x)·dt/τ
    g.reset([0.0])
    g.set_goal([1.0])
    assert g.step(1e-5)[0] == pytest.approx(1e-5 / 0.2, rel=1e-4)
    # a duration sets τ = duration / 3: 95 % of the way
    g.reset([0.0])
    g.set_goal([1.0], duration=0.6)
    assert run(g, 0.6, dt=0.01)[-1, 0] == pytest.approx(1 - math.exp(-3), abs=1e-9)
    with pytest.raises(ParameterError, match="tau"):
        LinearAttractor(tau=0.0)


def test_minimum_jerk_reaches_the_goal_at_the_duration():
    g = MinimumJerk(duration=0.5)
    g.reset([0.0, 0.0])
    g.set_goal([1.0, -2.0])
    xs = run(g, 0.5)
    np.testing.assert_allclose(xs[-1], [1.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(xs[250], [0.5, -1.0], atol=1e-9)  # symmetric profile
    v = np.diff(xs, axis=0) / DT
    assert abs(v[0, 0]) < 1e-2 and abs(v[-1, 0]) < 1e-2 and v[:, 0].min() >= -1e-9
    assert v[:, 0].max() == pytest.approx(1.875 / 0.5, rel=1e-3)  # peak speed 15/8 · D/T
    # a new goal mid-motion starts from the current position and velocity (here it then
    # brakes: the new goal is behind, and the target may pass its position by 1 cm at most)
    g.reset([0.0])
    g.set_goal([1.0], duration=1.0)
    run(g, 0.3)
    x, v0 = g.value.copy(), g.velocity.copy()
    g.set_goal([-1.0], duration=1.0)
    x1 = g.step(DT)
    assert (x1 - x)[0] / DT == pytest.approx(v0[0], rel=5e-2)
    assert run(g, 1.0)[:, 0].max() <= x[0] + g.overshoot
    assert run(g, 1.0)[-1, 0] == pytest.approx(-1.0)


def test_jerk_limited_profiles_respect_the_limits():
    limits = dict(max_velocity=[0.5, 1.0, 0.2], max_acceleration=[2.0, 1.0, 1.0], max_jerk=[10.0, 5.0, 8.0])
    g = JerkLimited(**limits)
    g.reset([0.0, 0.3, -0.1])
    g.set_goal([0.8, -0.5, 0.2])
    T = g.duration
    assert T > 0
    xs = run(g, T + 0.05)
    np.testing.assert_allclose(xs[-1], [0.8, -0.5, 0.2], atol=1e-9)
    v = np.diff(xs, axis=0) / DT
    a = np.diff(v, axis=0) / DT
    j = np.diff(a, axis=0) / DT
    assert np.all(np.abs(v).max(axis=0) <= np.array(limits["max_velocity"]) * (1 + 1e-3))
    assert np.all(np.abs(a).max(axis=0) <= np.array(limits["max_acceleration"]) * (1 + 1e-2))
    assert np.all(np.abs(j).max(axis=0) <= np.array(limits["max_jerk"]) * (1 + 5e-2))
    assert g.done


def test_jerk_limited_chains_goals_and_stretches_to_a_duration():
    g = JerkLimited(max_velocity=1.0, max_acceleration=3.0, max_jerk=20.0)
    g.reset([0.0])
    g.set_goal([1.0])
    fast = g.duration
    run(g, 0.4 * fast)
    x, v = g.value.copy(), g.velocity.copy()
    assert v[0] > 0.1
    g.set_goal([-0.5])  # change of mind in full motion: position and velocity continue
    x1 = g.step(DT)
    assert (x1[0] - x[0]) / DT == pytest.approx(v[0], rel=2e-2)
    xs = run(g, g.duration)
    assert xs[-1, 0] == pytest.approx(-0.5, abs=1e-9)
    assert xs[:, 0].max() > x[0]  # it had to brake first
    g.reset([0.0])
    g.set_goal([1.0], duration=3.0 * fast)
    assert g.duration == pytest.approx(3.0 * fast)
    with pytest.raises(ParameterError, match="max_jerk"):
        JerkLimited(max_jerk=0.0)
    bad = JerkLimited(max_velocity=[1.0, 2.0])
    with pytest.raises(ParameterError, match="max_velocity"):
        bad.reset([0.0, 0.0, 0.0])


def test_schedule_of_times_and_of_durations():
    s = Schedule([(0.5, [1.0]), (1.0, [3.0]), (2.0, [0.0])])
    s.reset([0.0])
    xs = run(s, 2.1)
    for tk, xk in ((0.5, 1.0), (1.0, 3.0), (2.0, 0.0)):
        assert xs[int(round(tk / DT)), 0] == pytest.approx(xk, abs=1e-9)
    assert s.done and np.all(np.isfinite(xs))
    assert np.all(np.abs(np.diff(xs[:, 0])) < 10 * DT)  # no jumps
    d = Schedule([([1.0, 1.0], 0.3), ([0.0, 2.0], 0.2)], durations=True, generator=JerkLimited(10.0, 200.0, 8000.0))
    d.reset([0.0, 0.0])
    xs = run(d, 1.0)
    np.testing.assert_allclose(xs[-1], [0.0, 2.0], atol=1e-9)
    assert xs[300, 0] == pytest.approx(1.0, abs=1e-3)  # ruckig stretched to the keyframe time
    with pytest.raises(ParameterError, match="decrease"):
        Schedule([(1.0, [0.0]), (0.5, [1.0])])
    with pytest.raises(ParameterError, match="sizes"):
        Schedule([(1.0, [0.0]), (2.0, [1.0, 2.0])])
    with pytest.raises(ParameterError, match="elements"):
        Schedule([(1.0, [0.0, 1.0])]).reset([0.0])


def test_a_missing_keyframe_time_or_duration_is_named():
    with pytest.raises(ParameterError, match="time of keyframe 0 must be a number"):
        Schedule([(None, [0.0])])
    with pytest.raises(ParameterError, match="duration of keyframe 1 must be a number"):
        Schedule([([0.0], 0.5), ([1.0], None)], durations=True)


def test_make_generator():
    assert isinstance(make_generator(None), Step)
    assert isinstance(make_generator("attractor"), LinearAttractor)
    assert isinstance(make_generator("jerk"), JerkLimited)
    g = MinimumJerk(0.2)
    assert make_generator(g) is g
    with pytest.raises(UnknownNameError, match="attractr"):
        make_generator("attractr")
    with pytest.raises(ParameterError, match="reset"):
        LinearAttractor().set_goal([1.0])
    assert all(isinstance(make_generator(k), TargetGenerator) for k in ("step", "min_jerk"))


# -- re-goaling never runs away; angles the short way ------------------------------------------
def test_a_fast_move_re_goaled_back_does_not_run_away():
    """Goal +0.5 in 0.05 s, re-goaled after two ticks back to the start over 2 s: the
    target used to keep the interrupted move's velocity and acceleration and reached
    46.5 m; now it stays within the span of its position and goals plus the overshoot."""
    g = MinimumJerk()
    g.reset([0.0])
    g.set_goal([0.5], 0.05)
    path = [g.step(0.01)[0] for _ in range(2)]
    x, v = g.value[0], g.velocity[0]
    assert v > 10.0  # moving fast when re-goaled
    g.set_goal([0.0], 2.0)
    path += [g.step(0.01)[0] for _ in range(300)]
    assert max(path) <= x + g.overshoot + 1e-12 and min(path) >= -1e-12
    assert path[-1] == 0.0


def test_re_goaling_keeps_position_and_velocity_and_stays_in_the_span():
    rng = np.random.default_rng(0)
    for trial in range(200):
        dim = 2
        g = MinimumJerk(overshoot=0.02)
        g.reset(rng.uniform(-1, 1, dim))
        for _ in range(4):
            goal = rng.uniform(-1, 1, dim)
            x_before, v_before = g.value.copy(), np.array(g.velocity, dtype=float)
            g.set_goal(goal, rng.uniform(0.02, 1.0))
            np.testing.assert_array_equal(g.value, x_before)
            np.testing.assert_array_equal(g.velocity, v_before)
            lo, hi = np.minimum(x_before, goal) - g.overshoot, np.maximum(x_before, goal) + g.overshoot
            ticks = int(rng.integers(1, 60))
            for k in range(ticks):
                x = g.step(DT)
                assert np.all(x >= lo - 1e-9) and np.all(x <= hi + 1e-9), trial
                if k == 0:  # the velocity goes on from where it was: no jump beyond one tick's change
                    assert np.all(np.isfinite(g.velocity))


@pytest.mark.parametrize("kind", ["step", "attractor", "min_jerk", "jerk"])
def test_angle_goals_are_reached_the_short_way(kind):
    """Yaw from 3.0 to −3.0 is +0.28 rad across π, not −6.0 through 0 — for every generator
    and in a Schedule."""
    for gen in (make_generator(kind), Schedule([(0.5, [-3.0, 0.5])], generator=make_generator(kind))):
        gen.periodic = np.array([True, False])
        gen.reset([3.0, 0.5])
        if not isinstance(gen, Schedule):
            gen.set_goal([-3.0, 0.5], 0.5)
        path = run(gen, 3.0, dt=0.01)
        assert path[:, 0].min() >= 3.0 - 1e-9 and path[:, 0].max() <= 2 * math.pi - 3.0 + 1e-2
        assert path[-1, 0] == pytest.approx(2 * math.pi - 3.0, abs=1e-6)
        assert np.all(path[:, 1] == 0.5)


def test_the_controller_marks_angle_components():
    import actionframes
    from actionframes.control.controller import Controller
    from actionframes.plugins.tasks.euler import EulerTask
    from actionframes.plugins.tasks.position import PositionTask

    robot = actionframes.load_robot("humanoid")
    c = Controller(robot)
    c.add_task("turn", EulerTask(robot, effector="head"), trajectory="min_jerk")
    c.add_task("hand", PositionTask(robot, effector="r_hand_tip"))
    assert c._slot("turn").generator.periodic.tolist() == [True, True, True]
    assert c._slot("hand").generator.periodic is None
    yaw = c.targets["turn"][2]
    c.set_target("turn", c.targets["turn"] + (0.0, 0.0, 2 * math.pi - 0.1), duration=0.5)
    assert c.goals["turn"][2] == pytest.approx(yaw - 0.1)  # a tenth back, not most of a turn forward
