"""Resolving package://, file:// and relative file references the ROS way."""

from __future__ import annotations

from pathlib import Path

import pytest

from actionframes.errors import URDFError
from actionframes.model.packages import find_package, resolve_uri


def make_package(folder: Path, name: str | None = None, mesh: str = "meshes/foot.stl") -> Path:
    """A package folder with a package.xml (naming ``name``) and one file."""
    folder.mkdir(parents=True)
    if name is not None:
        (folder / "package.xml").write_text(f"<package format='3'>\n  <name> {name} </name>\n</package>\n")
    target = folder / mesh
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text("solid x\nendsolid x\n")
    return target


@pytest.fixture(autouse=True)
def no_ros_environment(monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)


def test_package_dirs_name_a_package_or_hold_packages(tmp_path):
    mesh = make_package(tmp_path / "ws" / "src" / "my_robot_description")
    uri = "package://my_robot_description/meshes/foot.stl"
    assert resolve_uri(uri, package_dirs=[tmp_path / "ws" / "src"]) == mesh.resolve()  # a folder of packages
    assert resolve_uri(uri, package_dirs=[tmp_path / "ws" / "src" / "my_robot_description"]) == mesh.resolve()


def test_a_package_xml_name_differing_from_the_folder_name(tmp_path):
    mesh = make_package(tmp_path / "checkout-2.1", name="my_robot_description")
    found = resolve_uri("package://my_robot_description/meshes/foot.stl", package_dirs=[tmp_path / "checkout-2.1"])
    assert found == mesh.resolve()


def test_ros_package_path_is_searched_recursively(tmp_path, monkeypatch):
    mesh = make_package(tmp_path / "ros" / "deep" / "down" / "pkg_folder", name="arm_description")
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"{tmp_path / 'elsewhere'}:{tmp_path / 'ros'}")
    assert resolve_uri("package://arm_description/meshes/foot.stl") == mesh.resolve()


def test_ament_prefix_path_share_folder(tmp_path, monkeypatch):
    mesh = make_package(tmp_path / "install" / "share" / "arm_description")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    assert resolve_uri("package://arm_description/meshes/foot.stl") == mesh.resolve()


def test_upward_search_from_the_urdf_and_the_empty_host_form(tmp_path):
    mesh = make_package(tmp_path / "repo", name="robot_pkg")
    urdf = tmp_path / "repo" / "urdf" / "robot.urdf"
    urdf.parent.mkdir()
    urdf.write_text("<robot/>")
    for uri in ("package://robot_pkg/meshes/foot.stl", "package:///robot_pkg/meshes/foot.stl"):
        assert resolve_uri(uri, urdf_path=urdf) == mesh.resolve()
    assert find_package("robot_pkg", urdf_dir=urdf.parent) == (tmp_path / "repo")


def test_explicit_package_dirs_come_before_the_environment(tmp_path, monkeypatch):
    mine = make_package(tmp_path / "mine" / "arm_description")
    make_package(tmp_path / "install" / "share" / "arm_description")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    found = resolve_uri("package://arm_description/meshes/foot.stl", package_dirs=[tmp_path / "mine"])
    assert found == mine.resolve()


def test_file_uris_and_relative_paths(tmp_path):
    mesh = make_package(tmp_path / "robot", mesh="meshes/hand.obj")
    urdf = tmp_path / "robot" / "robot.urdf"
    assert resolve_uri(f"file://{mesh}") == mesh.resolve()
    assert resolve_uri("meshes/hand.obj", urdf_path=urdf) == mesh.resolve()
    assert resolve_uri(str(mesh)) == mesh.resolve()


def test_an_unknown_package_says_where_it_looked(tmp_path):
    with pytest.raises(URDFError) as info:
        resolve_uri(
            "package://nobody/meshes/x.stl",
            urdf_path=tmp_path / "r.urdf",
            package_dirs=[tmp_path],
            what="link 'foot' <mesh filename>",
        )
    message = str(info.value)
    for part in (
        "r.urdf",
        "link 'foot'",
        "package 'nobody' not found",
        str(tmp_path),
        "ROS_PACKAGE_PATH (unset)",
        "AMENT_PREFIX_PATH (unset)",
        "the folders above the URDF",
        "package_dirs",
    ):
        assert part in message, part


def test_a_missing_file_in_a_found_package_names_the_path(tmp_path):
    make_package(tmp_path / "arm_description")
    with pytest.raises(
        URDFError,
        match=r"'package://arm_description/meshes/nope.stl': file not found \(looked at "
        r".*arm_description/meshes/nope.stl\)",
    ):
        resolve_uri("package://arm_description/meshes/nope.stl", package_dirs=[tmp_path])


def test_pybullet_reading_of_a_package_uri_relative_to_the_urdf(tmp_path):
    mesh = make_package(tmp_path / "franka", mesh="meshes/collision/link0.obj")
    urdf = tmp_path / "franka" / "panda.urdf"
    assert resolve_uri("package://meshes/collision/link0.obj", urdf_path=urdf) == mesh.resolve()
    with pytest.raises(URDFError, match=r"looked in: .*franka/meshes/collision/nope.obj \(PyBullet's reading\)"):
        resolve_uri("package://meshes/collision/nope.obj", urdf_path=urdf)
