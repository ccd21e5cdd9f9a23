"""Signed distances and closest points against PyBullet's getClosestPoints and by geometry."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from actionframes.collision import distance as D
from actionframes.errors import ParameterError, UnknownNameError
from actionframes.model.geometry import Box, Capsule, Collision, Cylinder, Mesh, Sphere
from actionframes.spatial import matrix_to_quaternion


# ---------------------------------------------------------------------------------------
# independent geometry: signed distance of a world point to a shape (negative inside)
# ---------------------------------------------------------------------------------------
def shape_sdf(t, dims, R, c, x):
    y = R.T @ (np.asarray(x) - c)
    if t == D.SPHERE:
        return np.linalg.norm(y) - dims[0]
    if t == D.CAPSULE:
        z = np.clip(y[2], -dims[1], dims[1])
        return np.linalg.norm(y - [0, 0, z]) - dims[0]
    if t == D.BOX:
        q = np.abs(y) - np.asarray(dims)
        return np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0)
    if t == D.CYLINDER:
        q = np.array([np.hypot(y[0], y[1]) - dims[0], abs(y[2]) - dims[1]])
        return np.linalg.norm(np.maximum(q, 0)) + min(q.max(), 0.0)
    raise AssertionError(t)


def random_dims(rng, t):
    if t == D.SPHERE:
        return (rng.uniform(0.02, 0.15), 0.0, 0.0)
    if t == D.CAPSULE:
        return (rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.2), 0.0)
    if t == D.BOX:
        return tuple(rng.uniform(0.02, 0.2, 3))
    return (rng.uniform(0.03, 0.15), rng.uniform(0.03, 0.2), 0.0)


def random_pairs(seed, n, kinds):
    """n random pairs of the given (type_a, type_b) kinds, in random poses around the origin."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        ta, tb = kinds[i % len(kinds)]
        Ra, Rb = Rotation.random(2, random_state=int(rng.integers(1 << 31))).as_matrix()
        out.append(
            (
                ta,
                random_dims(rng, ta),
                Ra,
                rng.uniform(-0.05, 0.05, 3),
                tb,
                random_dims(rng, tb),
                Rb,
                rng.uniform(-0.3, 0.3, 3),
            )
        )
    return out


def as_shape(t, dims):
    """The geometry record of a shape code and its dims."""
    if t == D.SPHERE:
        return Sphere(dims[0])
    if t == D.CAPSULE:
        return Capsule(dims[0], 2 * dims[1])
    if t == D.BOX:
        return Box(tuple(2 * np.asarray(dims)))
    return Cylinder(dims[0], 2 * dims[1])


def batch(pairs):
    cols = list(zip(*pairs))
    return D.closest_points_batch(*[np.array(c) for c in cols])


class Bullet:
    """Each primitive as a static multibody in a DIRECT client, collision margin 0."""

    def __init__(self):
        self.client = pb.connect(pb.DIRECT)

    def body(self, t, dims):
        c = self.client
        if t == D.SPHERE:
            s = pb.createCollisionShape(pb.GEOM_SPHERE, radius=dims[0], physicsClientId=c)
        elif t == D.CAPSULE:
            s = pb.createCollisionShape(pb.GEOM_CAPSULE, radius=dims[0], height=2 * dims[1], physicsClientId=c)
        elif t == D.BOX:
            s = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(dims), physicsClientId=c)
        else:
            s = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=dims[0], height=2 * dims[1], physicsClientId=c)
        b = pb.createMultiBody(0, s, physicsClientId=c)
        # the default margin (1 mm) rounds the edges of boxes: compare with the exact shapes
        pb.changeDynamics(b, -1, collisionMargin=0.0, physicsClientId=c)
        return b

    def place(self, b, R, p):
        pb.resetBasePositionAndOrientation(b, list(p), matrix_to_quaternion(R).tolist(), physicsClientId=self.client)

    def closest(self, pair):
        ta, da, Ra, pa, tb, db, Rb, pb_ = pair
        A, B = self.body(ta, da), self.body(tb, db)
        self.place(A, Ra, pa)
        self.place(B, Rb, pb_)
        res = pb.getClosestPoints(A, B, 10.0, physicsClientId=self.client)
        pb.removeBody(A, physicsClientId=self.client)
        pb.removeBody(B, physicsClientId=self.client)
        best = min(res, key=lambda r: r[8])
        return best[8], np.array(best[5]), np.array(best[6]), -np.array(best[7]), len(res)

    def close(self):
        pb.disconnect(self.client)


@pytest.fixture(scope="module")
def bullet():
    b = Bullet()
    yield b
    b.close()


