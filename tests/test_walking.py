"""Walking: footstep plans, their limits, and the DCM pattern's balance on the LIPM."""

from __future__ import annotations

import math

import numpy as np
import pytest
from real_robots import G1_URDF

import actionframes
from actionframes.errors import ScenarioError
from actionframes.model.kinematics import Kinematics
from actionframes.physics.validators.balance import polygon_margin
from actionframes.scenario.definition import build, parse
from actionframes.walking import (
    Footstep,
    PaceLimits,
    StepLimits,
    Timing,
    WalkPattern,
    WalkPlanError,
    explicit_steps,
    feet_of,
    repeated_steps,
)


@pytest.fixture(scope="module")
def humanoid():
    robot = actionframes.load_robot("humanoid")
    return robot, feet_of(robot, robot.q_home, "l_foot", "r_foot"), Kinematics(robot, robot.q_home).com()


@pytest.fixture(scope="module")
def g1():
    robot = actionframes.load_robot(str(G1_URDF), floating_base=True)
    return (
        robot,
        feet_of(robot, robot.q_home, "left_ankle_roll_link", "right_ankle_roll_link"),
        Kinematics(robot, robot.q_home).com(),
    )


def test_soles_come_from_the_foot_geometry(humanoid, g1):
    _, feet, _ = humanoid
    s = feet.soles["left"]  # the humanoid's foot box, 0.2 × 0.12 m, its centre 2 cm ahead of the ankle
    assert (s.x_min, s.x_max, s.y_min, s.y_max) == pytest.approx((-0.08, 0.12, -0.06, 0.06))
    assert feet.height["left"] == pytest.approx(0.08)
    _, gfeet, _ = g1  # four spheres under each foot: the rectangle of their bottoms
    assert gfeet.soles["right"].half_width == pytest.approx(0.03, abs=1e-6)
    assert gfeet.standing["left"].y == pytest.approx(-gfeet.standing["right"].y)


def test_repeated_steps_walk_forward_and_close(humanoid):
    _, feet, _ = humanoid
    plan = repeated_steps(feet.standing, dx=0.2, steps=3)
    assert [s.side for s in plan.steps] == ["right", "left", "right", "left"]
    assert [round(s.x, 9) for s in plan.steps] == [0.2, 0.4, 0.6, 0.6]  # the closing step squares up
    assert all(abs(s.y) == pytest.approx(0.09) for s in plan.steps)
    turn = repeated_steps(feet.standing, dyaw=math.pi / 8, steps=4)
    assert turn.steps[0].side == "left"  # the side turned toward steps first
    final = turn.final()
    assert final["left"].yaw == pytest.approx(math.pi / 2) and final["right"].yaw == pytest.approx(math.pi / 2)
    assert final["left"].x == pytest.approx(-0.09) and final["right"].x == pytest.approx(0.09)


def test_explicit_steps_name_the_bad_entry(humanoid):
    _, feet, _ = humanoid
    plan = explicit_steps(feet.standing, [{"x": 0.1, "y": -0.09, "side": "right"}, (0.1, 0.09, 0.0, "left")])
    assert plan.steps[1] == Footstep(0.1, 0.09, 0.0, "left")
    with pytest.raises(WalkPlanError, match="footstep 1: .*unknown key 'z'"):
        explicit_steps(
            feet.standing, [{"x": 0.1, "y": -0.09, "side": "right"}, {"x": 0, "y": 0, "z": 0, "side": "left"}]
        )
    with pytest.raises(WalkPlanError, match="side must be one of"):
        explicit_steps(feet.standing, [{"x": 0.1, "y": -0.09, "side": "up"}])
    with pytest.raises(WalkPlanError, match="steps 0 and 1 are both right steps"):
        explicit_steps(feet.standing, [(0.1, -0.09, 0.0, "right"), (0.2, -0.09, 0.0, "right")])


def test_impossible_steps_are_refused_by_index(humanoid):
    robot, feet, com = humanoid
    crossing = explicit_steps(feet.standing, [(0.1, -0.09, 0.0, "right"), (0.2, -0.12, 0.0, "left")])
    with pytest.raises(WalkPlanError, match=r"step 1 \(left foot.*the feet cross.*min_lateral"):
        WalkPattern(crossing, feet, Timing(), com)
    narrow = explicit_steps(feet.standing, [(0.1, 0.0, 0.0, "right")])
    with pytest.raises(WalkPlanError, match=r"step 0 .*0.090 m beside the left foot, less than min_lateral 0.130"):
        WalkPattern(narrow, feet, Timing(), com)
    with pytest.raises(WalkPlanError, match=r"step 0 .*ahead of the left foot, beyond max_forward"):
        WalkPattern(repeated_steps(feet.standing, dx=0.35, steps=2), feet, Timing(), com)
    with pytest.raises(WalkPlanError, match=r"step 0 .*turned .* beyond max_turn"):
        WalkPattern(repeated_steps(feet.standing, dyaw=1.0, steps=2), feet, Timing(), com)
    with pytest.raises(WalkPlanError, match="max_lateral 0.1 m must exceed min_lateral 0.2 m"):
        StepLimits(min_lateral=0.2, max_lateral=0.1)


