"""The goals check and the safe defaults: every controlled task reaches its targets (or the
run fails naming it); a target that would jump is approached; the controller's default
acceleration bound keeps an infeasible command from chattering without bound."""

from __future__ import annotations

import json

import numpy as np
import pytest

import actionframes
from actionframes import cli
from actionframes.control.controller import Controller
from actionframes.control.motion_limits import default_acceleration_limit
from actionframes.control.solver import Solver
from actionframes.control.trajectory import Approach, move_duration
from actionframes.errors import ScenarioError
from actionframes.physics.validators.goals import GoalsValidator, GoalTolerance, component_units
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask
from actionframes.run import runner
from actionframes.scenario import definition as sc

STAND = """
[robot]
name = "humanoid"
[simulation]
duration = {duration}
control_rate = {rate}
physics_rate = {rate}
[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"
[[tasks]]
name = "upright"
type = "euler"
effector = "upper_body"
[[tasks]]
name = "cog"
type = "com"
reference = "support"
components = "xy"
{cog}
"""


def stand(cog: str, duration: float = 1.5, rate: int = 240, extra: str = "") -> sc.Scenario:
    return sc.parse(STAND.format(duration=duration, rate=rate, cog=cog) + extra)


# -- the check ---------------------------------------------------------------------------------
def test_units_of_the_shipped_tasks():
    robot = actionframes.load_robot("humanoid")
    assert component_units(PoseTask(robot, effector="l_sole")) == ("m",) * 3 + ("rad",) * 3
    assert component_units(ComTask(robot, components="xy")) == ("m", "m")
    from actionframes.plugins.tasks.joint import JointTask

    assert component_units(JointTask(robot, joints=["base_x", "r_elbow"])) == ("m", "rad")


def test_a_reached_goal_passes_and_a_missed_one_fails_naming_it():
    v = GoalsValidator()
    v.start(None)
    tol = GoalTolerance()
    v.judge("hand", "schedule[0]", 1.5, ("m", "m", "m"), tol, np.array([0.003, 0, 0]), np.array([0.003, 0, 0]))
    assert v.verdict().passed
    v.judge("trunk", "final", 3.0, ("m",), tol, np.array([0.0294]), np.array([0.0294]))
    verdict = v.verdict()
    assert not verdict.passed and verdict.figures["failed_tasks"] == ["trunk"]
    assert "'trunk'" in verdict.failures[0] and "29.4 mm > 10.0 mm" in verdict.failures[0]
    worst = verdict.figures["worst"]
    assert (worst["task"], worst["time"], worst["tolerance"]) == ("trunk", 3.0, 0.01)


def test_a_nan_never_passes():
    v = GoalsValidator()
    v.start(None)
    v.judge("x", "final", 1.0, ("m",), GoalTolerance(), np.array([np.inf]), np.array([np.inf]))
    assert not v.verdict().passed


def test_bad_tolerances_are_named():
    with pytest.raises(ScenarioError, match=r"goals key 'position_tol'.*position_tolerance"):
        stand("", extra="[validators]\ngoals = { position_tol = 0.1 }\n")
    with pytest.raises(ScenarioError, match=r"'cog'\) key 'goal.angle'.*angle_tolerance"):
        stand("goal = { angle = 0.1 }")
    with pytest.raises(ScenarioError, match=r"key 'goal.position_tolerance': must be a number > 0 \[m\]"):
        stand("goal = { position_tolerance = 0 }")
    with pytest.raises(ScenarioError, match=r"key 'goal': must be true, false or a table"):
        stand('goal = "yes"')


def test_an_unreachable_com_target_fails_goals_naming_the_task_without_physics(tmp_path, capsys):
    """The COM 30 cm sideways with both feet held: the controller cannot get there."""
    path = tmp_path / "far.toml"
    path.write_text(STAND.format(duration=1.5, rate=240, cog="target = [0.0, -0.3]"))
    report = tmp_path / "r.json"
    assert cli.main(["run", str(path), "--no-physics", "--report", str(report)]) == 1
    out = capsys.readouterr().out
    assert "goals" in out and "FAIL" in out and "task 'cog' missed its goal" in out
    data = json.loads(report.read_text())
    assert data["passed"] is False
    goals = next(v for v in data["verdicts"] if v["name"] == "goals")
    assert goals["figures"]["source"] == "controller" and "cog" in goals["figures"]["failed_tasks"]
    assert goals["figures"]["worst"]["task"] == "cog" and goals["figures"]["worst"]["error"] > 0.1