POLY_KINDS = [(a, b) for a in (D.SPHERE, D.CAPSULE, D.BOX) for b in (D.SPHERE, D.CAPSULE, D.BOX)]


def test_against_pybullet_on_random_pairs(bullet):
    """≥ 200 random sphere/capsule/box pairs, separated and penetrating: the distance to 1e-6,
    every point on its shape's surface, and the points PyBullet finds (unique for poses in
    general position)."""
    pairs = random_pairs(0, 360, POLY_KINDS)
    ours = batch(pairs)
    counts = {"separated": 0, "penetrating": 0}
    for k, pair in enumerate(pairs):
        ta, da, Ra, pa, tb, db, Rb, pb_ = pair
        d = ours.distances[k]
        counts["penetrating" if d < 0 else "separated"] += 1
        bd, bxa, bxb, bn, nres = bullet.closest(pair)
        assert abs(d - bd) < 1e-6, (k, pair, d, bd)
        assert abs(shape_sdf(ta, da, Ra, pa, ours.points_a[k])) < 1e-9
        assert abs(shape_sdf(tb, db, Rb, pb_, ours.points_b[k])) < 1e-9
        np.testing.assert_allclose(ours.points_b[k], ours.points_a[k] + d * ours.normals[k], atol=1e-12)
        assert abs(np.linalg.norm(ours.normals[k]) - 1) < 1e-12
        if nres == 1:  # PyBullet's box-box penetration reports a contact manifold: several points
            np.testing.assert_allclose(ours.points_a[k], bxa, atol=1e-6, err_msg=str(k))
            np.testing.assert_allclose(ours.points_b[k], bxb, atol=1e-6, err_msg=str(k))
            if abs(d) > 1e-6:
                np.testing.assert_allclose(ours.normals[k], bn, atol=1e-5, err_msg=str(k))
    assert counts["separated"] >= 100 and counts["penetrating"] >= 60, counts


def test_cylinder_against_sphere(bullet):
    """Cylinder/sphere: exact closed form. PyBullet runs GJK/EPA on the cylinder (accurate
    to ~1e-5 only), so compare with it loosely and with the exact surface test tightly."""
    pairs = random_pairs(1, 120, [(D.CYLINDER, D.SPHERE), (D.SPHERE, D.CYLINDER)])
    ours = batch(pairs)
    assert 10 < np.sum(ours.distances < 0) < 110
    for k, pair in enumerate(pairs):
        ta, da, Ra, pa, tb, db, Rb, pb_ = pair
        bd = bullet.closest(pair)[0]
        assert abs(ours.distances[k] - bd) < 5e-5
        assert abs(shape_sdf(ta, da, Ra, pa, ours.points_a[k])) < 1e-9
        assert abs(shape_sdf(tb, db, Rb, pb_, ours.points_b[k])) < 1e-9
        # the sphere's centre is at |d| + r from the cylinder along the normal
        sph = 1 if tb == D.SPHERE else 0
        c_s = pair[3 + 4 * sph]
        cyl = 4 * (1 - sph)
        assert (
            abs(
                shape_sdf(D.CYLINDER, pair[cyl + 1], pair[cyl + 2], pair[cyl + 3], c_s)
                - (ours.distances[k] + pair[4 * sph + 1][0])
            )
            < 1e-9
        )


def test_swapping_the_shapes_mirrors_the_result():
    pairs = random_pairs(2, 90, POLY_KINDS)
    ab = batch(pairs)
    ba = batch([p[4:] + p[:4] for p in pairs])
    np.testing.assert_allclose(ab.distances, ba.distances, atol=1e-12)
    unique = np.abs(ab.distances) > 1e-9
    np.testing.assert_allclose(ab.points_a[unique], ba.points_b[unique], atol=1e-9)
    np.testing.assert_allclose(ab.normals[unique], -ba.normals[unique], atol=1e-9)


def test_distance_derivative_is_the_normal():
    """Moving b by ε·v changes d by ε·n·v (paper eq. 10–11), separated and penetrating."""
    pairs = random_pairs(3, 90, POLY_KINDS)
    base = batch(pairs)
    rng = np.random.default_rng(3)
    eps = 1e-7
    for k, pair in enumerate(pairs):
        v = rng.normal(size=3)
        plus = batch([pair[:7] + (pair[7] + eps * v,)]).distances[0]
        minus = batch([pair[:7] + (pair[7] - eps * v,)]).distances[0]
        assert abs((plus - minus) / (2 * eps) - base.normals[k] @ v) < 1e-5, k