def test_steps_too_fast_or_too_long_for_their_timing_are_detected(humanoid):
    _, feet, com = humanoid
    plan = repeated_steps(feet.standing, dx=0.2, steps=3)
    WalkPattern(plan, feet, Timing(single_support=0.6), com)  # feasible
    with pytest.raises(
        WalkPlanError, match=r"step 0 .*2.68 m/s in 0.2 s of single support, faster than max_swing_speed"
    ):
        WalkPattern(plan, feet, Timing(single_support=0.2), com)
    with pytest.raises(WalkPlanError, match=r"the COM passes .* beyond max_com_offset 0.15"):
        WalkPattern(plan, feet, Timing(), com, pace=PaceLimits(max_com_offset=0.15))
    # without the checks the same plan builds (to be tried, and failed, in physics)
    WalkPattern(plan, feet, Timing(single_support=0.2), com, check=False)


def _lipm_zmp(pattern, dt=1e-3):
    """The ZMP of the sampled COM by the LIPM relation p = c − (z_c/g)·c̈, c̈ by central differences."""
    t = np.arange(0.0, pattern.duration, dt)
    c = np.array([pattern.at(x).com[:2] for x in t])
    acc = (c[2:] - 2 * c[1:-1] + c[:-2]) / dt**2
    return t[1:-1], c[1:-1] - pattern.height / 9.81 * acc


@pytest.mark.parametrize("robot_name", ["humanoid", "g1"])
@pytest.mark.parametrize("step", [dict(dx=0.2), dict(dy=0.05), dict(dyaw=math.pi / 8), dict(dx=0.1, dyaw=0.2)])
def test_the_patterns_zmp_stays_in_the_planned_support(request, robot_name, step):
    robot, feet, com = request.getfixturevalue(robot_name)
    pattern = WalkPattern(repeated_steps(feet.standing, steps=4, **step), feet, Timing(), com, com_lower=0.02)
    t, zmp = _lipm_zmp(pattern)
    change = np.array([p.t0 for p in pattern.phases[1:]])
    worst = math.inf
    for x, p in zip(t, zmp):
        if np.min(np.abs(change - x)) < 2e-3:  # the ZMP may jump at a change of support
            continue
        i = pattern.dcm.phase_index(x)
        worst = min(worst, polygon_margin(pattern.polygons[i], p))
    assert worst >= pattern.margin - 1e-4
    # start and stop from standing: the COM at rest where it stood, and at rest between the feet
    a, b = pattern.at(0.0), pattern.at(pattern.duration)
    assert np.allclose(a.com, com) and np.linalg.norm(pattern.dcm.at(0.0).velocity) < 1e-9
    final = pattern.plan.final()
    middle = 0.5 * (feet.soles["left"].centre_at(final["left"]) + feet.soles["right"].centre_at(final["right"]))
    assert (
        np.linalg.norm(b.com[:2] - middle) < 5e-3 and np.linalg.norm(pattern.dcm.at(pattern.duration).velocity) < 0.02
    )


def test_the_zmp_check_fails_a_margin_the_soles_cannot_give(humanoid):
    _, feet, com = humanoid
    with pytest.raises(
        WalkPlanError, match=r"the start \(double support\): .* 60.0 mm from .* less than the margin 70.0 mm"
    ):
        WalkPattern(repeated_steps(feet.standing, dx=0.1, steps=2), feet, Timing(), com, margin=0.07)


def test_swing_lifts_travels_and_lands_flat_at_rest(humanoid):
    _, feet, com = humanoid
    pattern = WalkPattern(repeated_steps(feet.standing, dx=0.2, steps=2), feet, Timing(swing_height=0.05), com)
    swing = pattern.phases[1]
    mid = pattern.at(0.5 * (swing.t0 + swing.t1)).feet["right"][0]
    assert mid[2] == pytest.approx(feet.height["right"] + 0.05)
    for t in (swing.t0, swing.t1):
        p0, p1 = pattern.at(t - 1e-4).feet["right"][0], pattern.at(t + 1e-4).feet["right"][0]
        assert np.linalg.norm(p1 - p0) / 2e-4 < 1e-3  # zero velocity at lift-off and touch-down
    land, R = pattern.at(swing.t1).feet["right"]
    assert land == pytest.approx([0.2, -0.09, 0.08]) and R == pytest.approx(np.eye(3))
    assert pattern.at(swing.t0 + 0.1).feet["left"][0] == pytest.approx([0.0, 0.09, 0.08])  # the stance holds


