"""Mesh collision geometry: convex hulls against the exact primitive code, hill-climbing
support points against trying every vertex, and robot mesh pairs against PyBullet's
getClosestPoints on the Panda of pybullet_data (OBJ) and the Unitree G1 (STL)."""

from __future__ import annotations

import os
import re

import numpy as np
import pybullet as pb
import pybullet_data
import pytest
from pybullet_model import PyBulletModel
from real_robots import G1_URDF, PACKAGE
from scipy.spatial.transform import Rotation

from actionframes.collision import distance as D
from actionframes.errors import URDFError
from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Sphere
from actionframes.model.meshes import body_hull
from actionframes.model.robot import Robot
from actionframes.spatial import matrix_to_quaternion

PANDA_URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")


def box_corners(h):
    return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])


# ---------------------------------------------------------------------------------------
# GJK/EPA on hulls against the exact closed forms and SAT of the primitives
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("other", ["box", "sphere", "capsule", "box as hull"])
def test_hull_of_a_box_matches_the_exact_box(other):
    """A box given as the hull of its 8 corners: the same distance, points and normal as the
    box primitive against a box, sphere, capsule or another hull, separated and penetrating."""
    rng = np.random.default_rng(["box", "sphere", "capsule", "box as hull"].index(other))
    counts = {True: 0, False: 0}
    for k in range(400):
        ha, hb = rng.uniform(0.02, 0.2, 3), rng.uniform(0.02, 0.2, 3)
        Ra, Rb = Rotation.random(2, random_state=int(rng.integers(1 << 31))).as_matrix()
        pa, pb_ = rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.3, 0.3, 3)
        shape_b = {
            "box": Box(tuple(2 * hb)),
            "sphere": Sphere(hb[0]),
            "capsule": Capsule(hb[0], 2 * hb[1]),
            "box as hull": Box(tuple(2 * hb)),
        }[other]
        exact = D.closest_points(Box(tuple(2 * ha)), (Ra, pa), shape_b, (Rb, pb_))
        hull_b = ConvexMesh(box_corners(hb)) if other == "box as hull" else shape_b
        got = D.closest_points(ConvexMesh(box_corners(ha)), (Ra, pa), hull_b, (Rb, pb_))
        assert got.distance == pytest.approx(exact.distance, abs=1e-9), k
        np.testing.assert_allclose(got.point_a, exact.point_a, atol=1e-7, err_msg=str(k))
        np.testing.assert_allclose(got.point_b, exact.point_b, atol=1e-7, err_msg=str(k))
        np.testing.assert_allclose(got.normal, exact.normal, atol=1e-7, err_msg=str(k))
        counts[exact.distance < 0] += 1
    assert counts[True] >= 60 and counts[False] >= 60, counts


def test_hull_against_cylinder_and_sphere_inside():
    """A sphere whose centre is inside a hull: depth = the centre's depth + radius (EPA on a
    point core); a cylinder approximated by a 64-gon prism: distances agree to the
    polygon's sagitta."""
    cube = ConvexMesh(box_corners((0.1, 0.1, 0.1)))
    I = np.eye(3)
    r = D.closest_points(cube, (I, np.zeros(3)), Sphere(0.03), (I, np.array([0.07, 0.01, -0.02])))
    assert r.distance == pytest.approx(-(0.03 + 0.03), abs=1e-12)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-12)
    a = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    prism = ConvexMesh(np.array([[0.05 * np.cos(t), 0.05 * np.sin(t), z] for t in a for z in (-0.1, 0.1)]))
    rng = np.random.default_rng(3)
    sagitta = 0.05 * (1 - np.cos(np.pi / 64))
    for _ in range(100):
        R = Rotation.random(random_state=int(rng.integers(1 << 31))).as_matrix()
        p = rng.uniform(-0.15, 0.15, 3)
        exact = D.closest_points(Cylinder(0.05, 0.2), (I, np.zeros(3)), Box((0.04, 0.06, 0.1)), (R, p))
        approx = D.closest_points(prism, (I, np.zeros(3)), Box((0.04, 0.06, 0.1)), (R, p))
        assert approx.distance == pytest.approx(exact.distance, abs=sagitta + 1e-7)


# ---------------------------------------------------------------------------------------
# robots with mesh links
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def panda():
    return Robot.from_urdf(PANDA_URDF, floating_base=False)


