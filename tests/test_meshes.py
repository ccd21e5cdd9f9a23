"""Mesh files read as their authors meant: COLLADA's up axis and unit; PyBullet's copies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from real_robots import ROBOTS

from actionframes import Robot, URDFError
from actionframes.model.geometry import Mesh
from actionframes.model.meshes import UP_AXIS_ROTATIONS, collada_frame, convex_hull, file_vertices
from actionframes.physics.mesh_files import collision_file, is_binary_stl, visual_file

ICUB_URDF = ROBOTS / "icub_description" / "robots" / "icub.urdf"


def _dae(tmp_path, name: str, asset: str):
    """A 1 × 2 × 3 box spanning [0, 1] × [0, 2] × [0, 3] as COLLADA with the given <asset>."""
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    box.apply_translation((0.5, 1.0, 1.5))
    text = trimesh.exchange.dae.export_collada(box).decode()
    start, end = text.index("<asset>"), text.index("</asset>") + len("</asset>")
    path = tmp_path / name
    path.write_text(text[:start] + f"<asset>{asset}</asset>" + text[end:])
    return path


@pytest.mark.parametrize(
    "up, unit, low, high",
    [
        ("Z_UP", "1", (0, 0, 0), (1, 2, 3)),
        ("Y_UP", "1", (0, -3, 0), (1, 0, 2)),  # (x, y, z) → (x, −z, y)
        ("X_UP", "1", (-2, -3, 0), (0, 0, 1)),  # (x, y, z) → (−y, −z, x)
        ("Z_UP", "0.001", (0, 0, 0), (1e-3, 2e-3, 3e-3)),  # millimetres
        ("Y_UP", "0.01", (0, -3e-2, 0), (1e-2, 0, 2e-2)),
    ],
)
def test_collada_up_axis_and_unit_are_applied(tmp_path, up, unit, low, high):
    path = _dae(tmp_path, f"box_{up}_{unit}.dae", f"<unit meter='{unit}' name='u'/><up_axis>{up}</up_axis>")
    v = file_vertices(path)
    assert np.allclose(v.min(0), low, atol=1e-12) and np.allclose(v.max(0), high, atol=1e-12)
    hull = convex_hull(Mesh(str(path), (2.0, 1.0, 1.0))).vertices  # the URDF scale comes after
    assert np.allclose(hull.max(0) - hull.min(0), (np.array(high) - low) * (2, 1, 1), atol=1e-12)


def test_collada_conventions_default_and_bad_values(tmp_path):
    R, unit = collada_frame(_dae(tmp_path, "bare.dae", ""))  # the format's defaults: Y up, metres
    assert np.array_equal(R, UP_AXIS_ROTATIONS["Y_UP"]) and unit == 1.0
    for R in UP_AXIS_ROTATIONS.values():
        assert np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    with pytest.raises(URDFError, match=r"unknown <up_axis> 'W_UP' \(valid: Z_UP, Y_UP, X_UP\)"):
        collada_frame(_dae(tmp_path, "w.dae", "<up_axis>W_UP</up_axis>"))
    with pytest.raises(URDFError, match=r"<unit meter='-1'> must be a finite number > 0"):
        collada_frame(_dae(tmp_path, "neg.dae", "<unit meter='-1'/>"))


def test_pybullet_gets_binary_stl_of_what_we_read(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTIONFRAMES_CACHE", str(tmp_path / "cache"))
    path = _dae(tmp_path, "y.dae", "<unit meter='0.5'/><up_axis>Y_UP</up_axis>")
    out = collision_file(str(path))
    assert is_binary_stl(Path(out)) and str(tmp_path / "cache") in out
    stl = trimesh.load(out, force="mesh")
    assert np.allclose(stl.bounds, [file_vertices(path).min(0), file_vertices(path).max(0)], atol=1e-6)
    assert collision_file(str(path)) == out  # cached
    leftovers = [p.name for p in (tmp_path / "cache").rglob("*") if p.name.endswith(".tmp")]
    assert not leftovers  # written under a temporary name, then renamed
    shown = visual_file(str(path))
    assert shown != str(path) and np.allclose(trimesh.load(shown, force="mesh").bounds, stl.bounds, atol=1e-6)
    z_up = _dae(tmp_path, "z.dae", "<unit meter='1'/><up_axis>Z_UP</up_axis>")
    assert visual_file(str(z_up)) == str(z_up)  # nothing to turn: PyBullet reads it with its colours
    binary = tmp_path / "b.stl"
    trimesh.creation.box((1, 1, 1)).export(binary)
    assert collision_file(str(binary)) == str(binary)


def _segment_distance(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(x - (a + t * (b - a))))


@pytest.mark.real_robot
def test_icub_limbs_lie_along_their_bones():
    # the child-size humanoid's Y_UP meshes: read raw, the thigh sits 134 mm off the segment
    # from the hip to the knee, the shank 84 mm off the knee-ankle one; turned, 8 and 15 mm
    robot = Robot.from_urdf(ICUB_URDF)
    kin = robot.kinematics(robot.q_home)
    for limb, child, bound in (("l_upper_leg", "l_lower_leg", 0.012), ("l_lower_leg", "l_ankle_1", 0.02)):
        body = robot.body(limb)
        (col,) = [c for c in body.collisions if isinstance(c.shape, Mesh)]
        vertices = convex_hull(col.shape).vertices @ col.R.T + col.p
        centroid = kin.rotation(limb) @ trimesh.convex.convex_hull(vertices).center_mass + kin.position(limb)
        distance = _segment_distance(centroid, kin.position(limb), kin.position(child))
        assert distance < bound, f"{limb}: centroid {distance * 1e3:.0f} mm from its bone"