@settings(max_examples=500, deadline=None)
@given(
    ta=st.sampled_from([D.SPHERE, D.CAPSULE, D.BOX]),
    tb=st.sampled_from([D.SPHERE, D.CAPSULE, D.BOX]),
    seed=st.integers(0, 2**31 - 1),
    aligned=st.booleans(),
    offset=st.sampled_from(["random", "zero", "axis"]),
)
def test_degenerate_poses_give_consistent_results(ta, tb, seed, aligned, offset):
    """Aligned axes, coincident centres, offsets along an axis: always finite, points on the
    surfaces, a unit normal and p_b = p_a + d·n."""
    rng = np.random.default_rng(seed)
    Ra = np.eye(3) if aligned else Rotation.random(random_state=seed).as_matrix()
    Rb = Ra if aligned else Rotation.random(random_state=seed + 1).as_matrix()
    pa = np.zeros(3)
    pb_ = {"random": rng.uniform(-0.3, 0.3, 3), "zero": np.zeros(3), "axis": Ra[:, 2] * rng.uniform(-0.4, 0.4)}[offset]
    da, db = random_dims(rng, ta), random_dims(rng, tb)
    r = batch([(ta, da, Ra, pa, tb, db, Rb, pb_)])
    d, xa, xb, n = r.distances[0], r.points_a[0], r.points_b[0], r.normals[0]
    assert np.isfinite(d) and np.all(np.isfinite(xa)) and np.all(np.isfinite(xb))
    assert abs(np.linalg.norm(n) - 1) < 1e-9
    np.testing.assert_allclose(xb, xa + d * n, atol=1e-9)
    assert abs(shape_sdf(ta, da, Ra, pa, xa)) < 1e-9 and abs(shape_sdf(tb, db, Rb, pb_, xb)) < 1e-9
    if aligned and ta == tb == D.BOX:  # known answer (PyBullet underestimates deep aligned overlaps)
        c = np.abs(Ra.T @ pb_)
        gap = c - np.asarray(da) - np.asarray(db)
        expected = np.linalg.norm(np.maximum(gap, 0)) if np.any(gap > 0) else gap.max()
        assert d == pytest.approx(expected, abs=1e-12)


def test_special_configurations():
    I = np.eye(3)
    o = np.zeros(3)
    # concentric spheres: depth r1 + r2, a unit normal, points on the surfaces
    r = D.closest_points(Sphere(0.1), (I, o), Sphere(0.2), (I, o))
    assert r.distance == pytest.approx(-0.3)
    assert np.linalg.norm(r.normal) == pytest.approx(1.0)
    assert np.linalg.norm(r.point_a) == pytest.approx(0.1) and np.linalg.norm(r.point_b) == pytest.approx(0.2)
    # crossing capsule axes: depth r1 + r2 along the common normal of the axes
    Rx = Rotation.from_euler("y", 90, degrees=True).as_matrix()
    r = D.closest_points(Capsule(0.05, 0.4), (I, o), Capsule(0.03, 0.4), (Rx, o))
    assert r.distance == pytest.approx(-0.08)
    assert abs(r.normal[1]) == pytest.approx(1.0)
    # parallel capsules side by side: the middle of the overlap
    r = D.closest_points(Capsule(0.05, 0.4), (I, o), Capsule(0.05, 0.4), (I, np.array([0.3, 0, 0.1])))
    assert r.distance == pytest.approx(0.2)
    assert r.point_a[2] == pytest.approx(0.05)
    # a point deep inside a box leaves through the nearest face
    r = D.closest_points(Box((0.4, 0.2, 1.0)), (I, o), Sphere(0.01), (I, np.array([0.15, 0.02, 0.1])))
    assert r.distance == pytest.approx(-(0.05 + 0.01))
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-12)
    # a box inside a box (no edges crossing)
    r = D.closest_points(Box((1.0, 1.0, 1.0)), (I, o), Box((0.1, 0.1, 0.1)), (I, np.array([0.3, 0.0, 0.0])))
    assert r.distance == pytest.approx(-(0.5 - 0.3 + 0.05))
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-12)
    # a Collision is taken with its offset in the body frame
    c = Collision(Sphere(0.1), p=np.array([0.0, 0.0, 0.5]))
    r = D.closest_points(c, (I, o), Sphere(0.1), (I, np.array([0.0, 0.0, 1.0])))
    assert r.distance == pytest.approx(0.3)


