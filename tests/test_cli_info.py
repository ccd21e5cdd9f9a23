"""``actionframes info ROBOT``: bodies with their joints, masses and shapes; named frames; JSON."""

from __future__ import annotations

import json

import pytest

import actionframes
from actionframes import cli, robots
from actionframes.urdf import parse_urdf


def info(capsys, *args):
    code = cli.main(["info", *args])
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


def test_info_lists_every_body_with_its_joint_mass_and_shapes(capsys):
    out = info(capsys, "humanoid")
    robot = actionframes.load_robot("humanoid")
    section = out.split("bodies (", 1)[1].splitlines()[1:]
    rows = {line.split()[0]: line for line in section if line.startswith("  ")}
    assert list(rows) == robot.body_names
    forearm = rows["l_forearm"].split()
    assert forearm[:4] == ["l_forearm", "l_upper_arm", "l_elbow", "(revolute)"]  # the elbow moves the forearm
    assert "1.000 kg" in rows["l_forearm"] and "capsule r 0.035 l 0.19" in rows["l_forearm"]
    assert "(floating base)" in rows["upper_body"] and rows["upper_body"].count("box") == 2
    assert rows["l_sole"].split()[:4] == ["l_sole", "l_foot", "l_sole_joint", "(fixed)"]
    frames = out.split("frames:", 1)[1]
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
        "l_sole": "l_foot", "r_sole": "r_foot", "l_hand_tip": "l_hand", "r_hand_tip": "r_hand"}


def test_info_of_a_fixed_base_robot_names_its_root(capsys):
    data = json.loads(info(capsys, "planar_arm", "--json"))
    base = data["body_details"][0]
    assert (base["name"], base["parent"], base["joint_type"]) == ("base", None, "root")
    assert [f["name"] for f in data["frames"]] == ["tip"]
