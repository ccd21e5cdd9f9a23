"""Cameras fitted to the scene (checked with PyBullet's own projection) and object colours."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

import actionframes as af
from actionframes.physics import Simulation
from actionframes.report import camera
from actionframes.scenario import definition as scenario


def ndc(points, cam: camera.Camera, aspect: float) -> np.ndarray:
    """Normalised device coordinates (k, 2) of world points, from PyBullet's matrices."""
    c = pb.connect(pb.DIRECT)
    try:
        view = pb.computeViewMatrixFromYawPitchRoll(
            list(cam.target), cam.distance, cam.yaw, cam.pitch, 0.0, 2, physicsClientId=c
        )
        proj = pb.computeProjectionMatrixFOV(cam.fov, aspect, 0.05, 20.0, physicsClientId=c)
    finally:
        pb.disconnect(c)
    m = np.asarray(proj).reshape(4, 4).T @ np.asarray(view).reshape(4, 4).T
    h = np.c_[points, np.ones(len(points))] @ m.T
    return h[:, :2] / h[:, 3:]


def corners(boxes):
    return np.array(
        [
            [(lo, hi)[i & 1][0], (lo, hi)[(i >> 1) & 1][1], (lo, hi)[(i >> 2) & 1][2]]
            for lo, hi in boxes
            for i in range(8)
        ]
    )


@pytest.mark.parametrize(("yaw", "pitch", "aspect"), [(30.0, -12.0, 4 / 3), (0.0, -20.0, 1.0), (90.0, -60.0, 0.6)])
def test_the_fitted_camera_sees_every_box_and_fills_the_picture(yaw, pitch, aspect):
    boxes = [
        (np.array([-0.1, -0.2, 0.0]), np.array([0.1, 0.2, 1.3])),
        (np.array([0.3, -0.3, 0.8]), np.array([0.4, -0.2, 0.9])),
    ]
    cam = camera.fit(boxes, yaw=yaw, pitch=pitch, aspect=aspect, margin=1.1)
    xy = ndc(corners(boxes), cam, aspect)
    assert np.all(np.abs(xy) <= 1.0)
    assert np.abs(xy).max() > 0.85  # no wasted room: the scene reaches near an edge


def test_scenario_camera_keeps_what_the_render_table_gives():
    text = """
[robot]
name = "humanoid"
[render]
distance = 3.5
"""
    sc = scenario.parse(text)
    robot = af.load_robot("humanoid")
    with Simulation(robot) as sim:
        sim.reset(robot.q_home)
        cam = camera.scenario_camera(sim, sc)
        boxes = camera.scene_boxes(sim)
    assert cam.distance == 3.5 and cam.yaw == sc.render.yaw
    low = np.min([b[0] for b in boxes], axis=0)
    high = np.max([b[1] for b in boxes], axis=0)
    assert np.allclose(cam.target, (low + high) / 2)  # the target is fitted
    assert 1.2 < high[2] - low[2] < 1.45  # the humanoid, without the floor


def test_targets_are_green_and_obstacles_purple():
    text = """
[robot]
name = "humanoid"
[[objects]]
name = "ball"
shape = "sphere"
radius = 0.04
position = [0.4, -0.2, 1.0]
[[objects]]
name = "pole"
shape = "box"
size = [0.05, 0.05, 0.5]
position = [0.5, 0.3, 0.25]
[[tasks]]
name = "look"
type = "position"
effector = "ball"
reference = "gaze"
components = "yz"
"""
    sc = scenario.parse(text)
    assert camera.target_objects(sc) == {"ball"}
    built = scenario.build(sc)
    with Simulation(built.robot) as sim:
        camera.colour_objects(sim, sc)
        for name, rgba in (("ball", camera.TARGET_RGBA), ("pole", camera.OBSTACLE_RGBA)):
            uid, link = sim.links[name]
            (shape,) = pb.getVisualShapeData(uid, physicsClientId=sim.client)
            assert shape[7] == pytest.approx(rgba), name
