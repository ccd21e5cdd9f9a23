"""SRDF files (MoveIt's semantic robot description), read with the standard library.

Two things are kept: the named poses (``<group_state>``, e.g. Talos's "half_sitting") and
the link pairs that never need collision checking (``<disable_collisions>``, with their
reason: Adjacent, Default, Never, User, ...). Groups, end effectors and the rest are left
out: nothing here uses them.

A group_state's floating root (a ``<virtual_joint type="floating">``, or ``root_joint``,
Pinocchio's name for it) has the value ``x y z qx qy qz qw``: the root link's position [m]
and orientation quaternion in the world.
"""

from __future__ import annotations

import dataclasses
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from actionframes.errors import LoadWarning, ParameterError, URDFError, suggest
from actionframes.model.urdf import read_xml

#: The floating root's name when the SRDF declares no virtual joint (Pinocchio's default).
ROOT_JOINT = "root_joint"


@dataclass(frozen=True)
class RootPose:
    """The floating root's value in a group_state.

    Attributes:
        position: root link origin in the world [m], (3,).
        quaternion: its orientation (x, y, z, w), unit, (4,).
    """

    position: NDArray[np.float64]
    quaternion: NDArray[np.float64]


@dataclass(frozen=True)
class GroupState:
    """A named pose: joint name → value [rad or m], and the floating root's pose if given."""

    name: str
    group: str
    joints: Mapping[str, float]
    root: RootPose | None = None


@dataclass(frozen=True)
class SRDFModel:
    """A parsed SRDF.

    Attributes:
        path: the file.
        group_states: name → :class:`GroupState`, in file order.
        collision_exclusions: (link, link) sorted alphabetically → reason.
        floating_joints: names of the floating virtual joints (``root_joint`` when none is declared).
    """

    path: Path
    group_states: Mapping[str, GroupState] = field(default_factory=dict)
    collision_exclusions: Mapping[tuple[str, str], str] = field(default_factory=dict)
    floating_joints: tuple[str, ...] = (ROOT_JOINT,)

    def group_state(self, name: str) -> GroupState:
        """The group_state called ``name``.

        Raises:
            URDFError: there is none; the message names the file and lists the valid ones.
        """
        try:
            return self.group_states[name]
        except KeyError:
            raise URDFError(f"{self.path}: no group_state {name!r}{suggest(name, self.group_states)}") from None

    def check_names(self, links: Iterable[str], joints: Iterable[str], fixed: Iterable[str] = ()) -> None:
        """Refuse link and joint names the URDF does not have.

        Args:
            links: the URDF's link names; joints: its movable joint names; fixed: its fixed ones.

        Raises:
            URDFError: naming the SRDF file, the element and the unknown name, with suggestions.
        """
        links, joints, fixed = set(links), set(joints), set(fixed)
        for (a, b), _ in self.collision_exclusions.items():
            for link in (a, b):
                if link not in links:
                    raise URDFError(
                        f"{self.path}: <disable_collisions> {a!r}-{b!r}: unknown link {link!r}{suggest(link, links)}"
                    )
        for state in self.group_states.values():
            for joint in state.joints:
                if joint in fixed:
                    raise URDFError(
                        f"{self.path}: group_state {state.name!r}: joint {joint!r} is fixed in the URDF "
                        f"and takes no value"
                    )
                if joint not in joints:
                    raise URDFError(
                        f"{self.path}: group_state {state.name!r}: unknown joint {joint!r}"
                        f"{suggest(joint, joints | set(self.floating_joints))}"
                    )

    def usable(
        self,
        links: Iterable[str],
        joints: Iterable[str],
        fixed: Iterable[str] = (),
        mimic: Mapping[str, str] | None = None,
    ) -> tuple[SRDFModel, tuple[LoadWarning, ...]]:
        """The SRDF without the entries naming links or joints the URDF lacks, and a warning
        for each entry left out (Pinocchio and MoveIt skip them the same way).

        Args:
            links: the URDF's link names; joints: its movable joint names; fixed: its fixed
                ones; mimic: its mimic joints → the joint each follows (their values are
                kept: the loader makes them independent dofs, as Pinocchio does by default).

        Returns:
            The filtered model, and one :class:`~actionframes.errors.LoadWarning` per
            skipped ``disable_collisions`` entry, group_state joint value, and kept mimic value.
        """
        links, joints, fixed = set(links), set(joints), set(fixed)
        mimic = dict(mimic or {})
        found: list[LoadWarning] = []
        exclusions = {}
        for (a, b), reason in self.collision_exclusions.items():
            unknown = [link for link in (a, b) if link not in links]
            if unknown:
                found.append(
                    LoadWarning(
                        self.path,
                        f"<disable_collisions> {a!r}-{b!r}",
                        f"unknown link {unknown[0]!r}{suggest(unknown[0], links)}; entry skipped",
                    )
                )
            else:
                exclusions[(a, b)] = reason
        states = {}
        for state in self.group_states.values():
            values = {}
            for joint, value in state.joints.items():
                where = f"group_state {state.name!r} joint {joint!r}"
                if joint in fixed:
                    found.append(
                        LoadWarning(
                            self.path, where, "the joint is fixed in the URDF and takes no value; value skipped"
                        )
                    )
                elif joint not in joints:
                    found.append(
                        LoadWarning(
                            self.path,
                            where,
                            f"unknown joint{suggest(joint, joints | set(self.floating_joints))}; value skipped",
                        )
                    )
                else:
                    if joint in mimic:
                        found.append(
                            LoadWarning(
                                self.path,
                                where,
                                f"the joint mimics {mimic[joint]!r} in the URDF; "
                                "value kept (the loader makes it an independent dof)",
                            )
                        )
                    values[joint] = value
            states[state.name] = dataclasses.replace(state, joints=values)
        return dataclasses.replace(self, group_states=states, collision_exclusions=exclusions), tuple(found)


