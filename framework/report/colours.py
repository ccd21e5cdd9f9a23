"""URDF visuals without a colour of their own, drawn in a neutral grey.

PyBullet draws a visual without a material in white, which vanishes against a light floor;
every picture (:mod:`actionframes.report.render`) draws those in ``NEUTRAL_RGBA`` instead.
"""

from __future__ import annotations

from typing import Any

from actionframes.physics._pybullet import pb

NEUTRAL_RGBA = (0.62, 0.63, 0.66, 1.0)


def uncoloured_visuals(urdf_path: Any) -> dict[str, list[bool]]:
    """Per link of a URDF file, per visual in order: True when it has no material that gives
    a colour or a texture (inline, or by the name of a top-level material)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(str(urdf_path)).getroot()

    def coloured(material: Any) -> bool:
        return material is not None and (material.find("color") is not None or material.find("texture") is not None)

    named = {m.get("name"): coloured(m) for m in root.findall("material")}
    out: dict[str, list[bool]] = {}
    for link in root.findall("link"):
        flags = []
        for visual in link.findall("visual"):
            m = visual.find("material")
            flags.append(not (coloured(m) or (m is not None and named.get(m.get("name"), False))))
        out[str(link.get("name"))] = flags
    return out


def neutral_visuals(sim: Any) -> int:
    """Draw the robot's visuals that have no material in ``NEUTRAL_RGBA`` in ``sim`` (those
    PyBullet shows in its default white); returns how many were recoloured."""
    path = getattr(sim.robot, "urdf_path", None)
    if path is None:
        return 0
    flags = uncoloured_visuals(path)
    seen: dict[int, int] = {}
    names = {link: name for name, (uid, link) in sim.links.items() if uid == sim.uid}
    count = 0
    for data in pb.getVisualShapeData(sim.uid, physicsClientId=sim.client):
        link = int(data[1])
        k = seen.get(link, 0)
        seen[link] = k + 1
        bare = flags.get(names.get(link, ""), [])
        if k < len(bare) and bare[k] and tuple(data[7]) == (1.0, 1.0, 1.0, 1.0):
            pb.changeVisualShape(sim.uid, link, shapeIndex=k, rgbaColor=list(NEUTRAL_RGBA), physicsClientId=sim.client)
            count += 1
    return count


__all__ = ["NEUTRAL_RGBA", "neutral_visuals", "uncoloured_visuals"]
