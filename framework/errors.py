"""The exception family: every error the library raises derives from ActionFramesError."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class ActionFramesError(Exception):
    """Root of every error raised by actionframes."""


def suggest(name: object, choices: Iterable[str]) -> str:
    """A hint for a misspelt name: the close matches, and all choices when few."""
    choices = sorted(choices)
    text = ""
    close = difflib.get_close_matches(str(name), choices, n=5, cutoff=0.5)
    if close:
        text += f"; did you mean {', '.join(map(repr, close))}?"
    if len(choices) <= 12:
        text += f" (valid: {', '.join(choices) or 'none'})"
    elif not close:
        text += f" ({len(choices)} valid names, e.g. {', '.join(choices[:8])}, ...)"
    return text


class URDFError(ActionFramesError):
    """A URDF file is missing, malformed or describes an inconsistent tree."""


class UnknownNameError(ActionFramesError, KeyError):
    """A body, joint, robot, plugin or other named thing does not exist.

    The message lists the closest valid names (or all of them when the list is short).
    """

    def __init__(self, kind: str, name: object, choices: Iterable[str], where: str = ""):
        self.kind = kind
        self.name = name
        self.choices = sorted(choices)
        place = f" in {where}" if where else ""
        super().__init__(f"unknown {kind} {name!r}{place}{suggest(name, self.choices)}")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class ParameterError(ActionFramesError, ValueError):
    """A parameter (of a task, frame, criterion, solver, ...) has an invalid value."""


class ConfigurationError(ParameterError):
    """A joint vector q (or q̇) has the wrong shape or holds non-finite values."""


class PluginError(ActionFramesError):
    """A plugin cannot be found, imported, or does not fulfil its contract."""


class ScenarioError(ActionFramesError):
    """A scenario file is malformed; the message names the file, table and key."""


class LoadWarning(UserWarning):
    """Something in a robot description was not used as written, and what was done instead.

    The robot loads all the same (what Pinocchio builds, we build): an unphysical inertia
    kept for the kinematics, a missing visual mesh left out, an SRDF entry naming a link or
    joint the URDF lacks skipped. Collected on ``Robot.load_warnings``.

    Attributes:
        file: the description file (URDF or SRDF) it concerns.
        element: the link, joint or entry at fault, e.g. ``"link 'sensor_mount_link'"``.
        message: what is wrong and what was done.
    """

    def __init__(self, file: object, element: str, message: str):
        self.file = str(file)
        self.element = element
        self.message = message
        super().__init__(f"{self.file}: {element}: {message}")

    def __reduce__(self):  # picklable (process pools, multiprocessing) with its three fields
        return (type(self), (self.file, self.element, self.message))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, LoadWarning) and (self.file, self.element, self.message) == (
            other.file,
            other.element,
            other.message,
        )

    def __hash__(self) -> int:
        return hash((self.file, self.element, self.message))


__all__ = [
    "ActionFramesError",
    "suggest",
    "URDFError",
    "UnknownNameError",
    "ParameterError",
    "ConfigurationError",
    "PluginError",
    "ScenarioError",
    "LoadWarning",
]