def test_a_per_task_tolerance_or_goal_false_lets_it_pass():
    loose = runner.run(stand("target = [0.0, -0.3]\ngoal = { position_tolerance = 1.0 }"), physics=False)
    assert [v.name for v in loose.verdicts] == ["goals"]
    assert "cog" not in loose.verdicts[0].figures["failed_tasks"]  # (the feet, dragged along, still fail)
    assert "cog" in loose.verdicts[0].figures["tasks"]
    off = runner.run(stand("target = [0.0, -0.3]\ngoal = false"), physics=False)
    assert "cog" in off.verdicts[0].figures["not_judged"] and "cog" not in off.verdicts[0].figures["tasks"]


def test_scheduled_goals_are_judged_when_due_and_superseded_ones_listed():
    cog = (
        "schedule = [{ time = 0.1, target = [0.0, -0.02], duration = 0.3 },"
        " { time = 0.5, target = [0.0, -0.03], duration = 0.2 }, { time = 0.8, target = [0.0, -0.01] }]"
    )
    r = runner.run(stand(cog, duration=2.5), physics=False)
    f = r.verdicts[0].figures
    cog_goals = [(j["goal"], round(j["time"], 3)) for j in f["judgements"] if j["task"] == "cog"]
    # schedule[0] due at 0.9 s but superseded at 0.5 s; schedule[1] due at 1.2 s, superseded at 0.8 s;
    # schedule[2] (min_jerk's default 1 s) due at 2.3 s
    assert cog_goals == [("schedule[2]", 2.3), ("final, schedule[2]", 2.5)]
    assert "superseded" in f["not_judged"]["cog schedule[0]"]
    assert r.passed


def test_goals_given_as_offsets_are_judged_like_targets():
    """An offset (in a schedule entry, or as the initial target) is judged as the target it
    resolves to: the start value plus the offset."""
    cog = "schedule = [{ time = 0.1, offset = [0.0, -0.02], duration = 0.3 }]"
    r = runner.run(stand(cog, duration=1.5), physics=False)
    f = r.verdicts[0].figures
    assert [j["goal"] for j in f["judgements"] if j["task"] == "cog"] == ["schedule[0]", "final, schedule[0]"]
    assert r.passed
    far = runner.run(stand("offset = [0.0, -0.3]"), physics=False)  # beyond the feet: missed
    assert "cog" in far.verdicts[0].figures["failed_tasks"]


# -- with physics: the check judges what PyBullet did ------------------------------------------------
def test_with_physics_the_goals_are_those_of_the_simulated_state():
    r = runner.run(stand("target = [0.0, -0.03]"))
    verdicts = {v.name: v for v in r.verdicts}
    assert list(verdicts) == ["balance", "collisions", "tracking", "goals"]
    f = verdicts["goals"].figures
    assert f["source"] == "physics" and f["judged"] >= 4
    cog = f["worst_by_task"]["cog"]
    assert cog["error"] != cog["controller_error"]  # measured in PyBullet, not copied from the controller
    assert all(v.passed for v in r.verdicts), {n: v.failures for n, v in verdicts.items()}


# -- safe defaults ---------------------------------------------------------------------------------
def test_the_default_acceleration_bound_is_derived_from_the_speed_limits():
    robot = actionframes.load_robot("humanoid")
    assert default_acceleration_limit(robot) == pytest.approx(4.0 / 0.008)  # its slowest joint: 4 rad/s
    built = sc.build(stand(""))
    assert built.controller.solver.acceleration_limit == pytest.approx(500.0)  # a scenario's controller
    assert (
        sc.build(stand("", extra="[solver]\nacceleration_limit = 800.0\n")).controller.solver.acceleration_limit
        == 800.0
    )
    assert Solver(robot).acceleration_limit is None  # the solver alone keeps its plain steps


def test_an_approach_takes_the_time_its_peak_acceleration_allows():
    a = Approach(0.5)
    a.reset([0.0, 0.0])
    a.set_goal([0.03, 0.0])
    T = a.time_for([0.0, 0.0], [0.03, 0.0])
    assert T == pytest.approx(np.sqrt(10 / np.sqrt(3) * 0.03 / 0.5))  # 0.59 s
    assert move_duration(a, None, [0.0, 0.0], [0.03, 0.0]) == pytest.approx(T)
    xs = [a.step(0.001)[0] for _ in range(int(T / 0.001) + 2)]
    acc = np.diff(xs, 2) / 0.001**2
    assert np.abs(acc).max() <= 0.5 * 1.01 and xs[-1] == pytest.approx(0.03)


@pytest.mark.parametrize("target", ["[0.03, 0.0]", "[0.0, -0.03]"])
def test_a_plain_com_step_of_3_cm_passes_balance_with_the_defaults(target):
    step = runner.run(stand(f'target = {target}\ntrajectory = "step"', duration=2.0, rate=1000))
    default = runner.run(stand(f"target = {target}", duration=2.0, rate=1000))
    assert not step.verdicts[0].passed  # the same step as a jump: the robot falls
    assert default.passed, {v.name: v.failures for v in default.verdicts}
    assert default.verdicts[0].figures["min_cop_margin"] > 0.03  # 53.3 mm forward, 74.9 mm sideways


