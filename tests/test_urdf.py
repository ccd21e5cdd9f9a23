"""URDF parsing and the Robot tree: structure, limits, objects, and clear errors."""

from __future__ import annotations

import dataclasses
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from real_robots import G1_URDF, PACKAGE, TALOS_URDF

from actionframes import ConfigurationError, LoadWarning, ParameterError, Robot, UnknownNameError, URDFError, load_robot
from actionframes.model.geometry import Box, Capsule, Collision, Mesh, Sphere
from actionframes.model.meshes import convex_hull
from actionframes.model.urdf import Inertial, parse_urdf, parse_urdf_string

TWO_LINK = """<robot name="two">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial>
    <collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>
  <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" iyy="0.2" izz="0.3"/></inertial>
    <collision><origin xyz="0 0 0.1" rpy="0 1.5707963 0"/><geometry><capsule radius="0.05" length="0.2"/></geometry></collision>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="2" velocity="3" effort="40"/></joint>
  <joint name="tip_fixed" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
</robot>"""


def test_parse_links_joints_limits_and_shapes():
    model = parse_urdf_string(TWO_LINK)
    assert [link.name for link in model.links] == ["base", "arm", "tip"]
    arm = model.links[1]
    assert arm.inertial.mass == 2 and np.allclose(arm.inertial.com, [0.1, 0, 0])
    assert isinstance(arm.collisions[0].shape, Capsule) and isinstance(arm.collisions[1].shape, Sphere)
    assert isinstance(model.links[0].collisions[0].shape, Box) and model.links[0].collisions[0].shape.size == (
        0.1,
        0.2,
        0.3,
    )
    j1 = model.joints[0]
    assert (j1.lower, j1.upper, j1.velocity, j1.effort) == (-1, 2, 3, 40)


