"""Set-up checks (actionframes.scenario.setup_checks): an over-constrained priority level and tilted
soles are warned about at scenario set-up, naming the tasks and the soles."""

from __future__ import annotations

import textwrap
import warnings

import pytest
from real_robots import G1_URDF, ROBOTS

from actionframes import cli
from actionframes.scenario import definition as sc
from actionframes.scenario.setup_checks import SetupWarning, overconstrained_levels

SOLO = ROBOTS / "solo_description" / "robots" / "solo12.urdf"
FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def quadruped(task_type, extra=""):
    tasks = "".join(f'[[tasks]]\nname = "{f}"\ntype = "{task_type}"\neffector = "{f}"\n' for f in FEET)
    return sc.parse(
        textwrap.dedent(f"""
        [robot]
        urdf = "{SOLO}"
        floating_base = true
        {tasks}{extra}"""),
        path="q.toml",
    )


def test_pose_tasks_on_four_point_feet_over_constrain_the_level():
    with pytest.warns(SetupWarning) as caught:
        built = sc.build(quadruped("pose"))
    (level,) = overconstrained_levels(built.controller)
    assert (level.priority, level.rows, level.dofs) == (0, 24, 18) and 12 <= level.rank <= 18
    assert level.tasks == tuple((f, 6) for f in FEET)
    (message,) = [str(w.message) for w in caught]
    assert message.startswith("q.toml: priority level 0 is over-constrained: 24 task rows for 18 controlled dofs")
    assert "FL_FOOT 6, FR_FOOT 6, HL_FOOT 6, HR_FOOT 6" in message


def test_position_tasks_on_the_feet_and_lower_levels_are_fine():
    with warnings.catch_warnings():
        warnings.simplefilter("error", SetupWarning)
        built = sc.build(quadruped("position", '[[tasks]]\ntype = "pose"\neffector = "base_link"\n'))  # 18 rows
        assert overconstrained_levels(built.controller) == ()
        more = '[[tasks]]\ntype = "pose"\neffector = "base_link"\npriority = 1\n[[tasks]]\ntype = "com"\npriority = 1\n'
        assert overconstrained_levels(sc.build(quadruped("position", more)).controller) == ()
        off = '[[tasks]]\ntype = "pose"\neffector = "base_link"\n[[tasks]]\ntype = "com"\nactivation = 0.0\n'
        assert overconstrained_levels(sc.build(quadruped("position", off)).controller) == ()  # not active


def test_tilted_soles_are_warned_about_before_the_run(tmp_path, capsys):
    text = (
        f'[robot]\nurdf = "{G1_URDF}"\nfloating_base = true\n[robot.initial]\nleft_ankle_pitch_joint = 0.1\n'
        '[simulation]\nduration = 0.01\n[[tasks]]\ntype = "com"\n'
    )
    with pytest.warns(SetupWarning, match=r"soles are not flat at the start \(left_ankle_roll_link 0.100 rad"):
        sc.build(sc.parse(text, path="g1.toml"))
    path = tmp_path / "g1.toml"
    path.write_text(text)
    cli.main(["run", str(path), "--no-physics"])
    err = capsys.readouterr().err
    assert "actionframes: warning: " in err and "left_ankle_roll_link 0.100 rad" in err and "warnings.warn" not in err


ICUB = ROBOTS / "icub_description" / "robots" / "icub_reduced.urdf"
ALLEGRO = ROBOTS / "allegro_hand_description" / "urdf" / "allegro_right_hand.urdf"


def _setup_messages(text: str) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sc.build(sc.parse(textwrap.dedent(text), path="s.toml"))
    return [str(w.message) for w in caught if isinstance(w.message, SetupWarning)]


def test_a_robot_whose_soles_point_backwards_is_said_to_face_away_from_x():
    # iCub's root_link has x backward: at a level base its feet point along -x
    robot = f'[robot]\nurdf = "{ICUB}"\nfloating_base = true\n'
    task = '[[tasks]]\nname = "l"\ntype = "pose"\neffector = "l_sole"\n'
    (message,) = [m for m in _setup_messages(robot + task) if "faces" in m]
    assert "faces 180° from +x" in message and "l_foot, r_foot" in message and "base_rz = " in message
    turned = robot + "[robot.initial]\nbase_rz = 3.1416\n" + task
    assert not [m for m in _setup_messages(turned) if "faces" in m]


def test_components_no_joint_moves_at_the_start_are_named():
    # a straight Allegro finger: its tip moves along x only (flexion), not sideways or along itself
    text = f'[robot]\nurdf = "{ALLEGRO}"\n[[tasks]]\nname = "tip"\ntype = "position"\neffector = "link_3.0_tip"\n'
    moved = text + "schedule = [{ time = 0.5, offset = [0.0, 0.01, 0.01], duration = 1.0 }]\n"
    (message,) = [m for m in _setup_messages(moved) if "cannot move" in m]
    assert message.startswith("s.toml: task 'tip' cannot move along y, z at the start")
    only_z = moved.replace("0.0, 0.01, 0.01", "0.0, 0.0, 0.01")
    assert [m for m in _setup_messages(only_z) if "cannot move" in m][0].startswith(
        "s.toml: task 'tip' cannot move along z at"
    )
    assert not [m for m in _setup_messages(text) if "cannot move" in m]  # held where it is: nothing to move
    bent = moved.replace("[[tasks]]", '[robot.initial]\n"joint_1.0" = 0.5\n[[tasks]]', 1)
    assert not [m for m in _setup_messages(bent) if "cannot move" in m]
