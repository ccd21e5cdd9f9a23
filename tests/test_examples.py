"""The paper's experiments (examples/): each claim as a measured quantity, and the physics check.

Every scenario runs once (module fixtures) with PyBullet; ``examples/claims.py`` reads the
figures out of the run, the same ones ``examples/make_pictures.py`` prints for the README.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from actionframes import cli
from actionframes.scenario import definition as scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
sys.path.insert(0, str(EXAMPLES))

import claims  # noqa: E402
import fig3_effector_frame_invariance as fig3  # noqa: E402


@pytest.fixture(scope="module")
def runs():
    cache = {}

    def get(name):
        if name not in cache:
            result = claims.run(name)
            cache[name] = (result, claims.verdicts(result), claims.MEASURES[name](result))
        return cache[name]

    return get


def all_pass(verdicts):
    failed = {n: v.failures for n, v in verdicts.items() if not v.passed}
    assert not failed, failed
    assert set(verdicts) == {"balance", "collisions", "tracking", "goals"}


# -- Fig. 3 ----------------------------------------------------------------------------------------
def test_fig3_effector_frame_values_realise_different_poses():
    r = fig3.run()
    assert r.object_null_dim == 0  # (x y α) in the object frame: every pose its own values
    assert r.effector_null_dim == 1  # (x y) in the effector frame: the relative pose is free
    assert r.effector_spread < 1e-4 and r.effector_error < 1e-4  # the same task values in every run ...
    assert r.pose_spread > 1.0  # ... in different poses,
    obj = np.array([run.object[-1] for run in r.runs])
    for i in range(len(obj)):  # whose object-frame values all differ
        for j in range(i):
            assert np.linalg.norm(obj[i, :2] - obj[j, :2]) > 0.05 or abs(obj[i, 2] - obj[j, 2]) > 0.3
    assert r.object_position_spread > 0.1 and r.object_angle_spread > 1.0


# -- Fig. 5 and tracking ---------------------------------------------------------------------------
def test_fig5_gaze_by_the_object_in_head_coordinates(runs):
    _, verdicts, f = runs("fig5_gaze_head_centred.toml")
    all_pass(verdicts)
    assert f["on_axis"] < 1e-3 and f["on_axis_physics"] < 5e-3  # the ball on the gaze axis [m]
    assert abs(f["x_free"] - f["x_start"]) > 1e-3  # x is not held: the null space moved it ...
    assert f["near_error"] < 1e-3 and f["far_error"] < 1e-3  # ... and then it is controlled
    assert f["x_near"] < f["x_free"] - 0.05 and f["x_far"] > f["x_free"] + 0.1


def test_the_gaze_follows_a_moving_ball(runs):
    _, verdicts, f = runs("gaze_tracking_moving_ball.toml")
    all_pass(verdicts)
    assert f["peak"] < 0.015  # within 15 mm of the gaze axis while the ball moves at 0.21 m/s
    assert f["mean"] < 0.006
    assert f["after"] < 1e-3 and f["on_axis_physics"] < 5e-3
    assert f["distance_max"] - f["distance_min"] > 0.01  # the distance along the gaze is free


# -- Fig. 6 ------------------------------------------------------------------------------------------
def test_fig6_the_hand_stays_on_the_gaze_axis_as_the_head_pans(runs):
    _, verdicts, f = runs("fig6_hand_in_head_frame.toml")
    all_pass(verdicts)
    assert f["on_axis"] < 1e-3 and f["on_axis_physics"] < 5e-3
    assert f["pan_right"] == pytest.approx(-1.0, abs=0.01) and f["pan_left"] == pytest.approx(0.3, abs=0.01)
    distances = [f["distance_free"], f["distance_right"], f["distance_left"]]
    assert max(distances) - min(distances) > 0.1  # the free distance is used


# -- Fig. 7 ------------------------------------------------------------------------------------------
def test_fig7_the_reach_in_the_hands_frame_stays_clear(runs):
    _, verdicts, f = runs("fig7_reach_effector_frame.toml")
    all_pass(verdicts)
    assert f["hand_distance"] > 0.005 and f["forearm_distance"] > 0.005  # [m], measured in PyBullet
    assert f["contacts"] == []
    assert f["bend"] > 0.02  # linear in the hand frame, bent in the world
    assert f["reach_error"] < 0.01


def test_fig7_the_reach_in_the_targets_frame_collides(runs):
    _, verdicts, f = runs("fig7_reach_object_frame.toml")
    assert not verdicts["collisions"].passed
    assert verdicts["goals"].figures["failed_tasks"] == ["reach"]  # the pole stops the hand short of the can
    assert ("obstacle", "r_hand") in f["contacts"]  # the physics check reports the contact
    assert f["hand_distance"] <= 0.0
    assert f["bend"] < 0.002  # a straight line in Cartesian coordinates
    assert verdicts["tracking"].passed
    assert not f["fell"]  # the push against the fixed pole tips the robot back, not over,
    assert f["balance_failed_at"] is None or f["balance_failed_at"] >= f["first_contact"]  # and only after it


def test_fig7_the_two_reaches_differ_only_in_the_reach_task():
    a, b = (claims.load(n).data for n in ("fig7_reach_effector_frame.toml", "fig7_reach_object_frame.toml"))
    assert {k: v for k, v in a.items() if k != "tasks"} == {k: v for k, v in b.items() if k != "tasks"}
    ta, tb = ({t["name"]: t for t in d["tasks"]} for d in (a, b))
    assert set(ta) == set(tb)
    assert [n for n in ta if ta[n] != tb[n]] == ["reach"]
    assert ta["reach"]["trajectory"] == tb["reach"]["trajectory"] == "attractor"


# -- bimanual ----------------------------------------------------------------------------------------
def test_bimanual_grasp_through_both_arms(runs):
    result, verdicts, f = runs("bimanual_grasp_held_object.toml")
    all_pass(verdicts)
    assert f["grasp_error"] < 1e-3 and f["fingers_error"] < 1e-2 and f["grasp_error_physics"] < 5e-3
    assert f["left_moved"] > 0.02 and f["right_moved"] > 0.2  # both arms did the grasp
    built = scenario.build(result.scenario)  # the task's Jacobian spans both arms' joints
    robot, task = built.robot, built.tasks["grasp"][0]
    J = task.jacobian(robot.kinematics(built.q0))
    for side in ("l", "r"):
        cols = [robot.joint_index(n) for n in robot.joint_names if n.startswith(f"{side}_shoulder")]
        assert np.abs(J[:, cols]).max() > 0.05


# -- the files ---------------------------------------------------------------------------------------
def test_examples_run_from_the_command_line(tmp_path, capsys):
    report = tmp_path / "r.json"
    assert cli.main(["run", str(EXAMPLES / "bimanual_grasp_held_object.toml"), "--report", str(report)]) == 0
    assert json.loads(report.read_text())["passed"] is True
    assert cli.main(["run", str(EXAMPLES / "fig7_reach_object_frame.toml")]) == 1  # the expected collision
    assert "obstacle" in capsys.readouterr().out


def test_the_readme_lists_every_example_and_its_pictures():
    text = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    for name in (*claims.SCENARIOS, "fig3_effector_frame_invariance.py"):
        assert f"`{name}`" in text, name
    pictures = re.findall(r"\]\((pictures/[^)]+\.png)\)", text)
    assert pictures
    for p in pictures:
        path = EXAMPLES / p
        assert path.is_file(), p
        assert path.stat().st_size <= 150_000, (p, path.stat().st_size)
    assert "python examples/make_pictures.py" in text


def test_the_path_overlay_projects_the_camera_target_to_the_image_centre():
    import make_pictures

    spec = claims.load("fig7_reach_effector_frame.toml").render
    px = make_pictures.project(np.array([spec.target]), spec, spec.width, spec.height)
    np.testing.assert_allclose(px[0], (spec.width / 2, spec.height / 2), atol=1e-6)


# -- a quadruped ------------------------------------------------------------------------------------
SOLO = EXAMPLES / "solo12_crouch_and_shift.toml"
SOLO_FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]


def test_a_quadruped_crouches_and_shifts_on_its_four_feet():
    """Solo-12: four point feet held, the trunk 3 cm down and the COM 2 cm forward then 1 cm
    back over the support frame between the four feet (offset targets); every check passes."""
    from actionframes.run import runner

    result = runner.run(scenario.load(SOLO))
    all_pass({v.name: v for v in result.verdicts})
    balance = result.verdicts[0].figures
    assert balance["feet"] == SOLO_FEET and balance["planted"] == SOLO_FEET and balance["min_cop_margin"] > 0.1
    tasks = result.report["tasks"]
    assert (
        tasks["trunk_height"]["max_error"] == pytest.approx(0.03, abs=1e-3)
        and tasks["trunk_height"]["final_error"] < 1e-3
    )  # it crouched 3 cm
    assert tasks["balance"]["max_error"] > 0.019 and tasks["balance"]["final_error"] < 1e-3
    base_z = np.array(result.report["series"]["balance"]["base_height"])  # in physics
    assert base_z[0] - base_z.min() == pytest.approx(0.03, abs=2e-3)


def test_the_quadruped_with_its_motors_off_fails_balance():
    from actionframes.run import runner

    text = SOLO.read_text().replace("physics_rate = 1000", "physics_rate = 1000\nmotors = false")
    result = runner.run(scenario.parse(text.replace("duration = 3.0", "duration = 2.0"), path=str(SOLO)))
    balance = result.verdicts[0]
    assert balance.name == "balance" and not balance.passed and not result.passed
    assert balance.figures["max_height_drop"] > 0.05 or balance.figures["fell"]