@pytest.fixture(scope="module")
def g1_urdf(tmp_path_factory):
    """The G1 with absolute mesh paths (PyBullet does not resolve package://)."""
    text = G1_URDF.read_text()
    text = text.replace("package://example-robot-data/", f"{PACKAGE}/")
    path = tmp_path_factory.mktemp("g1") / "g1.urdf"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def g1(g1_urdf):
    return Robot.from_urdf(g1_urdf, floating_base=False)


def mesh_file(robot, filename):
    """The file of a mesh, found as PyBullet finds it (package:// stripped, relative to the URDF)."""
    name = re.sub(r"^package://", "", filename)
    return name if os.path.isabs(name) else os.path.join(os.path.dirname(robot.urdf_path), name)


class BulletShapes:
    """PyBullet's kinematics of a robot, and each of its collision shapes as its own static
    body with collision margin 0 (a URDF-loaded mesh keeps a 1 mm margin whatever
    changeDynamics says), placed at PyBullet's link frames."""

    def __init__(self, robot):
        self.model = PyBulletModel(robot)
        self.c = self.model.client
        self.bodies = {}  # link -> [(pybullet body, Collision)]
        for body in robot.bodies:
            for col in body.collisions:
                s = col.shape
                if isinstance(s, Mesh):
                    shape = pb.createCollisionShape(
                        pb.GEOM_MESH,
                        fileName=mesh_file(robot, s.filename),
                        meshScale=list(map(float, s.scale)),
                        physicsClientId=self.c,
                    )
                elif isinstance(s, Sphere):
                    shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=s.radius, physicsClientId=self.c)
                elif isinstance(s, Cylinder):
                    shape = pb.createCollisionShape(
                        pb.GEOM_CYLINDER, radius=s.radius, height=s.length, physicsClientId=self.c
                    )
                elif isinstance(s, Box):
                    shape = pb.createCollisionShape(
                        pb.GEOM_BOX, halfExtents=[0.5 * x for x in s.size], physicsClientId=self.c
                    )
                else:
                    raise AssertionError(s)
                b = pb.createMultiBody(0, shape, physicsClientId=self.c)
                pb.changeDynamics(b, -1, collisionMargin=0.0, physicsClientId=self.c)
                self.bodies.setdefault(body.name, []).append((b, col))

    def set_q(self, q):
        self.model.set_q(q)
        for link, items in self.bodies.items():
            R, p = self.model.link_frame(link)
            for b, col in items:
                pb.resetBasePositionAndOrientation(
                    b, (p + R @ col.p).tolist(), matrix_to_quaternion(R @ col.R).tolist(), physicsClientId=self.c
                )

    def distance(self, a, b):
        return min(
            r[8]
            for x, _ in self.bodies[a]
            for y, _ in self.bodies[b]
            for r in pb.getClosestPoints(x, y, 10.0, physicsClientId=self.c)
        )

    def close(self):
        self.model.close()


def non_adjacent_pairs(robot):
    names = D.collision_bodies(robot)
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if not D.adjacent(robot, a, b)]


def compare_with_pybullet(robot, pairs, configurations, seed):
    """Largest |ours − PyBullet| over the pairs and configurations, and the number of
    penetrating and separated pair evaluations."""
    bullet = BulletShapes(robot)
    ours = D.BodyPairs(robot, pairs)
    rng = np.random.default_rng(seed)
    worst, penetrating, separated = 0.0, 0, 0
    try:
        for _ in range(configurations):
            q = robot.random_configuration(rng)
            bullet.set_q(q)
            got = ours.compute(robot.kinematics(q))
            for i, (a, b) in enumerate(pairs):
                ref = bullet.distance(a, b)
                err = abs(got.distances[i] - ref)
                assert err <= 1e-3, (a, b, got.distances[i], ref)
                worst = max(worst, err)
                penetrating += got.distances[i] < 0
                separated += got.distances[i] > 0
    finally:
        bullet.close()
    return worst, penetrating, separated


