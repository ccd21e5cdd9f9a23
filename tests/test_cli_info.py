"""``actionframes info ROBOT``: bodies with their joints, masses and shapes; named frames; JSON."""

from __future__ import annotations

import json

import pytest

import actionframes
from actionframes import cli, robots
from actionframes.model.urdf import parse_urdf


def info(capsys, *args):
    code = cli.main(["info", *args])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def test_info_lists_every_body_with_its_joint_mass_and_shapes(capsys):
    out = info(capsys, "humanoid")
    robot = actionframes.load_robot("humanoid")
    section = out.split("bodies (", 1)[1].split("\nframes:", 1)[0].splitlines()[1:]
    rows = {line.split()[0]: line for line in section if line.startswith("  ")}
    assert list(rows) == robot.body_names
    forearm = rows["l_forearm"].split()
    assert forearm[:4] == ["l_forearm", "l_upper_arm", "l_elbow", "(revolute)"]  # the elbow moves the forearm
    assert "1.000 kg" in rows["l_forearm"] and "capsule r 0.035 l 0.19" in rows["l_forearm"]
    assert "(floating base)" in rows["upper_body"] and rows["upper_body"].count("box") == 2
    assert rows["l_sole"].split()[:4] == ["l_sole", "l_foot", "l_sole_joint", "(fixed)"]
    frames = out.split("frames:", 1)[1].split("\n", 1)[0]
    assert frames.split(", ")[0].strip() == "l_sole (on l_foot)" and "r_hand_tip (on r_hand)" in frames
    assert "l_thigh" not in frames


def test_info_json_has_bodies_and_frames(capsys):
    data = json.loads(info(capsys, "humanoid", "--json"))
    details = {b["name"]: b for b in data["body_details"]}
    links = {link.name: link for link in parse_urdf(robots.get("humanoid").urdf).links}
    assert set(details) == set(links)
    for name, body in details.items():
        assert body["mass"] == pytest.approx(links[name].inertial.mass)
        assert len(body["collisions"]) == len(links[name].collisions)
    thigh = details["l_thigh"]
    assert (thigh["parent"], thigh["joint"], thigh["joint_type"]) == ("l_hip_roll_link", "l_hip_pitch", "revolute")
    assert thigh["collisions"][0]["shape"] == "capsule" and thigh["collisions"][0]["radius"] == 0.055
    assert thigh["collisions"][0]["position"] == pytest.approx([0.0, 0.0, -0.135])
    assert details["upper_body"]["joint"] is None and details["upper_body"]["joint_type"] == "floating base"
    assert {f["name"]: f["parent"] for f in data["frames"]} == {
        "l_sole": "l_foot",
        "r_sole": "r_foot",
        "l_hand_tip": "l_hand",
        "r_hand_tip": "r_hand",
    }


def test_info_of_a_fixed_base_robot_names_its_root(capsys):
    data = json.loads(info(capsys, "planar_arm", "--json"))
    base = data["body_details"][0]
    assert (base["name"], base["parent"], base["joint_type"]) == ("base", None, "root")
    assert [f["name"] for f in data["frames"]] == ["tip"]


def test_info_takes_an_srdf_home_and_floating_base_and_shows_positions_and_feet(capsys):
    """A quadruped of example-robot-data in its SRDF "standing" pose: every body's position at
    home (as our kinematics gives it), the four feet it stands on (point feet)."""
    from real_robots import ROBOTS

    urdf = ROBOTS / "solo_description" / "robots" / "solo12.urdf"
    srdf = ROBOTS / "solo_description" / "srdf" / "solo.srdf"
    out = info(capsys, str(urdf), "--srdf", str(srdf), "--home", "standing", "--floating-base")
    robot = actionframes.load_robot(urdf, floating_base=True, srdf=srdf, home="standing")
    kin = robot.kinematics(robot.q_home)
    rows = out.split("bodies at home (world position [m]):\n", 1)[1].split("\nfeet", 1)[0].splitlines()
    assert [r.split()[0] for r in rows] == robot.body_names
    for r in rows:
        name, *xyz = r.split()
        assert [float(v) for v in xyz] == pytest.approx(kin.position(name), abs=5e-5)
    feet = out.split("feet (the bodies it stands on at home; sole tilt from flat):\n", 1)[1].splitlines()
    assert feet == [f"  {f}  point foot" for f in ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")]
    data = json.loads(info(capsys, str(urdf), "--srdf", str(srdf), "--home", "standing", "--floating-base", "--json"))
    assert [f["name"] for f in data["feet"]] == ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    assert data["home_positions"]["FL_FOOT"] == pytest.approx(kin.position("FL_FOOT"), abs=1e-12)
    assert data["load_warnings"] == [] and "load warnings" not in out
    fixed = info(capsys, str(urdf))
    assert "feet" not in fixed.split("bodies at home", 1)[1]  # a fixed base stands on nothing


def test_info_shows_the_load_warnings(capsys, monkeypatch):
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Warned:
        file: str
        element: str
        message: str

    real = actionframes.load_robot

    def load(*args, **kwargs):
        robot = real(*args, **kwargs)
        robot.load_warnings = (Warned("/x/robot.urdf", "link 'antenna'", "inertia repaired"),)
        return robot

    monkeypatch.setattr(actionframes, "load_robot", load)
    out = info(capsys, "humanoid")
    assert "load warnings (1):\n  robot.urdf, link 'antenna': inertia repaired\n" in out
    data = json.loads(info(capsys, "humanoid", "--json"))
    assert data["load_warnings"] == [
        {"file": "/x/robot.urdf", "element": "link 'antenna'", "message": "inertia repaired"}
    ]


def test_info_home_needs_an_srdf(capsys):
    assert cli.main(["info", "humanoid", "--home", "half_sitting"]) == 2
    assert "give --srdf FILE too" in capsys.readouterr().err
