"""Scenario files: parsed into typed records; every error names the file, table and key."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from actionframes.errors import ScenarioError
from actionframes.scenario import definition as sc

GOOD = """
[robot]
name = "humanoid"
[robot.initial]
l_knee = 0.4

[simulation]
duration = 2.0
control_rate = 500
physics_rate = 1000

[[objects]]
name = "ball"
shape = "sphere"
radius = 0.04
position = [0.35, -0.15, 0.85]
free = true
schedule = [{ time = 1.0, position = [0.3, -0.1, 0.9] }]

[[objects]]
name = "table"
shape = "box"
size = [0.4, 0.6, 0.05]
position = [0.6, 0.0, 0.5]

[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"

[[tasks]]
name = "reach"
type = "position"
effector = "r_hand_tip"
components = "xyz"
schedule = [{ time = 0.0, target = [0.3, -0.2, 0.8] }, { time = 1.5, target = [0.35, -0.1, 0.9], duration = 0.4 }]

[validators]
balance = true
collisions = { allowed = [["ball", "r_hand"]] }
tracking = false

[report]
rate = 50
"""


def parse(text, name="s.toml"):
    return sc.parse(textwrap.dedent(text), path=name)


def error(text, name="s.toml"):
    with pytest.raises(ScenarioError) as info:
        s = parse(text, name)
        sc.build_robot(s)
        for spec in s.tasks:
            sc._make_task(spec, sc.build_robot(s)[0], s.label)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(name)
    return message


def test_a_full_scenario_parses_into_records():
    s = parse(GOOD)
    assert s.robot == sc.RobotSpec("humanoid", None, None, {"l_knee": 0.4})
    assert s.simulation.duration == 2.0 and s.simulation.substeps == 2 and s.simulation.ticks == 1000
    assert s.simulation.validate_every == 2  # 250 Hz of 500
    assert s.simulation.gain == pytest.approx(24.0 / 1000)
    ball, table = s.objects
    assert ball.free and ball.radius == 0.04 and ball.schedule == (sc.ObjectMove(1.0, (0.3, -0.1, 0.9)),)
    assert table.size == (0.4, 0.6, 0.05) and not table.free
    foot, reach = s.tasks
    assert foot.type == "pose" and foot.params == {"effector": "l_sole"} and foot.target is None
    assert reach.params == {"effector": "r_hand_tip", "components": "xyz"}
    assert reach.schedule[1] == sc.Waypoint(1.5, (0.35, -0.1, 0.9), 0.4)
    assert s.validators == {"balance": {}, "collisions": {"allowed": [["ball", "r_hand"]]}, "goals": {}}
    assert s.report_rate == 50.0


def test_the_robot_gets_its_objects_and_initial_pose():
    s = parse(GOOD)
    robot, q0 = sc.build_robot(s)
    assert {"ball", "table"} <= set(robot.body_names)
    assert "ball_x" in robot.joint_names and not robot.controlled[robot.joint_index("ball_x")]
    assert q0[robot.joint_index("l_knee")] == 0.4


def test_defaults_validators_all_on():
    s = parse('[robot]\nname = "humanoid"\n')
    assert set(s.validators) == {"balance", "collisions", "tracking", "goals"}
    assert s.tasks == () and s.simulation == sc.SimulationSpec()


def test_the_demo_scenario_ships_and_parses():
    from importlib import resources

    path = resources.files("actionframes") / "scenarios" / "demo.toml"
    s = sc.load(str(path))
    assert s.tasks and s.simulation.duration > 0


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[robot\nname = 1", ["not valid TOML"]),
        ('[robots]\nname = "humanoid"', ["unknown table [robots]", "robot"]),
        ("[simulation]\nduration = 1.0", ["[robot] table is required"]),
        ('[robot]\nname = "humaniod"', ["[robot] key 'name'", "'humanoid'"]),
        ('[robot]\nname = "humanoid"\n[simulation]\nduraton = 1.0', ["[simulation] key 'duraton'", "'duration'"]),
        ('[robot]\nname = "humanoid"\n[simulation]\nduration = "long"', ["[simulation] key 'duration'", "number"]),
        ('[robot]\nname = "humanoid"\n[simulation]\nduration = nan', ["simulation.duration", "finite"]),
        ('[robot]\nname = "humanoid"\n[[tasks]]\ntype = "com"\ntarget = [0.0, inf]', ["tasks[0].target[1]", "finite"]),
        (
            '[robot]\nname = "humanoid"\n[simulation]\ncontrol_rate = 300\nphysics_rate = 1000',
            ["[simulation] key 'physics_rate'", "integer multiple"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[objects]]\nname = "b"\nshape = "ball"\nradius = 0.1',
            ["[[objects]] #1 ('b') key 'shape'", "sphere"],
        ),
        ('[robot]\nname = "humanoid"\n[[objects]]\nname = "b"\nshape = "box"', ["key 'size'", "required"]),
        (
            '[robot]\nname = "humanoid"\n[[objects]]\nname = "b"\nshape = "box"\nsize = [1, 1]',
            ["key 'size'", "3 elements"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[objects]]\nname = "b"\nshape = "sphere"\nradius = 0.1\nparent = "r_hnad"',
            ["key 'parent'", "'r_hand'"],
        ),
        ('[robot]\nname = "humanoid"\n[robot.initial]\nl_kne = 0.3', ["[robot.initial] key 'l_kne'", "'l_knee'"]),
        ('[robot]\nname = "humanoid"\n[robot.initial]\nl_knee = 3.0', ["[robot.initial] key 'l_knee'", "range"]),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "postion"\neffector = "r_hand"',
            ["[[tasks]] #1 key 'type'", "unknown task type 'postion'", "'position'"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\nname = "reach"\ntype = "position"\neffector = "r_hnad"',
            ["[[tasks]] #1 ('reach') key 'effector'", "'r_hand'"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "position"\neffector = "r_hand"\ntarget = [0.1, 0.2]',
            ["key 'target'", "3 element(s)", "got 2"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "com"\ncomponents = "xy"\n'
            "schedule = [{ time = 0.5, target = [0.0, 0.0, 0.0] }]",
            ["key 'schedule[0].target'", "2 element(s)"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "position"\neffector = "r_hand"\nefector = "x"',
            ["key 'efector'", "unknown parameter", "'effector'"],
        ),
        ('[robot]\nname = "humanoid"\n[[tasks]]\ntype = "position"', ["key 'effector'", "required"]),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "com"\nschedule = [{ time = 9.0, target = [0, 0, 0] }]',
            ["schedule[0].time", "after the end"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "com"\nschedule = [{ time = 0.5, duration = 1.0 }]',
            ["key 'schedule[0].target'", "required (or an offset or an activation)"],
        ),
        (
            '[robot]\nname = "humanoid"\n[[tasks]]\ntype = "com"\nschedule = [{ time = 0.5, activation = 2 }]',
            ["key 'schedule[0].activation'", "[0, 1]"],
        ),
        ('[robot]\nname = "humanoid"\n[validators]\nbalanse = true', ["[validators] key 'balanse'", "'balance'"]),
        (
            '[robot]\nname = "humanoid"\n[validators]\ntracking = { max_error = 1 }',
            ["[validators] tracking key 'max_error'", "max_joint_error"],
        ),
        ('[robot]\nname = "humanoid"\n[render]\nwidth = 0', ["[render] key 'width'"]),
    ],
    ids=lambda v: v[0] if isinstance(v, list) else None,
)
def test_errors_name_the_file_table_and_key(text, expected):
    message = error(text)
    for part in expected:
        assert part in message, message


def test_schedule_entries_may_blend_the_activation():
    s = parse(
        '[robot]\nname = "humanoid"\n[[tasks]]\nname = "pan"\ntype = "joint"\njoints = "head_pan"\n'
        "activation = 0.0\nschedule = [{ time = 0.0, activation = 1.0, duration = 0.5 },"
        " { time = 1.0, target = [0.3], activation = 0.5 }]\n"
    )
    (pan,) = s.tasks
    assert pan.activation == 0.0
    assert pan.schedule == (sc.Waypoint(0.0, None, 0.5, 1.0), sc.Waypoint(1.0, (0.3,), None, 0.5))
    assert sc._initial_and_schedule(pan) == (None, pan.schedule)  # an activation at t = 0 is an event


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario file"):
        sc.load(tmp_path / "nope.toml")


OFFSETS = """
[robot]
name = "humanoid"
[[tasks]]
name = "reach"
type = "position"
effector = "r_hand_tip"
offset = [0.1, 0.0, [-0.02, 0.02]]
schedule = [{ time = 0.5, offset = [0.15, -0.05, 0.1], duration = 1.0 },
            { time = 1.5, target = [0.3, -0.2, 0.8] }]
"""


def test_offsets_are_targets_relative_to_the_start_value():
    built = sc.build(parse(OFFSETS))
    c = built.controller
    start = built.tasks["reach"][0].value(built.robot.kinematics(built.q0))
    assert np.array_equal(start, c.kinematics.position("r_hand_tip"))  # the value at the start
    np.testing.assert_allclose(c.goals["reach"], start + (0.1, 0.0, 0.0), rtol=0, atol=1e-15)  # the centre
    np.testing.assert_allclose(c.interval("reach"), (0.0, 0.0, 0.02), rtol=0, atol=1e-15)  # half widths
    first, second = built.tasks["reach"][1]
    np.testing.assert_allclose(first.target, start + (0.15, -0.05, 0.1), rtol=0, atol=1e-15)
    assert first.offset is None and second.target == (0.3, -0.2, 0.8)  # an absolute one beside it
    assert parse(OFFSETS).tasks[0].offset == ((0.1, 0.1), (0.0, 0.0), (-0.02, 0.02))


def test_a_target_beside_an_offset_must_agree_with_it():
    built = sc.build(parse(OFFSETS))
    start = built.tasks["reach"][0].value(built.robot.kinematics(built.q0))
    same = ", ".join(f"{v!r}" for v in (start + (0.0, 0.1, 0.0)).tolist())
    ok = OFFSETS.replace("offset = [0.1, 0.0, [-0.02, 0.02]]\n", f"offset = [0.0, 0.1, 0.0]\ntarget = [{same}]\n")
    np.testing.assert_allclose(sc.build(parse(ok)).controller.goals["reach"], start + (0.0, 0.1, 0.0), atol=1e-12)
    bad = ok.replace("offset = [0.0, 0.1, 0.0]", "offset = [0.0, 0.2, 0.0]")
    with pytest.raises(ScenarioError) as info:
        sc.build(parse(bad))
    message = str(info.value)
    assert message.startswith("s.toml: [[tasks]] #1 ('reach') key 'offset': the target [") and "disagree" in message
    assert "the value at the start is [" in message and "give one of them" in message
    bad = OFFSETS.replace("offset = [0.15, -0.05, 0.1]", "offset = [0.15, -0.05, 0.1], target = [1, 1, 1]")
    with pytest.raises(ScenarioError, match=r"key 'schedule\[0\].offset': the target \[1, 1, 1\]"):
        sc.build(parse(bad))


@pytest.mark.parametrize(
    "change, key",
    [
        (("offset = [0.1, 0.0, [-0.02, 0.02]]", "offset = [0.1, 0.0]"), "key 'offset': must have 3 element"),
        (("offset = [0.15, -0.05, 0.1]", "offset = [0.15]"), r"key 'schedule\[0\].offset': must have 3"),
        (("offset = [0.15, -0.05, 0.1]", "offset = 'up'"), r"key 'schedule\[0\].offset'"),
    ],
)
def test_bad_offsets_name_their_key(change, key):
    with pytest.raises(ScenarioError, match=key):
        sc.build(parse(OFFSETS.replace(*change)))