G1 = """
[robot]
urdf = "{urdf}"
floating_base = true
[simulation]
duration = 2.0
[[tasks]]
name = "left_foot"
type = "pose"
effector = "left_ankle_roll_link"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "right_ankle_roll_link"
[[tasks]]
name = "balance"
type = "com"
reference = {{ frame = "support", left = "left_ankle_roll_link", right = "right_ankle_roll_link" }}
components = "xy"
target = {target}
{trajectory}
"""


@pytest.mark.parametrize("target", ["[0.03, 0.0]", "[0.0, -0.03]"])
def test_the_g1_takes_a_plain_com_step_of_3_cm_with_the_defaults(target):
    from real_robots import G1_URDF

    def run(trajectory):
        return runner.run(sc.parse(G1.format(urdf=G1_URDF, target=target, trajectory=trajectory)))

    step, default = run('trajectory = "step"'), run("")
    assert not step.verdicts[0].passed  # as a jump: the CoP at the sole's edge (or a fall) at 0.02 s
    assert default.passed, {v.name: v.failures for v in default.verdicts}
    assert default.verdicts[0].figures["min_cop_margin"] > 0.02  # 53.4 mm forward, 32.4 mm sideways


def _unreachable_hand(controller):
    robot = controller.robot
    controller.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    controller.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    controller.add_task("com", ComTask(robot, components="xy", reference="support"))
    controller.add_task("hand", PositionTask(robot, effector="r_hand_tip"), target=(0.35, -0.6, 1.2), priority=1)
    controller.add_criterion(JointLimits(robot), alpha=1.0)
    legs = [
        j.index
        for j in robot.joints
        if j.controlled and not j.virtual and any(k in j.name for k in ("hip", "knee", "ankle"))
    ]
    qd = np.array([controller.step(0.001).qd[legs].copy() for _ in range(3000)])
    acc = np.abs(np.diff(qd, axis=0)) / 0.001
    return acc.max(), acc[-1000:].mean()  # [rad/s²]: the peak, and the mean over the last second


def test_an_unreachable_hand_at_priority_1_no_longer_whips_the_legs():
    """Feet and COM at priority 0, the hand at priority 1 sent out of reach, 1 kHz."""
    robot = actionframes.load_robot("humanoid")
    peak, late = _unreachable_hand(
        Controller(robot, solver=Solver(robot, acceleration_limit=default_acceleration_limit(robot)))
    )
    robot = actionframes.load_robot("humanoid")
    peak_free, late_free = _unreachable_hand(Controller(robot, solver=Solver(robot)))
    # Without a bound the legs whip: a peak of 6.8e3–1.5e4 rad/s², a late mean of 950–2110,
    # over the solver compiled with and without fast-math and the target moved by up to
    # 1e-5 m (the two arithmetics settle into different oscillations; neither moves with
    # the target). So the premise is a peak of more than ten times the bound.
    assert peak_free > 5000.0
    assert peak <= 500.0 * (1 + 1e-9)  # the default bound holds on the legs
    assert late < late_free / 4  # and the residual oscillation is several times smaller (4.9–19× in those runs)


UNREACHABLE = """
[robot]
name = "humanoid"
[simulation]
duration = 2.0
control_rate = 1000
physics_rate = 1000
[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"
[[tasks]]
name = "balance"
type = "com"
reference = "support"
components = "xy"
[[tasks]]
name = "hand"
type = "position"
effector = "r_hand_tip"
priority = 1
target = [0.35, -0.6, 1.2]
{trajectory}
[[criteria]]
type = "joint_limits"
{solver}
"""


def test_an_unreachable_hand_keeps_the_humanoid_balanced_in_physics_and_fails_its_goal():
    """The same command in PyBullet: with the defaults (the target approached, the
    acceleration bound) the humanoid stands and only the hand's goal fails, by name; sent
    as a jump without a bound, the arm's whip takes the CoP off the soles at 0.02 s."""
    calm = runner.run(sc.parse(UNREACHABLE.format(solver="", trajectory="")))
    verdicts = {v.name: v for v in calm.verdicts}
    assert verdicts["balance"].passed and verdicts["collisions"].passed, verdicts["balance"].failures
    assert verdicts["tracking"].passed, verdicts["tracking"].failures
    assert not verdicts["goals"].passed and any("'hand'" in f for f in verdicts["goals"].failures)
    assert not any("'balance'" in f or "_foot'" in f for f in verdicts["goals"].failures)
    whip = runner.run(
        sc.parse(UNREACHABLE.format(solver="[solver]\nacceleration_limit = 1e9", trajectory='trajectory = "step"'))
    )
    assert not {v.name: v for v in whip.verdicts}["balance"].passed
