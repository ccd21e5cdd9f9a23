"""Headless pictures: TinyRenderer snapshots, PNG files and text labels (Pillow)."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest
from PIL import Image

import actionframes as af
from actionframes.errors import ParameterError
from actionframes.physics import Simulation
from actionframes.report import render


def test_png_round_trip_and_format(tmp_path):
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, size=(7, 5, 3), dtype=np.uint8)
    path = render.write_png(tmp_path / "x.png", image)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    assert (width, height) == (5, 7)
    (length,) = struct.unpack(">I", data[8:12])
    assert zlib.crc32(data[12 : 16 + length]) == struct.unpack(">I", data[16 + length : 20 + length])[0]
    assert np.array_equal(render.read_png(path), image)
    with Image.open(path) as independent:  # Pillow's decoder agrees
        assert np.array_equal(np.asarray(independent.convert("RGB")), image)
    grey = image[:, :, 0]
    assert np.array_equal(render.read_png(render.write_png(tmp_path / "g.png", grey)), grey)
    with pytest.raises(ParameterError):
        render.png_bytes(image.astype(float))


def test_read_png_names_a_file_that_is_not_a_png(tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"GIF89a not really")
    with pytest.raises(ParameterError, match="bad.png"):
        render.read_png(bad)
    gif = tmp_path / "frame.png"
    Image.new("RGB", (4, 4)).save(gif, format="GIF")
    with pytest.raises(ParameterError, match="not a PNG file"):
        render.read_png(gif)


def test_label_draws_coloured_text_in_the_chosen_corner():
    image = np.full((80, 200, 3), 128, dtype=np.uint8)
    out = render.label(image, ["t = 1.00 s", [("ok", (0, 160, 0)), (" FAIL", (220, 0, 0))]], corner="bottom-left")
    assert out.shape == image.shape and np.array_equal(image, np.full((80, 200, 3), 128))  # a copy
    changed = np.any(out != 128, axis=2)
    rows, cols = np.nonzero(changed)
    assert rows.min() > 30 and cols.max() < 120  # the box sits bottom-left, not top-right
    red = (out[:, :, 0] > 150) & (out[:, :, 1] < 80) & (out[:, :, 2] < 80)
    green = (out[:, :, 1] > 110) & (out[:, :, 0] < 80) & (out[:, :, 2] < 80)
    assert red.sum() > 5 and green.sum() > 5
    with pytest.raises(ParameterError, match="top-left"):
        render.label(image, ["x"], corner="middle")


def test_snapshot_shows_the_robot_and_strips_join_frames():
    robot = af.load_robot("humanoid")
    with Simulation(robot) as sim:
        sim.reset(robot.q_home)
        image = render.snapshot(sim, width=96, height=72)
        assert image.shape == (72, 96, 3) and image.dtype == np.uint8
        empty = render.snapshot(sim, width=96, height=72, target=(0.0, 0.0, 5.0), pitch=60.0)
    assert np.abs(image.astype(int) - empty.astype(int)).sum() > 0  # the robot is in the picture
    joined = render.strip([image, image, image], gap=4)
    assert joined.shape == (72, 3 * 96 + 8, 3)
    assert np.all(joined[:, 96:100] == 255)


TWO_BOXES = """<robot name="boxes">
  <material name="red"><color rgba="0.9 0.1 0.1 1"/></material>
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial>
    <visual><origin xyz="0 -0.3 0.2"/><geometry><box size="0.3 0.3 0.3"/></geometry><material name="red"/></visual>
    <visual><origin xyz="0 0.3 0.2"/><geometry><box size="0.3 0.3 0.3"/></geometry></visual>
    <visual><origin xyz="0 0.9 0.2"/><geometry><box size="0.3 0.3 0.3"/></geometry>
      <material name="own"><color rgba="1 1 1 1"/></material></visual>
  </link>
</robot>"""


def test_visuals_without_a_material_are_drawn_grey(tmp_path):
    """The visual without a material turns neutral grey; the red one (a named material) and
    the explicitly white one keep their colours (pixels of the three boxes, seen from the
    front: red, grey, white shaded)."""
    from actionframes.report.camera import uncoloured_visuals

    path = tmp_path / "boxes.urdf"
    path.write_text(TWO_BOXES)
    assert uncoloured_visuals(path) == {"base": [False, True, False]}
    robot = af.load_robot(path)
    with Simulation(robot) as sim:
        sim.reset(robot.q_home)
        image = render.snapshot(sim, width=240, height=120, distance=2.5, yaw=90.0, pitch=0.0, target=(0, 0.3, 0.2))
    red, bare, white = (image[56:61, x - 2 : x + 3].reshape(-1, 3).mean(axis=0) for x in (88, 120, 152))
    assert red[0] > 120 and red[1] < 60 and red[2] < 60, red
    assert np.ptp(bare) < 25 and 90 < bare.mean() < white.mean() - 20, (bare, white)  # grey, darker than white
    assert np.ptp(white) < 10, white