def test_the_legs_deflection_is_compensated_by_each_foots_share_of_the_weight(humanoid):
    """A loaded foot reaches deflection/2 deeper, an unloaded one deflection/2 higher; the
    share follows the ZMP reference from sole to sole in double support."""
    _, feet, com = humanoid
    plan = repeated_steps(feet.standing, dx=0.1, steps=2)
    rigid = WalkPattern(plan, feet, Timing(), com)
    d = 0.0005
    soft = WalkPattern(plan, feet, Timing(), com, deflection=d)
    start, swing, double = soft.phases[0], soft.phases[1], soft.phases[2]
    assert soft.load_share(0.0) == pytest.approx({"left": 0.5, "right": 0.5})  # standing: no offset
    assert soft.at(0.0).feet["left"][0] == pytest.approx(rigid.at(0.0).feet["left"][0])
    mid = 0.5 * (swing.t0 + swing.t1)  # the right foot swings, the left carries it all
    assert soft.load_share(mid) == {"left": 1.0, "right": 0.0}
    for side, dz in (("left", -0.5 * d), ("right", 0.5 * d)):
        assert soft.at(mid).feet[side][0][2] - rigid.at(mid).feet[side][0][2] == pytest.approx(dz)
    half = soft.load_share(0.5 * (double.t0 + double.t1))  # the ZMP halfway from the left sole to the right
    assert half["right"] == pytest.approx(0.5, abs=0.01) and sum(half.values()) == pytest.approx(1.0)
    assert soft.load_share(start.t1 - 1e-6)["left"] == pytest.approx(1.0, abs=1e-3)
    for t in np.linspace(0.0, soft.duration, 400):  # the offset moves the feet without a jump
        for side in ("left", "right"):
            step = soft.at(t + 1e-3).feet[side][0][2] - soft.at(t).feet[side][0][2]
            rstep = rigid.at(t + 1e-3).feet[side][0][2] - rigid.at(t).feet[side][0][2]
            assert abs(step - rstep) < 1e-5
    with pytest.raises(Exception, match="deflection"):
        WalkPattern(plan, feet, Timing(), com, deflection=-0.001)


WALK = """
[robot]
name = "humanoid"
[simulation]
duration = 6.0
[walk]
left = "l_foot"
right = "r_foot"
dx = 0.1
steps = 3
"""


def test_walk_table_builds_the_driver_and_names_bad_keys():
    built = build(parse(WALK))
    assert {"walk_left_foot", "walk_right_foot", "walk_com"} <= set(built.controller.tasks)
    assert built.walk.schedule().landings[0].time == pytest.approx(1.6)
    with pytest.raises(ScenarioError, match=r"\[walk\] key 'stepz': unknown key"):
        parse(WALK + "stepz = 1\n")
    with pytest.raises(ScenarioError, match=r"\[walk\] key 'dx': give either a repeated step"):
        parse(WALK + "footsteps = [{ x = 0.1, y = -0.09, side = 'right' }]\n")
    with pytest.raises(ScenarioError, match=r"\[walk\] key 'left': unknown left foot body 'l_fot'"):
        build(parse(WALK.replace('"l_foot"', '"l_fot"')))
    with pytest.raises(ScenarioError, match=r"\[walk\]: the walk takes 5.60 s .* duration is 5"):
        build(parse(WALK.replace("duration = 6.0", "duration = 5.0")))
    with pytest.raises(ScenarioError, match=r"\[walk\]: step 0 .*beyond max_forward"):
        build(parse(WALK.replace("dx = 0.1", "dx = 0.4")))
    hand = WALK + '[[tasks]]\nname = "hand"\ntype = "position"\neffector = "r_hand_tip"\n'
    with pytest.raises(ScenarioError, match="'hand': has priority 0, the walk's own level"):
        build(parse(hand))
    assert "hand" in build(parse(hand + "priority = 1\n")).controller.tasks
    assert build(parse(WALK + "deflection = 0.0004\n")).walk.pattern.deflection == pytest.approx(0.0004)
    with pytest.raises(ScenarioError, match=r"\[walk\] key 'deflection'"):
        parse(WALK + "deflection = 0.5\n")


def test_the_stride_sweep_and_the_walking_examples_build():
    from pathlib import Path

    from actionframes.scenario.definition import load
    from actionframes.sweep import definition as sweep

    examples = Path(__file__).resolve().parents[1] / "examples"
    s = sweep.load(examples / "walk_stride_map.toml")  # every variant parsed, every axis value built
    assert s.shape == (5, 4)
    for name in ("walk_forward.toml", "walk_turn_in_place.toml", "g1_walk_forward.toml"):
        walk = build(load(examples / name)).walk
        assert walk.end <= load(examples / name).simulation.duration
    final = build(load(examples / "walk_forward.toml")).walk.pattern.plan.final()
    assert final["left"].x == pytest.approx(2.0) and final["right"].x == pytest.approx(2.0)
    turned = build(load(examples / "walk_turn_in_place.toml")).walk.pattern.plan.final()
    assert turned["left"].yaw == pytest.approx(math.pi / 2)