def test_panda_mesh_distances_agree_with_pybullet(panda):
    """Every non-adjacent pair of the Panda's links (OBJ hulls) at 100 random configurations."""
    pairs = non_adjacent_pairs(panda)
    assert len(pairs) >= 40
    worst, penetrating, separated = compare_with_pybullet(panda, pairs, 100, seed=0)
    assert penetrating >= 25 and separated >= 4000, (penetrating, separated)
    print(f"Panda: {len(pairs)} pairs x 100 configurations, max |d - d_pybullet| = {worst * 1e3:.4f} mm")


def test_g1_mesh_distances_agree_with_pybullet(g1):
    """The G1's arms against its torso, pelvis and legs, and leg against leg (STL hulls,
    cylinders and the feet's spheres), at 100 random configurations."""
    arms = [b for b in D.collision_bodies(g1) if "shoulder" in b or "elbow" in b or "wrist" in b]
    legs = {
        side: [b for b in D.collision_bodies(g1) if b.startswith(side) and ("hip" in b or "knee" in b or "ankle" in b)]
        for side in ("left", "right")
    }
    body = ["torso_link", "pelvis_contour_link", "head_link", *legs["left"], *legs["right"]]
    pairs = D.pairs_between(g1, [arms, body]) + D.pairs_between(g1, [legs["left"], legs["right"]])
    assert len(pairs) >= 150
    kinds = {type(c.shape).__name__ for a, b in pairs for n in (a, b) for c in g1.body(n).collisions}
    assert kinds == {"Mesh", "Sphere", "Cylinder"}
    worst, penetrating, separated = compare_with_pybullet(g1, pairs, 100, seed=1)
    assert penetrating >= 50 and separated >= 5000, (penetrating, separated)
    print(f"G1: {len(pairs)} pairs x 100 configurations, max |d - d_pybullet| = {worst * 1e3:.4f} mm")


def test_hill_climbing_finds_the_same_support_as_every_vertex(panda, g1):
    """BodyPairs climbs the hull's edge graph; closest_points tries every vertex."""
    for robot, seed in ((panda, 2), (g1, 3)):
        pairs = non_adjacent_pairs(robot)[:60]
        bp = D.BodyPairs(robot, pairs)
        rng = np.random.default_rng(seed)
        for _ in range(5):
            kin = robot.kinematics(robot.random_configuration(rng))
            got = bp.compute(kin)
            for i, (a, b) in enumerate(pairs):
                best = np.inf
                for ca in robot.body(a).collisions:
                    for cb in robot.body(b).collisions:
                        sa = body_hull(robot, a, ca.shape) if isinstance(ca.shape, Mesh) else ca.shape
                        sb = body_hull(robot, b, cb.shape) if isinstance(cb.shape, Mesh) else cb.shape
                        r = D.closest_points(
                            Collision(sa, ca.R, ca.p),
                            (kin.rotation(a), kin.position(a)),
                            Collision(sb, cb.R, cb.p),
                            (kin.rotation(b), kin.position(b)),
                        )
                        best = min(best, r.distance)
                assert got.distances[i] == pytest.approx(best, abs=1e-9), (a, b)


def test_cull_reports_a_lower_bound_beyond_the_cutoff(panda):
    """Culled pairs (bounding spheres farther apart than the cutoff) report a distance that
    is above the cutoff and below the true distance; the others are exact."""
    pairs = non_adjacent_pairs(panda)
    bp = D.BodyPairs(panda, pairs)
    rng = np.random.default_rng(5)
    culled = 0
    for _ in range(20):
        kin = panda.kinematics(panda.random_configuration(rng))
        exact = bp.compute(kin)
        cut = bp.compute(kin, cutoff=0.05)
        skip = cut.shape_pairs < 0
        culled += skip.sum()
        assert np.all(cut.distances[skip] > 0.05)
        assert np.all(cut.distances[skip] <= exact.distances[skip] + 1e-12)
        np.testing.assert_array_equal(cut.distances[~skip], exact.distances[~skip])
    assert culled >= 100


def test_missing_mesh_file_names_the_body(panda, tmp_path):
    with pytest.raises(URDFError, match="panda_hand.*nowhere.obj"):
        body_hull(panda, "panda_hand", Mesh("package://meshes/nowhere.obj"))
    with pytest.raises(URDFError, match="panda_hand.*not_here.stl"):
        body_hull(panda, "panda_hand", Mesh(str(tmp_path / "not_here.stl")))


