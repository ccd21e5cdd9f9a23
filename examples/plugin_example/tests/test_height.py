"""Tests of the ``height`` plugin, with the conformance helpers actionframes ships."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes
from actionframes import registry
from actionframes.plugin_api import ParameterError, UnknownNameError
from actionframes.testing import check_plugin_class, check_task_jacobian
from actionframes_example import HeightTask


@pytest.fixture(scope="module")
def robot():
    return actionframes.load_robot("humanoid")


def test_class_fulfils_the_plugin_contract():
    report = check_plugin_class(HeightTask, registry.TASKS)
    assert report.passed


@pytest.mark.parametrize(
    "body, point", [("head", (0.05, 0.0, 0.08)), ("l_hand_tip", (0.0, 0.0, 0.0)), ("r_sole", (0.1, -0.03, 0.0))]
)
def test_jacobian_matches_finite_differences(robot, body, point):
    report = check_task_jacobian(HeightTask(robot, body=body, point=point), robot, configurations=5, seed=1)
    assert report.passed and report.entries == 5 * int(np.sum(robot.controlled))


def test_value_is_the_world_height_of_the_point(robot):
    task = HeightTask(robot, body="head", point=(0.0, 0.0, 0.1))
    kin = robot.kinematics(robot.q_home)
    z = kin.position("head")[2] + kin.rotation("head")[2] @ np.array([0.0, 0.0, 0.1])
    np.testing.assert_allclose(task.value(kin), [z], atol=1e-12)
    assert 0.9 < z < 1.6  # the head of a ~1.3 m humanoid standing on the floor


@pytest.mark.parametrize("reference", ["l_sole", "support", {"frame": "body", "body": "r_hand", "rpy": (0.3, 0.2, 0)}])
def test_any_frame_as_reference(robot, reference):
    task = HeightTask(robot, body="head", point=(0.05, 0.0, 0.08), reference=reference)
    report = check_task_jacobian(task, robot, configurations=3, seed=2)
    assert report.passed
    # the value: the point's z coordinate in the frame's axes, relative to its origin
    kin = robot.kinematics(robot.random_configuration(3))
    frame = task.reference.pose(kin)
    z = (frame.R.T @ (kin.position("head", (0.05, 0.0, 0.08)) - frame.p))[2]
    np.testing.assert_allclose(task.value(kin), [z], atol=1e-12)


def test_found_by_name_through_the_registry():
    assert registry.load_task("height") is HeightTask
    (record,) = [r for r in registry.find(registry.TASKS) if r.name == "height"]
    assert (record.distribution, record.target) == ("actionframes-example", "actionframes_example.height:HeightTask")


def test_constructor_validates_its_parameters(robot):
    with pytest.raises(UnknownNameError, match=r"unknown body 'haed'.*did you mean 'head'"):
        HeightTask(robot, body="haed")
    with pytest.raises(ParameterError, match=r"HeightTask: point must be 3 finite numbers \[m\], got \(0, 1\)"):
        HeightTask(robot, body="head", point=(0, 1))
    with pytest.raises(ParameterError, match="weight must be > 0"):
        HeightTask(robot, body="head", weight=0.0)
    task = HeightTask(robot, body="head", target=1.25)
    assert task.target.tolist() == [1.25] and task.dim == 1
    assert repr(task) == "HeightTask(body='head', point=(0.0, 0.0, 0.0))"
    assert "reference=BodyFrame('l_sole')" in repr(HeightTask(robot, body="head", reference="l_sole"))
    with pytest.raises(
        UnknownNameError, match=r"unknown frame 'suport' for parameter 'reference' of HeightTask.*support"
    ):
        HeightTask(robot, body="head", reference="suport")
