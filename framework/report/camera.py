"""Cameras that frame a scenario's action, and colours that tell targets from obstacles.

A scenario's ``[render]`` table may give the camera's ``distance`` and ``target``; whatever
it leaves out is fitted to the scene when the first picture is taken: the robot and the
objects (their collision boxes in PyBullet) fill the picture seen from ``yaw`` and
``pitch``. The camera then stays put for the run, so an animation does not jump.

Objects named by a task (a target to reach, a ball to look at, a held box) are drawn
green, every other object (an obstacle) purple: the robot's own colours are red (left),
blue (right), yellow (head) and grey. A URDF visual without a material (no colour of its own
nor a named one with a colour or texture) is drawn in a neutral grey (``NEUTRAL_RGBA``), not
in PyBullet's default white, which vanishes against a light floor.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from actionframes.physics._pybullet import pb
from actionframes.report.colours import NEUTRAL_RGBA, neutral_visuals, uncoloured_visuals

TARGET_RGBA = (0.15, 0.75, 0.3, 1.0)
OBSTACLE_RGBA = (0.55, 0.3, 0.75, 1.0)
FOV = 50.0  # vertical field of view [deg]


@dataclass(frozen=True)
class Camera:
    """A PyBullet camera: the point looked at ``target`` [m], ``distance`` from it [m],
    ``yaw`` and ``pitch`` [deg] (PyBullet's debug-camera angles) and vertical ``fov`` [deg]."""

    target: tuple[float, float, float]
    distance: float
    yaw: float
    pitch: float
    fov: float = FOV


def _axes(yaw: float, pitch: float) -> NDArray[np.float64]:
    """Rows: the camera's right, up and backward axes in the world, (3, 3)."""
    client = pb.connect(pb.DIRECT)
    try:
        view = pb.computeViewMatrixFromYawPitchRoll([0.0, 0.0, 0.0], 1.0, yaw, pitch, 0.0, 2, physicsClientId=client)
    finally:
        pb.disconnect(client)
    return np.asarray(view, dtype=float).reshape(4, 4).T[:3, :3]  # OpenGL matrices are column-major


def fit(
    boxes: Iterable[tuple[NDArray[np.float64], NDArray[np.float64]]],
    *,
    yaw: float,
    pitch: float,
    aspect: float,
    fov: float = FOV,
    margin: float = 1.12,
) -> Camera:
    """The camera from ``yaw``/``pitch`` that just sees every box, with some room around.

    Args:
        boxes: axis-aligned boxes as (low, high) corners [m], each (3,).
        aspect: picture width / height.
        margin: scale of the fitted extent (1: the boxes touch the picture's edges).
    """
    corners = np.array(
        [
            [lo[0] if i & 1 else hi[0], lo[1] if i & 2 else hi[1], lo[2] if i & 4 else hi[2]]
            for lo, hi in boxes
            for i in range(8)
        ],
        dtype=float,
    )
    if corners.size == 0:
        return Camera((0.0, 0.0, 0.5), 2.0, yaw, pitch, fov)
    centre = (corners.min(axis=0) + corners.max(axis=0)) / 2.0
    right, up, back = _axes(yaw, pitch) @ (corners - centre).T
    tan_v = math.tan(math.radians(fov) / 2.0)
    tan_h = tan_v * aspect
    # A corner at (x, y) across and z towards the camera is in view when |x| ≤ tan_h (d − z).
    needed = np.maximum(margin * np.abs(right) / tan_h, margin * np.abs(up) / tan_v) + back
    distance = max(float(needed.max()), float(back.max()) + 0.1, 0.2)
    return Camera(tuple(float(c) for c in centre), distance, yaw, pitch, fov)  # type: ignore[arg-type]


def scene_boxes(sim: Any) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Collision boxes of the robot's links and of the objects in a Simulation (no floor)."""
    boxes = []
    for name, (uid, link) in sim.links.items():
        if not sim.robot.body(name).collisions:  # a named frame or a link without shapes
            continue
        low, high = pb.getAABB(uid, link, physicsClientId=sim.client)
        boxes.append((np.asarray(low, dtype=float), np.asarray(high, dtype=float)))
    return boxes


def scenario_camera(sim: Any, scenario: Any) -> Camera:
    """The camera of a scenario's ``[render]`` table, fitting what the table leaves out."""
    spec = scenario.render
    given: Mapping[str, Any] = scenario.data.get("render", {}) or {}
    if "distance" in given and "target" in given:
        return Camera(tuple(spec.target), spec.distance, spec.yaw, spec.pitch)
    fitted = fit(scene_boxes(sim), yaw=spec.yaw, pitch=spec.pitch, aspect=spec.width / spec.height)
    return Camera(
        tuple(spec.target) if "target" in given else fitted.target,
        spec.distance if "distance" in given else fitted.distance,
        spec.yaw,
        spec.pitch,
    )


_CAMERAS: weakref.WeakKeyDictionary[Any, Camera] = weakref.WeakKeyDictionary()


def scenario_picture(sim: Any, scenario: Any) -> NDArray[np.uint8]:
    """A picture of ``sim`` as the scenario's ``[render]`` table asks, (height, width, 3) uint8.

    The camera is fitted at the first picture of a simulation and kept for the later ones;
    objects are coloured as targets and obstacles.
    """
    from actionframes.report import render  # PIL, only when a picture is taken

    camera = _CAMERAS.get(sim)
    if camera is None:
        colour_objects(sim, scenario)
        camera = _CAMERAS[sim] = scenario_camera(sim, scenario)
    spec = scenario.render
    return render.snapshot(
        sim,
        width=spec.width,
        height=spec.height,
        distance=camera.distance,
        yaw=camera.yaw,
        pitch=camera.pitch,
        target=camera.target,
        fov=camera.fov,
    )


def _strings(value: Any) -> Iterable[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, Mapping):
        for v in value.values():
            yield from _strings(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _strings(v)


def target_objects(scenario: Any) -> set[str]:
    """Names of the scenario's objects that a task names (targets), the others are obstacles."""
    named = {s for task in scenario.tasks for s in _strings(dict(task.params))}
    return {obj.name for obj in scenario.objects if obj.name in named}


def colour_objects(sim: Any, scenario: Any) -> None:
    """Draw the scenario's target objects green and its obstacles purple in ``sim``."""
    targets = target_objects(scenario)
    for obj in scenario.objects:
        if obj.name not in sim.links:
            continue
        uid, link = sim.links[obj.name]
        rgba = TARGET_RGBA if obj.name in targets else OBSTACLE_RGBA
        pb.changeVisualShape(uid, link, rgbaColor=list(rgba), physicsClientId=sim.client)


__all__ = [
    "Camera",
    "fit",
    "scenario_picture",
    "scene_boxes",
    "scenario_camera",
    "target_objects",
    "colour_objects",
    "TARGET_RGBA",
    "OBSTACLE_RGBA",
    "NEUTRAL_RGBA",
    "FOV",
    "neutral_visuals",
    "uncoloured_visuals",
]