def _values(text: str | None, where: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in (text or "").split())
    except ValueError:
        raise URDFError(f"{where}: value must be numbers, got {text!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise URDFError(f"{where}: value must be finite numbers, got {text!r}")
    return values


def _group_state(el: ET.Element, path: Path, floating: tuple[str, ...]) -> GroupState:
    name = el.get("name")
    if not name:
        raise URDFError(f"{path}: a <group_state> has no name")
    joints: dict[str, float] = {}
    root = None
    for jel in el.findall("joint"):
        joint = jel.get("name")
        where = f"{path}: group_state {name!r} joint {joint!r}"
        if not joint:
            raise URDFError(f"{path}: group_state {name!r}: a <joint> has no name")
        values = _values(jel.get("value"), where)
        if joint in floating:
            if len(values) != 7:
                raise URDFError(f"{where}: a floating root's value is 7 numbers (x y z qx qy qz qw), got {len(values)}")
            quaternion = np.array(values[3:])
            norm = float(np.linalg.norm(quaternion))
            if abs(norm - 1.0) > 1e-3:
                raise URDFError(f"{where}: the quaternion {values[3:]} is not unit (norm {norm:.6g})")
            root = RootPose(np.array(values[:3]), quaternion / norm)
        elif len(values) != 1:
            raise URDFError(f"{where}: a joint's value is one number, got {len(values)}")
        else:
            joints[joint] = values[0]
    return GroupState(name, el.get("group", ""), joints, root)


def parse_srdf(source: str | Path) -> SRDFModel:
    """Parse an SRDF file.

    Raises:
        ParameterError: ``source`` is not a path.
        URDFError: the file is missing or malformed; the message names the file and element.
    """
    if not isinstance(source, (str, os.PathLike)):
        raise ParameterError(f"srdf must be the path of an SRDF file, got {type(source).__name__} {source!r}")
    path = Path(source)
    root = read_xml(path, "SRDF")
    if root.tag != "robot":
        raise URDFError(f"{path}: the root element is <{root.tag}>, expected <robot>")
    declared = tuple(el.get("name", "") for el in root.findall("virtual_joint") if el.get("type") == "floating")
    floating = declared or (ROOT_JOINT,)
    states: dict[str, GroupState] = {}
    for el in root.findall("group_state"):
        state = _group_state(el, path, floating)
        if state.name in states:
            raise URDFError(f"{path}: group_state {state.name!r} is defined twice")
        states[state.name] = state
    exclusions: dict[tuple[str, str], str] = {}
    for el in root.findall("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if not a or not b:
            raise URDFError(f"{path}: a <disable_collisions> lacks link1 or link2")
        exclusions[(a, b) if a <= b else (b, a)] = el.get("reason", "")
    return SRDFModel(path, states, exclusions, floating)


__all__ = ["SRDFModel", "GroupState", "RootPose", "parse_srdf", "ROOT_JOINT"]
