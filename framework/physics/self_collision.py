"""Which pairs of a robot's links must not collide in the simulation, and why.

PyBullet's ``URDF_USE_SELF_COLLISION`` excludes parent–child pairs only. Real descriptions
overlap elsewhere: a link fixed to the pelvis of the Unitree G1 overlaps both hip pitch
links by 1.3 mm at the standing pose, and those two contacts alone make it fall (docs/design.md
§11). The excluded pairs, each with its reason (MoveIt's words where they exist):

``Adjacent``
    two links whose rigid bodies are joined by a joint, across links without shapes (the
    dummy links of multi-axis joints).
``Rigid``
    two links fixed to the same body (chains of fixed joints).
``SRDF: <reason>``
    the robot's ``collision_exclusions`` (an SRDF's ``disable_collisions``: "Adjacent",
    "Never", "Default", ...).
``Default``
    two links already overlapping at the start pose.

Pairs are sorted name pairs ``(a, b)`` with ``a < b``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

ADJACENT = "Adjacent"
RIGID = "Rigid"
DEFAULT = "Default"


#: Two links overlapping deeper than this [m] somewhere in their joints' ranges are reported.
RANGE_DEPTH = 0.005
#: Values per joint of the scanned ranges (both ends included).
RANGE_SAMPLES = 7


@dataclass(frozen=True)
class RangeOverlap:
    """Two links whose collision shapes overlap within their joints' ranges (the other
    joints at the start pose).

    Attributes:
        links: the sorted pair of link names.
        depth: the deepest overlap found [m].
        at: (joint name, value [rad or m]) of the two joints where it is deepest.
    """

    links: tuple[str, str]
    depth: float
    at: tuple[tuple[str, float], ...]

    def __str__(self) -> str:
        where = ", ".join(f"{j} = {v:.3g}" for j, v in self.at)
        a, b = self.links
        return (
            f"the collision shapes of {a!r} and {b!r} overlap by up to {self.depth * 1000:.0f} mm within their "
            f"joints' ranges (deepest at {where}): the collisions check fails wherever a motion goes there; if "
            f"the parts cannot touch there, the shapes are coarser than the parts (the description's; an SRDF "
            f'<disable_collisions link1="{a}" link2="{b}" reason="User"/> excludes the pair)'
        )


def pair(a: str, b: str) -> tuple[str, str]:
    """The sorted pair of two names."""
    return (a, b) if a <= b else (b, a)


def structural_exclusions(
    parent: Mapping[int, int], fixed: Mapping[int, bool], shaped: Iterable[int], names: Mapping[int, str]
) -> dict[tuple[str, str], str]:
    """The ``Adjacent`` and ``Rigid`` pairs of a tree of links.

    Args:
        parent: link index → parent link index (the root is −1, its parent −2).
        fixed: link index → whether the joint above it is fixed (the root: False).
        shaped: the links with collision shapes.
        names: link index → name.
    """
    shaped = set(shaped)

    def group(j: int) -> int:  # the first link of j's rigid body
        while j >= 0 and fixed.get(j, False):
            j = parent[j]
        return j

    members: dict[int, list[int]] = {}
    for j in sorted(shaped):
        members.setdefault(group(j), []).append(j)
    out: dict[tuple[str, str], str] = {}
    for g, links in members.items():
        for i, a in enumerate(links):
            for b in links[i + 1 :]:
                out[pair(names[a], names[b])] = RIGID
        up = parent.get(g, -2)
        while up >= -1:
            above = group(up)
            if above in members:
                for a in links:
                    for b in members[above]:
                        out.setdefault(pair(names[a], names[b]), ADJACENT)
                break
            up = parent.get(above, -2)
    return out


def sibling_pairs(
    parent: Mapping[int, int],
    fixed: Mapping[int, bool],
    shaped: Iterable[int],
    excluded: Iterable[tuple[str, str]],
    names: Mapping[int, str],
) -> list[tuple[int, int, int, int]]:
    """The pairs of shaped links on two rigid bodies that hang by one movable joint each from
    the same rigid body (two hips on a pelvis, a hip and the lap belt), not excluded: what
    moves them apart is those two joints alone, so their ranges can be scanned.

    Returns:
        (link a, link b, joint of a's body, joint of b's body) in PyBullet link indices
        (a joint's index is that of the link below it).
    """
    excluded = set(excluded)

    def group(j: int) -> int:
        while j >= 0 and fixed.get(j, False):
            j = parent[j]
        return j

    by_group: dict[int, list[int]] = {}
    for j in sorted(shaped):
        by_group.setdefault(group(j), []).append(j)
    hanging: dict[int, list[int]] = {}  # rigid body → the movable bodies (their first link) hanging from it
    for g in by_group:
        if g >= 0:
            hanging.setdefault(group(parent[g]), []).append(g)
    out = []
    for children in hanging.values():
        for i, ga in enumerate(children):
            for gb in children[i + 1 :]:
                for a in by_group[ga]:
                    for b in by_group[gb]:
                        if pair(names[a], names[b]) not in excluded:
                            out.append((a, b, ga, gb))
    return out


def listed_exclusions(
    exclusions: Mapping[tuple[str, str], str], shaped_names: Iterable[str]
) -> dict[tuple[str, str], str]:
    """The robot's own exclusions (an SRDF's) between links that have shapes."""
    shaped_names = set(shaped_names)
    return {
        pair(a, b): f"SRDF: {reason}"
        for (a, b), reason in exclusions.items()
        if a in shaped_names and b in shaped_names and a != b
    }


__all__ = [
    "structural_exclusions",
    "listed_exclusions",
    "sibling_pairs",
    "RangeOverlap",
    "RANGE_DEPTH",
    "RANGE_SAMPLES",
    "pair",
    "ADJACENT",
    "RIGID",
    "DEFAULT",
]
