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

ADJACENT = "Adjacent"
RIGID = "Rigid"
DEFAULT = "Default"


def pair(a: str, b: str) -> tuple[str, str]:
    """The sorted pair of two names."""
    return (a, b) if a <= b else (b, a)


def structural_exclusions(parent: Mapping[int, int], fixed: Mapping[int, bool], shaped: Iterable[int],
                          names: Mapping[int, str]) -> dict[tuple[str, str], str]:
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
            for b in links[i + 1:]:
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


def listed_exclusions(exclusions: Mapping[tuple[str, str], str],
                      shaped_names: Iterable[str]) -> dict[tuple[str, str], str]:
    """The robot's own exclusions (an SRDF's) between links that have shapes."""
    shaped_names = set(shaped_names)
    return {pair(a, b): f"SRDF: {reason}" for (a, b), reason in exclusions.items()
            if a in shaped_names and b in shaped_names and a != b}


__all__ = ["structural_exclusions", "listed_exclusions", "pair", "ADJACENT", "RIGID", "DEFAULT"]