def test_robot_from_urdf_fixed_and_floating(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    fixed = Robot.from_urdf(path)
    assert fixed.dof == 1 and fixed.joint_names == ["j1"] and fixed.body_names == ["base", "arm", "tip"]
    assert fixed.mass == 3 and fixed.q_min.tolist() == [-1] and fixed.q_max.tolist() == [2]
    floating = Robot.from_urdf(path, floating_base=True, base_pose=(1, 2, 3, 0, 0, 0.5))
    assert floating.joint_names[:6] == ["base_x", "base_y", "base_z", "base_rx", "base_ry", "base_rz"]
    kin = floating.kinematics(floating.q_home)
    assert np.allclose(kin.position("base"), [1, 2, 3])
    assert np.allclose(kin.position("tip"), [1, 2, 3.5] + np.array([0.3 * np.cos(0.5), 0.3 * np.sin(0.5), 0]))
    with pytest.raises(ValueError):  # read-only precomputed arrays
        floating.q_home[0] = 1.0


def test_objects_fixed_free_and_held(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    robot = Robot.from_urdf(path)
    robot.add_object("table", [Collision(Box((1, 1, 0.1)))], position=(1, 0, 0.4))
    robot.add_object("ball", [Collision(Sphere(0.05))], free=True, position=(0.5, 0.5, 1))
    robot.add_object("cup", [Collision(Sphere(0.03))], parent="tip", position=(0.05, 0, 0))
    assert robot.dof == 7 and robot.controlled.tolist() == [True] + [False] * 6
    assert robot.mass == 3  # objects do not count
    q = robot.q_home.copy()
    q[robot.joint_index("ball_z")] = 2.0
    kin = robot.kinematics(q)
    assert np.allclose(kin.position("table"), [1, 0, 0.4])
    assert np.allclose(kin.position("ball"), [0.5, 0.5, 2.0])
    assert np.allclose(kin.position("cup"), kin.position("tip") + kin.rotation("tip") @ [0.05, 0, 0])
    # the held object moves with the arm: its Jacobian has the arm's column
    assert np.linalg.norm(kin.jacobian("cup")[:, 0]) > 0


@pytest.mark.parametrize(
    "text, match",
    [
        ("<robot><link name='a'/>", "malformed XML"),
        ("<robt name='x'><link name='a'/></robt>", "root element is <robt>"),
        ("<robot name='x'/>", "no <link> elements"),
        (
            "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
            "<limit lower='0' upper='1'/></joint></robot>",
            "joint 'j' names child link 'b', which does not exist",
        ),
        (
            "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='screw'><parent link='a'/>"
            "<child link='b'/></joint></robot>",
            "unsupported type 'screw'",
        ),
        (
            "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
            "<child link='b'/></joint></robot>",
            "needs a <limit> element",
        ),
        (
            "<robot name='x'><link name='a'><inertial><mass value='heavy'/></inertial></link></robot>",
            "link 'a' <mass>: attribute 'value' must be a number",
        ),
        (
            "<robot name='x'><link name='a'><collision><geometry><cone/></geometry></collision></link></robot>",
            "unknown geometry <cone>",
        ),
        ("<robot name='x'><link name='a'/><link name='b'/></robot>", "roots found: \\['a', 'b'\\]"),
    ],
)
def test_malformed_urdf_names_the_culprit(text, match, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(URDFError, match=match) as info:
        Robot.from_urdf(path)
    assert str(path) in str(info.value)


def test_missing_file():
    with pytest.raises(URDFError, match="nowhere.urdf: URDF file not found"):
        parse_urdf("nowhere.urdf")


def test_unknown_names_list_close_matches(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    robot = Robot.from_urdf(path)
    with pytest.raises(UnknownNameError, match="unknown body 'amr' in robot 'two'; did you mean 'arm'"):
        robot.body_index("amr")
    with pytest.raises(UnknownNameError, match="unknown joint 'j2'.*did you mean 'j1'"):
        robot.joint_index("j2")
    with pytest.raises(UnknownNameError, match="valid: arm, base, tip"):
        robot.kinematics([0.0]).position("head")


def test_bad_configurations_are_refused(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    robot = Robot.from_urdf(path, floating_base=True)
    with pytest.raises(ConfigurationError, match=r"shape \(7,\) for robot 'two', got \(3,\)"):
        robot.kinematics([0, 0, 0])
    q = robot.q_home.copy()
    q[6] = np.nan
    with pytest.raises(ConfigurationError, match="non-finite values at joint\\(s\\) j1"):
        robot.kinematics(q)
    with pytest.raises(ConfigurationError, match="qd must have shape"):
        robot.kinematics(robot.q_home, qd=[1.0])


# --- Meshes: resolved at parse time, each format read, scale honoured ----------------------
# A box 0.2 × 0.1 × 0.05 m whose corner (0, 0, 0) sits at the origin (so a mirror shows).
BOX = trimesh.creation.box(extents=(0.2, 0.1, 0.05))
BOX.apply_translation((0.1, 0.05, 0.025))
CORNERS = np.array([[x, y, z] for x in (0, 0.2) for y in (0, 0.1) for z in (0, 0.05)])


def write_mesh(path, fmt):
    """The box in one file format, written by hand (STL, OBJ) or by trimesh's exporter (DAE)."""
    triangles = BOX.vertices[BOX.faces]
    if fmt == "stl-binary":
        with open(path, "wb") as f:
            f.write(b"\0" * 80 + struct.pack("<I", len(triangles)))
            for tri in triangles:
                f.write(struct.pack("<12fH", 0, 0, 0, *tri.ravel(), 0))
    elif fmt == "stl-ascii":
        facets = "".join(
            "facet normal 0 0 0\n outer loop\n"
            + "".join(f"  vertex {x} {y} {z}\n" for x, y, z in tri)
            + " endloop\nendfacet\n"
            for tri in triangles
        )
        path.write_text(f"solid box\n{facets}endsolid box\n")
    elif fmt == "obj":
        path.write_text(
            "".join(f"v {x} {y} {z}\n" for x, y, z in BOX.vertices)
            + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in BOX.faces)
        )
    else:  # trimesh writes <up_axis>Y_UP</up_axis> with the coordinates as given: say Z_UP, as meant
        BOX.export(path, file_type="dae")
        path.write_text(path.read_text().replace("<up_axis>Y_UP</up_axis>", "<up_axis>Z_UP</up_axis>"))
    return path


def same_points(a, b, tol=1e-6):
    """Two point sets equal up to order."""
    a, b = np.asarray(a), np.asarray(b)
    return len(a) == len(b) and all(np.min(np.linalg.norm(b - p, axis=1)) < tol for p in a)


def mesh_urdf(tmp_path, filename, scale="1 1 1", name="meshy"):
    path = tmp_path / f"{name}.urdf"
    path.write_text(f"""<robot name="{name}"><link name="base"><collision><geometry>
        <mesh filename="{filename}" scale="{scale}"/></geometry></collision></link></robot>""")
    return path


@pytest.mark.parametrize("fmt, suffix", [("stl-binary", "stl"), ("stl-ascii", "STL"), ("obj", "obj"), ("dae", "dae")])
def test_collision_meshes_of_each_format_load_as_their_hull(tmp_path, fmt, suffix):
    (tmp_path / "meshes").mkdir()
    write_mesh(tmp_path / "meshes" / f"box_{fmt}.{suffix}", fmt)
    robot = Robot.from_urdf(mesh_urdf(tmp_path, f"meshes/box_{fmt}.{suffix}"))
    mesh = robot.body("base").collisions[0].shape
    assert isinstance(mesh, Mesh) and Path(mesh.filename).is_absolute()
    assert mesh.filename == str((tmp_path / "meshes" / f"box_{fmt}.{suffix}").resolve())
    assert same_points(convex_hull(mesh).vertices, CORNERS)


@pytest.mark.parametrize("scale", [(2.0, 1.0, 0.5), (1.0, -1.0, 1.0), (-1.0, -1.0, -1.0)])
def test_mesh_scale_is_honoured_and_a_negative_factor_mirrors(tmp_path, scale):
    write_mesh(tmp_path / "box.stl", "stl-binary")
    robot = Robot.from_urdf(mesh_urdf(tmp_path, "box.stl", " ".join(map(str, scale))))
    mesh = robot.body("base").collisions[0].shape
    assert mesh.scale == scale
    assert same_points(convex_hull(mesh).vertices, CORNERS * scale)


def test_a_zero_mesh_scale_is_refused(tmp_path):
    write_mesh(tmp_path / "box.stl", "stl-binary")
    with pytest.raises(URDFError, match=r"link 'base' <collision #0> <mesh scale>: a zero factor"):
        Robot.from_urdf(mesh_urdf(tmp_path, "box.stl", "1 0 1"))


def test_a_missing_mesh_names_the_file_the_link_and_where_it_looked(tmp_path):
    urdf = mesh_urdf(tmp_path, "meshes/gone.stl")
    with pytest.raises(URDFError) as info:
        Robot.from_urdf(urdf)
    message = str(info.value)
    assert str(urdf) in message and "link 'base'" in message and "'meshes/gone.stl'" in message
    assert f"looked at {tmp_path.resolve() / 'meshes' / 'gone.stl'}" in message
    with pytest.raises(URDFError, match="package 'nowhere_pkg' not found .*looked in: .*package_dirs"):
        Robot.from_urdf(mesh_urdf(tmp_path, "package://nowhere_pkg/m.stl", name="pkg"))


def test_package_dirs_reach_the_parser_and_stay_on_the_robot(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    (tmp_path / "src" / "my_pkg" / "meshes").mkdir(parents=True)
    write_mesh(tmp_path / "src" / "my_pkg" / "meshes" / "box.obj", "obj")
    (tmp_path / "robot").mkdir()
    urdf = mesh_urdf(tmp_path / "robot", "package://my_pkg/meshes/box.obj")
    with pytest.raises(URDFError, match="package 'my_pkg' not found"):
        Robot.from_urdf(urdf)
    for robot in (
        Robot.from_urdf(urdf, package_dirs=[tmp_path / "src"]),
        load_robot(urdf, package_dirs=[str(tmp_path / "src")]),
    ):
        assert robot.package_dirs == ((tmp_path / "src").resolve(),)
        mesh = robot.body("base").collisions[0].shape
        assert mesh.filename == str((tmp_path / "src" / "my_pkg" / "meshes" / "box.obj").resolve())
    with pytest.raises(ParameterError, match="package_dirs: .*'.*nope' is not a folder"):
        Robot.from_urdf(urdf, package_dirs=[tmp_path / "nope"])


@pytest.mark.parametrize("urdf", [G1_URDF, TALOS_URDF], ids=["g1", "talos"])
def test_real_robots_meshes_resolve_to_files_and_hulls(urdf):
    robot = Robot.from_urdf(urdf)
    meshes = [c.shape for b in robot.bodies for c in b.collisions if isinstance(c.shape, Mesh)]
    assert len(meshes) >= 20
    for mesh in meshes:
        assert Path(mesh.filename).is_absolute() and Path(mesh.filename).is_file()
        assert PACKAGE.resolve() in Path(mesh.filename).parents
    hull = convex_hull(meshes[0])
    assert hull.vertices.shape[1] == 3 and len(hull.vertices) >= 4


def test_talos_mirrored_meshes_are_the_mirror_of_the_file():
    robot = Robot.from_urdf(TALOS_URDF)
    mirrored = [
        c.shape
        for b in robot.bodies
        for c in b.collisions
        if isinstance(c.shape, Mesh) and c.shape.scale == (1.0, -1.0, 1.0)
    ]
    assert mirrored  # Talos's right arm reuses the left arm's meshes with scale="1 -1 1"
    plain = convex_hull(Mesh(mirrored[0].filename)).vertices
    assert same_points(convex_hull(mirrored[0]).vertices, plain * (1.0, -1.0, 1.0), tol=1e-9)


# --- Bad numbers, impossible inertias, detached cycles, long chains, duplicates ------------
def one_link(inertial: str) -> str:
    return f"<robot name='x'><link name='a'><inertial>{inertial}</inertial></link></robot>"


def revolute(limit: str) -> str:
    return (
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
        f"<child link='b'/><axis xyz='0 0 1'/><limit {limit}/></joint></robot>"
    )


@pytest.mark.parametrize(
    "text, match",
    [
        (revolute("lower='nan' upper='1'"), r"joint 'j' <limit>: attribute 'lower' must be a finite number, got 'nan'"),
        (revolute("lower='0' upper='inf'"), r"joint 'j' <limit>: attribute 'upper' must be a finite number"),
        (revolute("lower='0' upper='1' velocity='nan'"), r"joint 'j' <limit>: attribute 'velocity' must be a finite"),
        (revolute("lower='0' upper='1' effort='-5'"), r"joint 'j' <limit>: attribute 'effort' must be >= 0"),
        (one_link("<mass value='nan'/>"), r"link 'a' <mass>: attribute 'value' must be a finite number, got 'nan'"),
        (
            one_link("<mass value='1'/><inertia ixx='nan' iyy='1' izz='1'/>"),
            r"link 'a' <inertia>: attribute 'ixx' must be a finite number",
        ),
        (one_link("<mass value='-2'/>"), r"link 'a' <mass>: negative mass -2"),
        (
            "<robot name='x'><link name='a'><collision><origin xyz='0 nan 0'/><geometry><sphere radius='1'/></geometry>"
            "</collision></link></robot>",
            r"link 'a' <collision #0> <origin xyz>: expected 3 finite numbers",
        ),
        (
            "<robot name='x'><link name='a'><collision><geometry><sphere radius='inf'/></geometry></collision></link>"
            "</robot>",
            r"link 'a' <collision #0> <sphere>: attribute 'radius' must be a finite number",
        ),
    ],
)
def test_non_finite_numbers_name_the_element(text, match, tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(URDFError, match=match) as info:
        Robot.from_urdf(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "inertial, match",
    [
        ("<mass value='1'/><inertia ixx='-0.1' iyy='0.1' izz='0.1'/>", r"a negative principal moment"),
        (
            "<mass value='1'/><inertia ixx='0.1' ixy='0.2' iyy='0.1' izz='0.1'/>",  # moments −0.1, 0.1, 0.3
            r"a negative principal moment",
        ),
        (
            "<mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.1'/>",
            r"the principal moments .* violate the triangle inequality \(0.1 > 0.01 \+ 0.01\)",
        ),
    ],
)
def test_an_unphysical_inertia_loads_with_one_warning_naming_file_and_link(inertial, match, tmp_path):
    # Pinocchio builds such files (PR2's sensor_mount_link, Tiago's antenna): so do we, and say so
    path = tmp_path / "bad.urdf"
    path.write_text(one_link(inertial))
    with pytest.warns(LoadWarning, match=match) as record:
        robot = Robot.from_urdf(path)
    assert len(record) == 1
    (warning,) = robot.load_warnings
    assert warning.file == str(path) and warning.element == "link 'a'"
    assert "kept as written" in warning.message and str(path) in str(warning)
    assert record[0].message == warning
    assert robot.bodies[0].mass == 1.0  # the mass and tensor are kept as written


@pytest.mark.parametrize(
    "inertial",
    [
        "",  # no mass at all
        "<mass value='0'/><inertia ixx='0' iyy='0' izz='0'/>",  # massless
        "<mass value='0.01'/><inertia ixx='0' iyy='0' izz='0'/>",  # a point mass (Talos's camera frames)
        "<mass value='0.03'/><inertia ixx='0' iyy='1.2e-4' izz='1.2e-4'/>",  # a thin rod: on the triangle's edge
        "<mass value='1'/><inertia ixx='0.05' iyy='0.05' izz='0.1'/>",  # a flat disc: c = a + b exactly
        "<mass value='1e-6'/><inertia ixx='0' iyy='0' izz='3e-6'/>",  # a placeholder (Go1's base)
    ],
)
def test_physical_limits_of_inertia_are_accepted(inertial):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert parse_urdf_string(one_link(inertial)).warnings == ()


def test_a_cycle_detached_from_the_root_is_named(tmp_path):
    text = (
        "<robot name='x'><link name='root'/><link name='c1'/><link name='c2'/><link name='c3'/>"
        + "".join(
            f"<joint name='j{a}{b}' type='fixed'><parent link='{a}'/><child link='{b}'/></joint>"
            for a, b in (("c1", "c2"), ("c2", "c3"), ("c3", "c1"))
        )
        + "</robot>"
    )
    path = tmp_path / "cycle.urdf"
    path.write_text(text)
    with pytest.raises(
        URDFError,
        match=r"cycle.urdf: links \['c1', 'c2', 'c3'\] are not connected to the root "
        r"link 'root': their joints form a cycle",
    ):
        Robot.from_urdf(path)


def test_a_thousand_link_serial_chain_loads_without_recursion():
    n = 1000
    links = "".join(
        f"<link name='l{i}'><inertial><mass value='0.1'/><inertia ixx='1e-4' iyy='1e-4' izz='1e-4'/></inertial></link>"
        for i in range(n + 1)
    )
    joints = "".join(
        f"<joint name='j{i}' type='revolute'><parent link='l{i}'/><child link='l{i + 1}'/>"
        f"<origin xyz='0 0 0.01'/><axis xyz='0 1 0'/><limit lower='-1' upper='1'/></joint>"
        for i in range(n)
    )
    robot = Robot.from_urdf(parse_urdf_string(f"<robot name='chain'>{links}{joints}</robot>"))
    assert robot.dof == n and robot.body_names == [f"l{i}" for i in range(n + 1)]
    assert np.allclose(robot.kinematics(robot.q_home).position("l1000"), [0, 0, 10.0])


def test_a_duplicate_joint_name_names_the_file_and_the_joint(tmp_path):
    path = tmp_path / "dup.urdf"
    path.write_text(
        "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
        "<joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint>"
        "<joint name='j' type='fixed'><parent link='b'/><child link='c'/></joint></robot>"
    )
    with pytest.raises(URDFError, match=f"{path}: joint 'j' is defined twice"):
        Robot.from_urdf(path)


def test_a_joint_named_like_a_floating_base_dof_is_refused(tmp_path):
    path = tmp_path / "clash.urdf"
    path.write_text(revolute("lower='0' upper='1'").replace("name='j'", "name='base_z'"))
    assert Robot.from_urdf(path).joint_names == ["base_z"]
    with pytest.raises(URDFError, match=f"{path}: joint 'base_z' has the name of a floating-base dof"):
        Robot.from_urdf(path, floating_base=True)


def test_from_urdf_checks_its_other_arguments(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    for bad in (np.nan, "high", None, True):
        with pytest.raises(ParameterError, match=r"home value of joint 'j1' must be a finite number"):
            Robot.from_urdf(path, home={"j1": bad})
    with pytest.raises(ParameterError, match=r"home value of 'base_z': give the base's home with base_pose"):
        Robot.from_urdf(path, floating_base=True, home={"base_z": 1.0})
    with pytest.raises(UnknownNameError, match=r"unknown joint 'base_z' in the home pose"):
        Robot.from_urdf(path, home={"base_z": 1.0})
    for bad in ((0, 0, np.inf, 0, 0, 0), (1, 2), "up"):
        with pytest.raises(ParameterError, match="base_pose must be 6 finite numbers"):
            Robot.from_urdf(path, base_pose=bad)
    model = parse_urdf_string(TWO_LINK)  # a model edited by hand is checked like a file
    bad_link = dataclasses.replace(model.links[0], inertial=Inertial(1.0, np.zeros(3), -np.eye(3)))
    with pytest.warns(LoadWarning, match="link 'base': the inertia tensor has a negative principal moment"):
        robot = Robot.from_urdf(dataclasses.replace(model, links=(bad_link, *model.links[1:])))
    assert [w.element for w in robot.load_warnings] == ["link 'base'"]
    bad_link = dataclasses.replace(model.links[0], inertial=Inertial(-1.0, np.zeros(3), np.eye(3)))
    with pytest.raises(URDFError, match="link 'base' <inertia>: mass must be a finite number >= 0"):
        Robot.from_urdf(dataclasses.replace(model, links=(bad_link, *model.links[1:])))


def test_a_missing_visual_mesh_is_a_warning_and_left_out_of_the_physics_copy(tmp_path):
    # PyBullet refuses the whole URDF ("Cannot load URDF file") when a visual mesh is missing:
    # the robot loads, the copy PyBullet reads has no such visual (Romeo's naoqi-sdk paths)
    from actionframes.physics import Simulation

    path = tmp_path / "vis.urdf"
    path.write_text(
        "<robot name='v'><link name='a'><inertial><mass value='1'/><inertia ixx='0.1' iyy='0.1' izz='0.1'/>"
        "</inertial><visual><geometry><mesh filename='meshes/look.dae'/></geometry></visual>"
        "<visual><geometry><box size='0.1 0.1 0.1'/></geometry></visual></link></robot>"
    )
    with pytest.warns(LoadWarning, match=r"<visual #0> <mesh filename> 'meshes/look.dae': file not found.*left out"):
        robot = Robot.from_urdf(path)
    assert [w.element for w in robot.load_warnings] == ["link 'a'"]
    with Simulation(robot, floor=False) as sim:  # PyBullet would refuse the file as written
        assert sim.uid >= 0


def test_random_configuration_checks_its_margin(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINK)
    robot = Robot.from_urdf(path)
    for bad in (-0.1, 0.5, np.nan):
        with pytest.raises(ParameterError, match=r"margin must be in \[0, 0.5\)"):
            robot.random_configuration(0, margin=bad)
    assert -1 + 0.3 * 3 <= robot.random_configuration(0, margin=0.3)[0] <= 2 - 0.3 * 3


@pytest.mark.parametrize(
    "geometry", ['<sphere radius="-0.04"/>', '<box size="0.1 0 0.1"/>', '<cylinder radius="0.05" length="-1"/>']
)
def test_a_shape_of_impossible_size_names_the_file_and_link(tmp_path, geometry):
    path = tmp_path / "bad_shape.urdf"
    path.write_text(
        f'<robot name="r"><link name="hand"><collision><geometry>{geometry}</geometry></collision></link></robot>'
    )
    with pytest.raises(URDFError, match=r"bad_shape\.urdf.*'hand'"):
        parse_urdf(path)