def test_cylinder_pairs_without_closed_form_go_through_gjk(bullet):
    """Cylinder against box, capsule and cylinder (GJK/EPA on the support functions):
    PyBullet's GJK/EPA agrees to its own accuracy (~1e-5 m), and every point lies on its
    shape's surface."""
    kinds = [(D.CYLINDER, D.BOX), (D.CAPSULE, D.CYLINDER), (D.CYLINDER, D.CYLINDER)]
    pairs = random_pairs(5, 90, kinds)
    penetrating = 0
    for pair in pairs:
        ta, da, Ra, pa, tb, db, Rb, pb_ = pair
        r = D.closest_points(as_shape(ta, da), (Ra, pa), as_shape(tb, db), (Rb, pb_))
        bd = bullet.closest(pair)[0]
        assert abs(r.distance - bd) < 1e-4, (pair, r.distance, bd)
        assert abs(shape_sdf(ta, da, Ra, pa, r.point_a)) < 1e-6
        assert abs(shape_sdf(tb, db, Rb, pb_, r.point_b)) < 1e-6
        np.testing.assert_allclose(r.point_b, r.point_a + r.distance * r.normal, atol=1e-9)
        penetrating += r.distance < 0
    assert 10 < penetrating < 80


def test_unsupported_shapes_are_reported():
    I, o = np.eye(3), np.zeros(3)
    with pytest.raises(ParameterError, match="unsupported"):
        D.closest_points(Mesh("x.obj"), (I, o), Sphere(0.1), (I, o))
    with pytest.raises(ParameterError, match="positive|> 0"):
        D.shape_code(Sphere(-1.0))
    with pytest.raises(ParameterError, match="unknown shape code 7"):
        D.check_supported(7, D.BOX)
    with pytest.raises(ParameterError, match="hull"):
        D.closest_points_batch([D.HULL], [(0, 0, 0)], [I], [o], [D.BOX], [(0.1, 0.1, 0.1)], [I], [o])


# ---------------------------------------------------------------------------------------
# body pairs of the humanoid
# ---------------------------------------------------------------------------------------


def test_adjacency(humanoid):
    assert D.adjacent(humanoid, "upper_body", "l_thigh")  # through the hip's dummy links
    assert D.adjacent(humanoid, "l_thigh", "l_shank")
    assert D.adjacent(humanoid, "l_forearm", "l_hand")  # through the wrist links
    assert D.adjacent(humanoid, "upper_body", "r_upper_arm")
    assert not D.adjacent(humanoid, "l_thigh", "r_thigh")  # the pelvis box is between them
    assert not D.adjacent(humanoid, "upper_body", "r_forearm")
    assert not D.adjacent(humanoid, "neck_pan_link", "l_upper_arm")


def test_pairs_between_groups(humanoid):
    pairs = D.pairs_between(humanoid, [["r_upper_arm", "r_forearm", "r_hand"], ["upper_body", "l_thigh", "r_thigh"]])
    assert ("r_upper_arm", "upper_body") not in pairs
    assert ("r_forearm", "upper_body") in pairs and ("r_hand", "l_thigh") in pairs
    assert len(pairs) == 8
    assert len(D.pairs_between(humanoid, [["r_upper_arm"], ["upper_body"]], exclude_adjacent=False)) == 1
    with pytest.raises(UnknownNameError, match="r_forarm"):
        D.pairs_between(humanoid, [["r_forarm"], ["upper_body"]])
    with pytest.raises(ParameterError, match="groups"):
        D.pairs_between(humanoid, [["r_hand"]])


def test_body_pairs_take_the_minimum_over_shapes(humanoid):
    """upper_body has two boxes (torso and pelvis): the body distance is the smaller one."""
    pairs = D.BodyPairs(humanoid, [("r_hand", "upper_body"), ("l_thigh", "r_thigh"), ("head", "r_foot")])
    rng = np.random.default_rng(4)
    for _ in range(20):
        kin = humanoid.kinematics(humanoid.random_configuration(rng))
        got = pairs.compute(kin)
        for i, (a, b) in enumerate(pairs.names):
            best = np.inf
            for ca in humanoid.body(a).collisions:
                for cb in humanoid.body(b).collisions:
                    r = D.closest_points(ca, (kin.rotation(a), kin.position(a)), cb, (kin.rotation(b), kin.position(b)))
                    best = min(best, r.distance)
            assert got.distances[i] == pytest.approx(best, abs=1e-12)
    with pytest.raises(ParameterError, match="no collision geometry"):
        D.BodyPairs(humanoid, [("r_hand", "l_hip_yaw_link")])
    with pytest.raises(ParameterError, match="same body"):
        D.BodyPairs(humanoid, [("r_hand", "r_hand")])
