"""The sample third-party plugin package (examples/plugin_example), used through the registry.

CI installs it next to actionframes (`pip install ".[test]" ./examples/plugin_example`).
"""

from __future__ import annotations

import importlib.metadata as md
import json

import pytest

import actionframes
from actionframes import cli, registry
from actionframes.testing import check_plugin_class, check_task_jacobian

try:
    md.distribution("actionframes-example")
except md.PackageNotFoundError:  # pragma: no cover - CI installs it
    pytest.skip(
        "the sample plugin package is not installed (pip install ./examples/plugin_example)", allow_module_level=True
    )


@pytest.fixture(autouse=True)
def _clean(monkeypatch):
    monkeypatch.delenv(registry.DISABLE_ENV, raising=False)
    monkeypatch.delenv(registry.ALLOW_ENV, raising=False)
    registry.refresh()


def test_found_by_name_with_its_distribution():
    records = [r for r in registry.find(registry.TASKS) if r.name == "height"]
    assert [(r.distribution, r.version, r.target) for r in records] == [
        ("actionframes-example", md.version("actionframes-example"), "actionframes_example.height:HeightTask")
    ]
    assert not records[0].builtin


def test_passes_the_conformance_checks(robot):
    Height = registry.load_task("height")
    check_plugin_class(Height, registry.TASKS)
    report = check_task_jacobian(Height(robot, body="head", point=(0.06, 0.0, 0.05)), robot, configurations=5, seed=0)
    assert report.passed and report.configurations == 5


def test_listed_by_the_plugins_command(capsys):
    assert cli.main(["plugins", "--json"]) == 0
    tasks = json.loads(capsys.readouterr().out)["groups"]["actionframes.tasks"]
    (entry,) = [e for e in tasks if e["name"] == "height"]
    assert entry["distribution"] == "actionframes-example" and entry["error"] is None
    assert [p["name"] for p in entry["parameters"]] == ["body", "point", "reference", "target", "weight"]
    assert all(p["description"] for p in entry["parameters"])


def test_left_out_when_autoload_is_disabled(monkeypatch):
    monkeypatch.setenv(registry.DISABLE_ENV, "1")
    assert "height" not in registry.available(registry.TASKS)
    with pytest.raises(actionframes.UnknownNameError, match="provided by actionframes-example, which is not loaded"):
        registry.load_task("height")
    monkeypatch.setenv(registry.ALLOW_ENV, "actionframes_example")
    assert "height" in registry.available(registry.TASKS)


def test_used_by_the_whole_body_controller(robot):
    """The third-party task next to built-ins in one solve: the humanoid crouches until its
    head is 5 cm lower, feet and balance held."""
    from actionframes.control.controller import Controller

    Height = registry.load_task("height")
    head_home = robot.kinematics(robot.q_home).position("head")[2]
    ctrl = Controller(robot)
    ctrl.add_task("left_foot", registry.load_task("pose")(robot, effector="l_sole"))
    ctrl.add_task("right_foot", registry.load_task("pose")(robot, effector="r_sole"))
    ctrl.add_task("balance", registry.load_task("com")(robot, reference="support", components="xy"), target=[0.0, 0.0])
    ctrl.add_task("head", Height(robot, body="head"), target=[head_home - 0.05])
    for _ in range(300):
        step = ctrl.step(0.01)
    assert abs(step.errors["head"][0]) < 1e-4
    assert max(abs(step.errors[name]).max() for name in ("left_foot", "right_foot", "balance")) < 1e-4


def test_used_by_name_in_a_scenario(tmp_path, capsys):
    scenario = tmp_path / "crouch.toml"
    scenario.write_text(
        """
[robot]
name = "humanoid"
[simulation]
duration = 1.0
control_rate = 100
[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"
[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"
[[tasks]]
name = "head"
type = "height"
body = "head"
schedule = [{ time = 0.0, target = [1.15], duration = 0.8 }]
"""
    )
    report = tmp_path / "report.json"
    assert cli.main(["run", str(scenario), "--no-physics", "--report", str(report)]) == 0
    head = json.loads(report.read_text())["tasks"]["head"]
    assert head["type"] == "height" and head["initial_error"] > 0.03
    assert head["final_error"] < 1e-3
