"""A capsule written as a cylinder and two spheres is read back as one Capsule."""

from __future__ import annotations

import numpy as np
import pytest

from actionframes.model.capsules import merge_capsules
from actionframes.model.geometry import Box, Capsule, Collision, Cylinder, Sphere
from actionframes.model.urdf import parse_urdf_string
from actionframes.spatial import rpy_to_matrix

R = rpy_to_matrix(np.array([0.3, -1.1, 0.7]))
P = np.array([0.1, -0.2, 0.3])
AXIS = R[:, 2]


def triple(radius=0.05, length=0.4, cap_radius=None, offset=0.0):
    cap = radius if cap_radius is None else cap_radius
    return [
        Collision(Sphere(cap), np.eye(3), P - (length / 2 + offset) * AXIS),
        Collision(Cylinder(radius, length), R, P),
        Collision(Sphere(cap), np.eye(3), P + length / 2 * AXIS),
    ]


def test_a_tilted_cylinder_with_its_caps_becomes_one_capsule_in_its_place():
    box = Collision(Box((0.1, 0.1, 0.1)))
    merged = merge_capsules([box, *triple()])
    assert len(merged) == 2 and merged[0] is box
    capsule = merged[1]
    assert capsule.shape == Capsule(0.05, 0.4)
    assert np.array_equal(capsule.R, R) and np.array_equal(capsule.p, P)


@pytest.mark.parametrize(
    "shapes",
    [
        triple(cap_radius=0.06),  # caps wider than the cylinder: not a capsule
        triple(offset=1e-4),  # a cap off the axis end
        triple()[1:],  # one cap only
    ],
)
def test_anything_else_is_kept_as_it_is(shapes):
    assert merge_capsules(shapes) == tuple(shapes)


def test_two_capsules_in_one_link_each_take_their_own_caps():
    other = [Collision(c.shape, c.R, c.p + [1.0, 0.0, 0.0]) for c in triple(radius=0.02)]
    merged = merge_capsules(triple() + other)
    assert [c.shape for c in merged] == [Capsule(0.05, 0.4), Capsule(0.02, 0.4)]


def test_a_spare_sphere_stays():
    spare = Collision(Sphere(0.05), np.eye(3), P)
    merged = merge_capsules([*triple(), spare])
    assert [c.shape for c in merged] == [Capsule(0.05, 0.4), Sphere(0.05)]


def test_the_urdf_loader_merges_printed_capsules():
    text = """<robot name="r"><link name="a">
      <collision><origin xyz="0.2 0 0" rpy="0 1.5707963267949 0"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision>
      <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
      <collision><origin xyz="0.4 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
    </link></robot>"""
    (collision,) = parse_urdf_string(text).links[0].collisions
    assert collision.shape == Capsule(0.03, 0.4)