def test_penetration_depth_is_the_nearest_facet_of_the_minkowski_difference(panda):
    """For penetrating hull pairs, the exact depth is the distance from the origin to the
    nearest facet of conv(B − A), computed here by qhull on all vertex differences."""
    from scipy.spatial import ConvexHull

    pairs = non_adjacent_pairs(panda)
    bp = D.BodyPairs(panda, pairs)
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 8:
        kin = panda.kinematics(panda.random_configuration(rng))
        got = bp.compute(kin)
        for i in np.flatnonzero(got.distances < -1e-3):
            a, b = pairs[i]
            world = []
            for name in (a, b):
                (col,) = panda.body(name).collisions
                V = body_hull(panda, name, col.shape).vertices
                world.append(V @ (kin.rotation(name) @ col.R).T + kin.position(name) + kin.rotation(name) @ col.p)
            md = ConvexHull((world[1][:, None, :] - world[0][None, :, :]).reshape(-1, 3))
            assert -got.distances[i] == pytest.approx(np.min(-md.equations[:, 3]), abs=1e-9), (a, b)
            checked += 1


@pytest.mark.parametrize(
    "centre", [(0.1, 0, 0), (0.1, 0.1, 0.1), (0.1, 0.05, 0), (0, 0, 0), (0.2, 0, 0), (0.2, 0.2, 0.2), (0.2, 0.05, 0.03)]
)
def test_touching_and_degenerate_hull_contacts(centre):
    """Sphere centres on a face, an edge, a corner or at the centre of a cube hull, and cube
    hulls touching face to face or corner to corner (GJK ends on a face, edge or vertex of
    the Minkowski difference; EPA starts from less than a tetrahedron)."""
    cube = ConvexMesh(box_corners((0.1, 0.1, 0.1)))
    I, o, c = np.eye(3), np.zeros(3), np.asarray(centre, dtype=float)
    other, exact_other = (cube, Box((0.2, 0.2, 0.2))) if c[0] == 0.2 else (Sphere(0.03), Sphere(0.03))
    got = D.closest_points(cube, (I, o), other, (I, c))
    exact = D.closest_points(Box((0.2, 0.2, 0.2)), (I, o), exact_other, (I, c))
    assert got.distance == pytest.approx(exact.distance, abs=1e-12)
    assert np.linalg.norm(got.normal) == pytest.approx(1.0)
    np.testing.assert_allclose(got.point_b, got.point_a + got.distance * got.normal, atol=1e-12)


def test_random_polytopes_against_the_minkowski_difference():
    """Random point clouds as hulls: the signed distance is the origin's distance to
    conv(B − A) (by non-negative least squares on its vertices) when it lies outside, and
    minus the distance to its nearest facet (qhull) when inside."""
    from scipy.optimize import nnls
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(11)
    counts = {True: 0, False: 0}
    for k in range(200):
        A = rng.normal(size=(rng.integers(4, 40), 3)) * rng.uniform(0.02, 0.15, 3)
        B = rng.normal(size=(rng.integers(4, 40), 3)) * rng.uniform(0.02, 0.15, 3)
        Ra, Rb = Rotation.random(2, random_state=k).as_matrix()
        pa, pb_ = rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.25, 0.25, 3)
        r = D.closest_points(ConvexMesh(A), (Ra, pa), ConvexMesh(B), (Rb, pb_))
        md = ((B @ Rb.T + pb_)[:, None] - (A @ Ra.T + pa)[None]).reshape(-1, 3)
        hull = ConvexHull(md)
        inside = bool(np.all(hull.equations[:, 3] <= 0))
        if inside:
            expected = np.max(hull.equations[:, 3])  # minus the nearest facet's distance
        else:  # min |Σ λ_i v_i| with λ ≥ 0, Σ λ = 1 (the sum as a heavily weighted row)
            V = md[hull.vertices]
            lam, _ = nnls(np.vstack([V.T, 1e4 * np.ones(len(V))]), np.r_[0.0, 0.0, 0.0, 1e4], maxiter=10000)
            expected = np.linalg.norm(V.T @ lam)
        assert r.distance == pytest.approx(expected, abs=1e-8), k
        np.testing.assert_allclose(r.point_b - r.point_a, r.distance * r.normal, atol=1e-12)
        counts[inside] += 1
    assert counts[True] >= 60 and counts[False] >= 60, counts
