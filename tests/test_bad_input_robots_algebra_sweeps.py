"""Bad input to the real-robot loading (SRDF, package_dirs, meshes in physics), the descriptor
algebra, the validators and sweeps: each gives an error of the library's family naming the culprit."""

from __future__ import annotations

import numpy as np
import pytest

import actionframes as af
from actionframes.descriptors.relative import RelativeKinematics
from actionframes.errors import ActionFramesError, ParameterError, URDFError
from actionframes.model.packages import package_folders
from actionframes.model.srdf import parse_srdf
from actionframes.sweep.definition import SweepError
from actionframes.sweep.definition import load as load_sweep

INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def _two_links(tmp_path, mesh):
    """A fixed arm whose base link's collision is ``mesh``."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(f"""<robot name="arm">
  <link name="base">{INERTIAL}<collision><geometry><mesh filename="{mesh.name}"/></geometry></collision></link>
  <link name="arm">{INERTIAL}<collision><origin xyz="0 0 0.5"/><geometry><sphere radius="0.1"/></geometry>
  </collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>""")
    return urdf


# --- load_robot options -------------------------------------------------------------------


@pytest.mark.parametrize("value", ["false", "yes", 1, 0.0])
def test_floating_base_must_be_a_bool(value):
    # bool("false") is True: a string used to float the robot without a word
    with pytest.raises(ParameterError, match="floating_base must be True, False or None"):
        af.load_robot("humanoid", floating_base=value)


@pytest.mark.parametrize("value", [5, ["l_knee"], 0.4])
def test_home_of_another_type(value):
    with pytest.raises(ParameterError, match="home must be a table of joint name"):
        af.load_robot("humanoid", home=value)


@pytest.mark.parametrize("value", [123, ["a.srdf"]])
def test_srdf_that_is_not_a_path(value):
    with pytest.raises(ParameterError, match="srdf must be the path of an SRDF file"):
        af.load_robot("humanoid", srdf=value)
    with pytest.raises(ParameterError, match="srdf must be the path of an SRDF file"):
        parse_srdf(value)


@pytest.mark.parametrize(
    "value, message",
    [
        (5, "package_dirs must be a list of folders"),
        ([5], "each entry must be a folder path, got int 5"),
        ([None], "each entry must be a folder path, got NoneType None"),
        ([""], "each entry must be a folder path"),
    ],
)
def test_package_dirs_of_another_type(value, message):
    with pytest.raises(ParameterError, match=message):
        package_folders(value)
    with pytest.raises(ParameterError, match=message):
        af.load_robot("humanoid", package_dirs=value)


def test_package_dirs_entry_that_is_a_file(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("")
    with pytest.raises(ParameterError, match="is not a folder"):
        af.load_robot("humanoid", package_dirs=[f])


# --- meshes in the physics check ----------------------------------------------------------


@pytest.mark.parametrize("content", [b"hello world\n", b"\0" * 84, b""])
def test_unreadable_collision_mesh_is_named_before_the_simulation(tmp_path, content):
    # PyBullet silently drops a mesh it cannot read: the link went without collision geometry
    pytest.importorskip("pybullet")
    from actionframes.physics.urdf_copy import pybullet_urdf_text

    mesh = tmp_path / "not_a_mesh.stl"
    mesh.write_bytes(content)
    robot = af.load_robot(_two_links(tmp_path, mesh))
    with pytest.raises(URDFError, match=r"collision mesh of body 'base'.*not_a_mesh\.stl"):
        pybullet_urdf_text(robot)


# --- RelativeKinematics -------------------------------------------------------------------


@pytest.mark.parametrize("rows", ["xy", None, 1, (0.5,), (0, 0), (True,), ()])
def test_relative_rows_checked(humanoid, rows):
    # (0.5,) was truncated to (0,), (0, 0) accepted, "xy" and None gave bare Python errors
    with pytest.raises(ParameterError, match="rows must be distinct components 0, 1, 2"):
        RelativeKinematics(humanoid, "r_hand", rows=rows)


def test_relative_rows_still_accept_integers(humanoid):
    rel = RelativeKinematics(humanoid, "r_hand", rows=(2, np.int64(0)))
    assert rel.position(humanoid.kinematics(humanoid.q_home)).x.shape == (2,)


def test_relative_robot_must_be_a_robot():
    with pytest.raises(ParameterError, match="robot must be a Robot"):
        RelativeKinematics("humanoid", "r_hand")


def test_relative_effector_and_com_bodies_exclusive(humanoid):
    with pytest.raises(ParameterError, match="not both"):
        RelativeKinematics(humanoid, "r_hand", com_bodies=["r_hand"])


@pytest.mark.parametrize("param", ["effector_axis", "reference_axis"])
@pytest.mark.parametrize(
    "value, message", [([0, 0, 0], "nonzero"), ([0, 0, float("nan")], "finite"), ([0, 1], "3 element")]
)
def test_relative_axes_checked(humanoid, param, value, message):
    with pytest.raises(ParameterError, match=f"parameter '{param}'.*{message}"):
        RelativeKinematics(humanoid, "r_hand", **{param: value})


def test_relative_axis_normalised(humanoid):
    kin = humanoid.kinematics(humanoid.q_home)
    unit = RelativeKinematics(humanoid, "r_hand", "head", effector_axis=[0, 0, 1], reference_axis=[1, 0, 0])
    long = RelativeKinematics(humanoid, "r_hand", "head", effector_axis=[0, 0, 5], reference_axis=[2, 0, 0])
    np.testing.assert_allclose(long.inclination(kin).x, unit.inclination(kin).x, atol=1e-12)


@pytest.mark.parametrize("method", ["position", "euler", "pose", "transform", "rotation"])
def test_relative_methods_check_the_kinematics(humanoid, method):
    rel = RelativeKinematics(humanoid, "r_hand", "head")
    with pytest.raises(ParameterError, match="expected a Kinematics"):
        getattr(rel, method)(None)
    g1_like = af.load_robot("humanoid")  # the same file, another robot object
    with pytest.raises(ParameterError, match="not of the robot"):
        getattr(rel, method)(g1_like.kinematics(g1_like.q_home))


# --- sweeps -------------------------------------------------------------------------------


def _sweep(tmp_path, axes):
    f = tmp_path / "s.toml"
    f.write_text('[sweep]\nscenario = "demo"\n' + axes)
    return f


def test_sweep_grid_with_too_many_values(tmp_path):
    # num = 10**11 tried to allocate 745 GiB: an internal error (exit 3)
    f = _sweep(
        tmp_path,
        '[[sweep.axes]]\nkey = "tasks.reach.schedule.1.target.0"\n'
        "grid = { start = 0.1, stop = 0.5, num = 100000000000 }\n",
    )
    with pytest.raises(SweepError, match=r"key 'num' must be an integer ≥ 1 \(and ≤ 1000000\)"):
        load_sweep(f)


def test_sweep_grid_of_too_many_variants(tmp_path):
    axes = "".join(
        f'[[sweep.axes]]\nkey = "tasks.reach.schedule.1.target.{i}"\ngrid = {{ start = 0.1, stop = 0.5, num = 1000 }}\n'
        for i in range(3)
    )
    with pytest.raises(SweepError, match=r"1000000000 variants \(1000 × 1000 × 1000\), more than 1000000"):
        load_sweep(_sweep(tmp_path, axes))


def test_sweep_empty_key_named_as_the_key(tmp_path):
    # was reported as a bad 'name' (the name defaults to the key)
    f = _sweep(tmp_path, '[[sweep.axes]]\nkey = ""\nvalues = [0.1]\n')
    with pytest.raises(SweepError, match="key 'key': is required"):
        load_sweep(f)


def test_sweep_workers_capped_at_the_variant_count(tmp_path, monkeypatch):
    # --workers 100000 started a local cluster of 100000 processes for one variant
    from actionframes.sweep import execution as sweep_run

    f = _sweep(tmp_path, '[[sweep.axes]]\nkey = "simulation.control_rate"\nvalues = [1000]\n')
    sweep = load_sweep(f)
    asked = []

    def fake_connect(scheduler, workers):
        asked.append(workers)
        raise SweepError("stop here")

    monkeypatch.setattr(sweep_run, "connect", fake_connect)
    monkeypatch.setattr(sweep_run, "warm_up", lambda: None)
    result = sweep_run.run_sweep(sweep, tmp_path / "out", workers=100000, physics=False)
    assert asked == []  # one variant: run in this process, no cluster at all
    assert result is not None


def test_every_error_here_is_of_the_family():
    for cls in (ParameterError, URDFError, SweepError):
        assert issubclass(cls, ActionFramesError)


# --- the README's "Your own robot" runs as written ----------------------------------------


def test_readme_own_robot_example_runs():
    # it named files nobody has ("g1_29dof.urdf", "~/ros_ws/src"): an error word for word
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    code = re.search(r"## Your own robot\n.*?```python\n(.*?)```", readme, flags=re.S).group(1)
    scope: dict = {"actionframes": af}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["g1"].placed_standing and abs(scope["g1"].q_home[2] - 0.7919) < 1e-4
    assert len(scope["talos"].collision_exclusions) == 459


# --- distances, placement, plans ----------------------------------------------------------

_TET = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])


@pytest.mark.parametrize(
    "pose, message",
    [
        ((np.eye(3), np.array([np.nan, 0, 0])), "must be finite"),  # gave a NaN distance
        ((np.eye(3), np.zeros(2)), r"must be a pair \(R \(3, 3\), p \(3,\)\)"),
        (None, "must be a pair"),
        ((np.zeros((3, 3)), np.zeros(3)), "not a rotation matrix"),  # gave -0.1 for a sphere 3 m away
        ((np.diag([1.0, 1.0, -1.0]), np.zeros(3)), "not a rotation matrix"),
    ],
)
def test_closest_points_pose_checked(pose, message):
    from actionframes.collision.distance import closest_points
    from actionframes.model.geometry import ConvexMesh, Sphere

    with pytest.raises(ParameterError, match=f"pose_b.*{message}|{message}.*pose_b|R of pose_b is {message}"):
        closest_points(ConvexMesh(_TET), (np.eye(3), np.zeros(3)), Sphere(0.1), pose)


def test_closest_points_still_measures():
    from actionframes.collision.distance import closest_points
    from actionframes.model.geometry import ConvexMesh, Sphere

    far = closest_points(ConvexMesh(_TET), np.eye(4), Sphere(0.1), (np.eye(3), np.array([3.0, 0, 0])))
    assert abs(far.distance - 1.9) < 1e-9


def test_convex_mesh_of_text():
    from actionframes.model.geometry import ConvexMesh

    with pytest.raises(ParameterError, match=r"vertices must be \(k, 3\) finite numbers"):
        ConvexMesh("abc")


@pytest.mark.parametrize("level", ["no", 0, None])
def test_standing_level_must_be_a_bool(humanoid, level):
    from actionframes.model.placement import standing_configuration

    with pytest.raises(ParameterError, match="level must be True, False or"):
        standing_configuration(humanoid, humanoid.q_home, level=level)


def test_plan_of_non_tasks(humanoid):
    from actionframes.control._plan import DescriptorPlan
    from actionframes.registry import load_task

    with pytest.raises(ParameterError, match="every task must be a Task, got int 1"):
        DescriptorPlan([1, 2])
    with pytest.raises(ParameterError, match="every task must be a Task, got str"):
        DescriptorPlan([load_task("position")(humanoid, effector="r_hand"), "reach"])


# --- the physics check's validators -------------------------------------------------------


def test_collisions_validator_pair_of_one_body():
    # ran, and failed the check (exit 1): a body always touches itself
    from actionframes.physics.validators.collisions import CollisionValidator

    with pytest.raises(ParameterError, match=r"pair \['r_hand', 'r_hand'\] names the same body twice"):
        CollisionValidator(pairs=[["r_hand", "r_hand"]])


@pytest.mark.parametrize(
    "key, value, message",
    [
        ("feet", "l_foot", "feet must be a list of body names"),  # read as bodies 'l', '_', 'f', ...
        ("planted", "l_foot", "planted must be a list of body names"),
        ("feet", [], r"feet = \[\] names no body"),  # blamed on the floor contacts
        ("feet", [1], "feet must be a list of body names"),
    ],
)
def test_balance_validator_feet_checked(key, value, message):
    from actionframes.physics.validators.balance import BalanceValidator

    with pytest.raises(ParameterError, match=message):
        BalanceValidator(**{key: value})


def test_balance_validator_nothing_planted_allowed():
    from actionframes.physics.validators.balance import BalanceValidator

    assert BalanceValidator(planted=[]).planted == []


# --- package:// URIs ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "uri, message",
    [
        ("package://", "expected package://PKG/path"),  # found "package ''" at / (looked at /)
        ("package:///", "expected package://PKG/path"),
        ("package://pkg", "expected package://PKG/path"),
        ("http://example.com/arm.stl", "unsupported URI scheme 'http'"),
    ],
)
def test_malformed_uris(tmp_path, uri, message):
    from actionframes.model.packages import resolve_uri

    with pytest.raises(URDFError, match=message):
        resolve_uri(uri, urdf_path=tmp_path / "r.urdf", what="collision mesh of link 'arm'")


@pytest.mark.parametrize("uri", [5, None])
def test_uri_of_another_type(uri):
    from actionframes.model.packages import resolve_uri

    with pytest.raises(ParameterError, match="the URI must be a string"):
        resolve_uri(uri)


# --- scenario keys [robot] package_dirs and srdf ------------------------------------------


def test_scenario_package_dirs_entry_that_is_a_file(tmp_path):
    from actionframes.errors import ScenarioError
    from actionframes.scenario.definition import load

    (tmp_path / "a_file").write_text("")
    (tmp_path / "folder.srdf").mkdir()
    s = tmp_path / "s.toml"
    body = '[simulation]\nduration = 0.1\n[[tasks]]\nname = "f"\ntype = "pose"\neffector = "l_sole"\n'
    s.write_text('[robot]\nname = "humanoid"\npackage_dirs = ["a_file"]\n' + body)
    with pytest.raises(ScenarioError, match=r"key 'package_dirs': is a file, not a folder: '.*a_file'"):
        load(s)
    s.write_text('[robot]\nname = "humanoid"\nsrdf = "folder.srdf"\n' + body)
    with pytest.raises(ScenarioError, match=r"key 'srdf': is a folder, not a file '.*folder.srdf'"):
        load(s)
