"""Naming a reference frame in a task parameter: :func:`resolve_frame`.

A task's ``reference`` (or ``expressed_in``) may be

- ``"world"`` (or None where that is the default): the inertial frame;
- a body name, e.g. ``"head"``, ``"r_hand"``, an object ``"ball"``: that body's frame;
- the name of a registered frame plugin (group ``actionframes.frames``) that needs no
  parameters, e.g. ``"support"``, ``"gaze"``, ``"com"``;
- a mapping ``{"frame": "<plugin name>", **parameters}``, e.g.
  ``{"frame": "body", "body": "head", "position": [0.05, 0, 0]}`` (scenario files);
- a :class:`~actionframes.descriptors.frame.Frame` instance built on the same robot.

Part of the plugin API (docs/plugin_guide.md, "Naming frames"): a third-party task that
resolves its frame parameters with it accepts every frame a built-in accepts.

Body names come before plugin names, so a robot body called like a plugin wins.
Frames named by a string are shared by the tasks of a robot that name them, so a
derived frame (the support frame) is evaluated once per tick.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from actionframes.descriptors.frame import Frame
from actionframes.errors import ParameterError, UnknownNameError, suggest

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot

# (id(robot), name) → frame, while some task holds it. A live entry keeps its frame, and
# the frame its robot, alive, so the id cannot be reused meanwhile.
_shared: weakref.WeakValueDictionary[tuple[int, str], Frame] = weakref.WeakValueDictionary()


def frame_plugin_names() -> tuple[str, ...]:
    """Names of the registered frame plugins (metadata only)."""
    from actionframes import registry

    return registry.available(registry.FRAMES)


def _load(name: str) -> type:
    from actionframes import registry

    return registry.load(registry.FRAMES, name)


def world(robot: Robot) -> Frame:
    """The (shared) world frame of ``robot``."""
    return resolve_frame(robot, "world")


def resolve_frame(robot: Robot, spec: Any, *, parameter: str = "reference", owner: str = "task") -> Frame:
    """The frame named by ``spec`` (see the module docstring) on ``robot``.

    Args:
        robot: the kinematic tree.
        spec: None or ``"world"``, a body name, a registered frame name, a mapping with a
            ``"frame"`` key and parameters, or a Frame.
        parameter: the parameter being resolved, for messages (``"reference"``, ...).
        owner: who asks, for messages (e.g. ``"PositionTask"``).

    Raises:
        UnknownNameError: an unknown name; the message lists the frame plugins and the
            closest body names.
        ParameterError: a Frame of another robot, a plugin that needs parameters, a
            malformed mapping or a value of the wrong type.
    """
    if spec is None:
        spec = "world"
    if isinstance(spec, Frame):
        if spec.robot is not robot:
            raise ParameterError(
                f"{owner}: parameter {parameter!r}: {spec!r} is a frame of robot "
                f"{getattr(spec.robot, 'name', '?')!r}, not of {robot.name!r}"
            )
        return spec
    if isinstance(spec, str):
        key = (id(robot), spec)
        frame = _shared.get(key)
        if frame is None or frame.robot is not robot:
            frame = _from_name(robot, spec, parameter, owner)
            _shared[key] = frame
        return frame
    if isinstance(spec, Mapping):
        params = dict(spec)
        name = params.pop("frame", None)
        if not isinstance(name, str):
            raise ParameterError(
                f"{owner}: parameter {parameter!r}: a frame given as a table needs a "
                f"'frame' key naming the frame plugin ({', '.join(frame_plugin_names())}), "
                f"got {spec!r}"
            )
        cls = _load(name)
        try:
            return cls(robot, **params)
        except TypeError as exc:
            raise ParameterError(f"{owner}: parameter {parameter!r}: frame {name!r}: {exc}") from exc
    raise ParameterError(
        f"{owner}: parameter {parameter!r} must name a frame ('world', a body name, "
        f"a frame plugin) or be a Frame, got {type(spec).__name__} {spec!r}"
    )


def _from_name(robot: Robot, name: str, parameter: str, owner: str) -> Frame:
    if name == "world":
        return _load("world")(robot)
    if name in robot.tree.body_by_name:
        return _load("body")(robot, body=name)
    plugins = frame_plugin_names()
    if name in plugins:
        cls = _load(name)
        try:
            return cls(robot)
        except TypeError as exc:
            raise ParameterError(
                f"{owner}: parameter {parameter!r}: frame plugin {name!r} needs parameters ({exc}); "
                f"give a table such as {{frame = {name!r}, ...}} or a Frame instance"
            ) from exc
    err = UnknownNameError("frame", name, [], where=f"parameter {parameter!r} of {owner}")
    bodies = suggest(name, robot.tree.body_by_name)
    err.args = (
        f"unknown frame {name!r} for parameter {parameter!r} of {owner}: give 'world', a frame "
        f"plugin ({', '.join(p for p in plugins if p != 'world')}) or a body of robot "
        f"{robot.name!r}{bodies}",
    )
    raise err


__all__ = ["resolve_frame", "frame_plugin_names", "world"]
