"""actionframes: whole-body motion control of redundant robots in action-oriented
frames of reference (after Gienger, Goerick, Körner 2010).

Start with :func:`load_robot`, then ``robot.kinematics(q)``; a :class:`Controller` with
tasks and criteria loaded by name (:func:`load_task`, :func:`load_criterion`,
:func:`load_frame`). Plugin authors subclass :class:`Task`, :class:`Criterion` or
:class:`Frame` and build on :class:`RelativeKinematics` (see docs/plugin_guide.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from actionframes.errors import (
    ActionFramesError,
    ConfigurationError,
    LoadWarning,
    ParameterError,
    PluginError,
    ScenarioError,
    UnknownNameError,
    URDFError,
)
from actionframes.model.kinematics import Kinematics
from actionframes.model.robot import Body, Joint, Robot

__version__ = "0.1.0"

# Imported on first use (PEP 562), so that ``import actionframes`` stays light and the
# plugin modules, which import from actionframes, never meet a half-initialised package.
_LAZY = {
    "Controller": "control.controller",
    "load_task": "registry",
    "load_criterion": "registry",
    "load_frame": "registry",
    "Task": "descriptors.task",
    "Criterion": "descriptors.criterion",
    "Frame": "descriptors.frame",
    "RelativeKinematics": "descriptors.relative",
    "resolve_frame": "descriptors.frame_resolver",
    "Box": "model.geometry",
    "Sphere": "model.geometry",
    "Cylinder": "model.geometry",
    "Capsule": "model.geometry",
    "Mesh": "model.geometry",
    "ConvexMesh": "model.geometry",
    "Collision": "model.geometry",
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'actionframes' has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


def load_robot(
    name_or_path: str | Path,
    *,
    floating_base: bool | None = None,
    base_pose: Sequence[float] | None = None,
    srdf: str | Path | None = None,
    home: Mapping[str, float] | str | None = None,
    package_dirs: Sequence[str | Path] = (),
) -> Robot:
    """Load a shipped robot by name (see ``actionframes.robots.names()``) or a URDF file.

    A floating robot stands on the floor z = 0 at its home pose, base level, unless
    ``base_pose`` is given (see :meth:`Robot.from_urdf`).

    Args:
        name_or_path: a shipped robot's name, or the path of a URDF file.
        floating_base: override whether the root floats (default: the shipped robot's
            setting; False for a plain URDF file).
        base_pose: root placement (x, y, z [m], roll, pitch, yaw [rad]).
        srdf: an SRDF file: named home poses and the link pairs excluded from collision checks.
        home: joint name → home value [rad or m] (for a shipped robot: overriding its home),
            or the name of a group_state of ``srdf`` (e.g. "half_sitting").
        package_dirs: folders searched first for ``package://`` meshes.

    Raises:
        UnknownNameError: neither a shipped name nor an existing file (lists the names).
        URDFError: the file is malformed.
        ParameterError: a malformed option (floating_base not a bool, a bad base_pose, home,
            srdf or package_dirs).
    """
    import numpy as np

    from actionframes import robots

    if floating_base is not None and not isinstance(floating_base, (bool, np.bool_)):
        # bool("false") is True: a string here would silently float the robot
        raise ParameterError(f"load_robot: floating_base must be True, False or None, got {floating_base!r}")
    options: dict[str, Any] = dict(base_pose=base_pose, srdf=srdf, package_dirs=package_dirs)
    name = str(name_or_path)
    if name in robots.names():
        desc = robots.get(name)
        floating = desc.floating_base if floating_base is None else floating_base
        if base_pose is None and not floating:  # welded where the registry puts it
            options["base_pose"] = (*desc.base_pose.xyz, *desc.base_pose.rpy)
        if home is None or isinstance(home, Mapping):
            home = {**desc.home, **(home or {})}
        return Robot.from_urdf(desc.urdf, floating_base=floating, home=home, name=desc.name, **options)
    path = Path(name_or_path)
    if path.suffix.lower() == ".urdf" or path.exists():
        return Robot.from_urdf(path, floating_base=bool(floating_base), home=home, **options)
    raise UnknownNameError("robot", name, robots.names(), where="the shipped robots (or give a path to a .urdf file)")


__all__ = [
    "load_robot",
    "Controller",
    "load_task",
    "load_criterion",
    "load_frame",
    "Task",
    "Criterion",
    "Frame",
    "RelativeKinematics",
    "resolve_frame",
    "Box",
    "Sphere",
    "Cylinder",
    "Capsule",
    "Mesh",
    "ConvexMesh",
    "Collision",
    "Robot",
    "Body",
    "Joint",
    "Kinematics",
    "ActionFramesError",
    "ConfigurationError",
    "LoadWarning",
    "ParameterError",
    "PluginError",
    "ScenarioError",
    "UnknownNameError",
    "URDFError",
    "__version__",
]
