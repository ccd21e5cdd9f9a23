"""`actionframes plugins [--json]`, `actionframes info ROBOT`, and how errors reach the user."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pybullet_data
import pytest

import actionframes
from actionframes import cli, registry
from actionframes.errors import ParameterError
from actionframes.testing import fake_distribution

PLUGIN_SOURCE = '''
    import numpy as np
    from actionframes.descriptors.criterion import Criterion, CriterionValue


    class Rest(Criterion):
        """Squared distance to a rest posture.

        Args:
            posture: the rest posture, (dof,) [rad].
            scale: divides the distance [rad].
        """

        def __init__(self, robot, *, posture=None, scale: float = 2.0, weight: float = 1.0):
            super().__init__(robot, weight=weight)
            self.posture, self.scale = posture, scale

        def evaluate(self, kin):
            return CriterionValue(0.0, np.zeros(0))
'''


@pytest.fixture(autouse=True)
def _clean(monkeypatch):
    monkeypatch.delenv(registry.DISABLE_ENV, raising=False)
    monkeypatch.delenv(registry.ALLOW_ENV, raising=False)
    registry.refresh()
    yield
    registry.refresh()


@pytest.fixture
def extra_plugins(tmp_path, monkeypatch):
    """Add fake distributions to the installed ones: a good criterion and a broken task."""
    site = tmp_path / "site"
    monkeypatch.syspath_prepend(str(site))
    fakes = [
        fake_distribution(
            site,
            "cli-good",
            "3.1",
            {registry.CRITERIA: {"rest_fake": "cli_good_mod:Rest"}},
            {"cli_good_mod": PLUGIN_SOURCE},
        ),
        fake_distribution(site, "cli-broken", "0.0.1", {registry.TASKS: {"broken_fake": "cli_missing_mod:Nope"}}),
    ]
    real = registry._installed_distributions
    monkeypatch.setattr(registry, "_installed_distributions", lambda: [*real(), *fakes])
    yield fakes
    sys.modules.pop("cli_good_mod", None)


def run(capsys, *argv):
    rc = cli.main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


# -- plugins --json ---------------------------------------------------------------------------
def test_plugins_json_lists_the_builtins_of_all_three_groups(capsys):
    rc, out, err = run(capsys, "plugins", "--json")
    data = json.loads(out)
    assert rc == 0, err
    assert list(data["groups"]) == ["actionframes.tasks", "actionframes.criteria", "actionframes.frames"]
    assert data["errors"] == 0 and data["autoload"] is None
    for group in registry.GROUPS:
        builtins = [r for r in registry.find(group) if r.builtin]
        listed = {(e["name"], e["value"]) for e in data["groups"][group] if e["builtin"]}
        assert listed == {(r.name, r.target) for r in builtins}
        for entry in data["groups"][group]:
            assert entry["error"] is None
            assert set(entry) >= {"name", "distribution", "version", "value", "summary", "parameters"}


def test_plugins_json_describes_parameters_and_reports_a_broken_plugin(capsys, extra_plugins):
    rc, out, err = run(capsys, "plugins", "--json")
    assert rc == 1
    assert err == "actionframes: 1 plugin(s) could not be loaded\n"
    data = json.loads(out)
    assert data["errors"] == 1
    (rest,) = [e for e in data["groups"]["actionframes.criteria"] if e["name"] == "rest_fake"]
    assert rest == {
        "name": "rest_fake",
        "distribution": "cli-good",
        "version": "3.1",
        "value": "cli_good_mod:Rest",
        "builtin": False,
        "summary": "Squared distance to a rest posture.",
        "parameters": [
            {
                "name": "posture",
                "kind": "keyword",
                "required": False,
                "default": None,
                "annotation": "",
                "description": "the rest posture, (dof,) [rad].",
            },
            {
                "name": "scale",
                "kind": "keyword",
                "required": False,
                "default": 2.0,
                "annotation": "float",
                "description": "divides the distance [rad].",
            },
            {
                "name": "weight",
                "kind": "keyword",
                "required": False,
                "default": 1.0,
                "annotation": "float",
                "description": "factor on cost and gradient (> 0).",
            },
        ],
        "error": None,
    }
    (broken,) = [e for e in data["groups"]["actionframes.tasks"] if e["name"] == "broken_fake"]
    assert broken["error"] == (
        "cli-broken[broken_fake] (actionframes.tasks): cannot import cli_missing_mod:Nope: "
        "ModuleNotFoundError: No module named 'cli_missing_mod'"
    )
    assert broken["parameters"] == []


def test_plugins_table(capsys, extra_plugins):
    rc, out, err = run(capsys, "plugins")
    assert rc == 1
    lines = out.splitlines()
    for group in registry.GROUPS:
        assert any(line.startswith(group + " (") for line in lines)
    i = next(k for k, line in enumerate(lines) if line.split()[:1] == ["rest_fake"])
    assert lines[i].split() == ["rest_fake", "cli-good", "3.1", "cli_good_mod:Rest"]
    assert lines[i + 1].strip() == "Squared distance to a rest posture."
    assert lines[i + 2].strip() == "parameters: posture=None, scale=2.0, weight=1.0"
    j = next(k for k, line in enumerate(lines) if line.split()[:1] == ["broken_fake"])
    assert lines[j + 1].strip() == (
        "ERROR: cli-broken[broken_fake] (actionframes.tasks): cannot import cli_missing_mod:Nope: "
        "ModuleNotFoundError: No module named 'cli_missing_mod'"
    )


def test_plugins_with_autoload_disabled_lists_what_was_left_out(capsys, extra_plugins, monkeypatch):
    monkeypatch.setenv(registry.DISABLE_ENV, "1")
    rc, out, err = run(capsys, "plugins", "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert data["autoload"] == "ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD=1"
    assert all(e["builtin"] for g in data["groups"].values() for e in g)
    assert {(e["distribution"], e["name"]) for e in data["excluded"]} >= {
        ("cli-good", "rest_fake"),
        ("cli-broken", "broken_fake"),
    }
    rc, out, _ = run(capsys, "plugins")
    assert rc == 0
    assert "not loaded because ACTIONFRAMES_DISABLE_PLUGIN_AUTOLOAD=1: " in out
    assert "cli-broken[broken_fake] (actionframes.tasks)" in out


def test_plugins_allow_list(capsys, extra_plugins, monkeypatch):
    monkeypatch.setenv(registry.ALLOW_ENV, "cli_good")
    rc, out, err = run(capsys, "plugins", "--json")
    assert rc == 0, err
    data = json.loads(out)
    assert "rest_fake" in {e["name"] for e in data["groups"]["actionframes.criteria"]}
    assert "broken_fake" not in {e["name"] for e in data["groups"]["actionframes.tasks"]}


# -- errors reach the user as one line, exit 2 ------------------------------------------------
def test_unknown_robot_is_one_line_exit_2(capsys):
    rc, out, err = run(capsys, "info", "no-such-robot")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("actionframes: error: unknown robot 'no-such-robot'")
    assert "Traceback" not in err


def test_multi_line_error_is_folded_onto_one_line(capsys, monkeypatch):
    def load_robot(name):
        raise ParameterError("first line\n  second line")

    monkeypatch.setattr(actionframes, "load_robot", load_robot, raising=False)
    rc, out, err = run(capsys, "info", "whatever")
    assert (rc, out, err) == (2, "", "actionframes: error: first line; second line\n")


def test_usage_errors_exit_2(capsys):
    rc, _, err = run(capsys)
    assert rc == 2 and "the following arguments are required: COMMAND" in err
    rc, _, err = run(capsys, "plugins", "--jsn")
    assert rc == 2 and "unrecognized arguments: --jsn" in err
    rc, out, _ = run(capsys, "--help")
    assert rc == 0 and "plugins" in out and "info" in out


def test_console_process_never_prints_a_traceback(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint", encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "actionframes.cli", "info", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.startswith("actionframes: error: ") and proc.stderr.count("\n") == 1
    proc = subprocess.run(
        [sys.executable, "-m", "actionframes.cli", "plugins", "--json"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads(proc.stdout)["groups"]) == set(registry.GROUPS)


# -- info ROBOT -------------------------------------------------------------------------------
def fake_robot():
    return SimpleNamespace(
        name="stick",
        dof=3,
        joint_names=["base_z", "hip", "slide"],
        body_names=["world_link", "torso", "leg", "foot"],
        q_min=np.array([-np.inf, -np.pi / 2, 0.0]),
        q_max=np.array([np.inf, np.pi / 2, 0.25]),
        q_home=np.array([0.8, 0.0, 0.1]),
        mass=12.5,
        controlled=np.array([False, True, True]),
        joints=[SimpleNamespace(type="prismatic"), SimpleNamespace(type="revolute"), SimpleNamespace(type="prismatic")],
    )


def test_info_table(capsys, monkeypatch):
    monkeypatch.setattr(actionframes, "load_robot", lambda name: fake_robot(), raising=False)
    rc, out, err = run(capsys, "info", "stick")
    assert rc == 0 and err == ""
    lines = out.splitlines()
    assert lines[:5] == ["robot:   stick", "dof:     3 (2 controlled)", "bodies:  4", "mass:    12.500 kg", "joints:"]
    assert lines[5].split() == ["0", "base_z", "-inf", "..", "inf", "m", "home", "0.8", "(not", "controlled)"]
    assert lines[6].split() == ["1", "hip", "-1.571", "..", "1.571", "rad", "(-90.0°", "..", "90.0°)", "home", "0"]
    assert lines[7].split() == ["2", "slide", "0", "..", "0.25", "m", "home", "0.1"]


def test_info_json(capsys, monkeypatch):
    monkeypatch.setattr(actionframes, "load_robot", lambda name: fake_robot(), raising=False)
    rc, out, _ = run(capsys, "info", "stick", "--json")
    data = json.loads(out)
    assert rc == 0
    assert (data["name"], data["dof"], data["controlled_dof"], data["bodies"], data["mass"]) == ("stick", 3, 2, 4, 12.5)
    assert data["joints"][0] == {
        "name": "base_z",
        "type": "prismatic",
        "min": "-inf",
        "max": "inf",
        "home": 0.8,
        "controlled": False,
    }


def test_info_of_a_real_urdf(capsys):
    urdf = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    rc, out, err = run(capsys, "info", str(urdf))
    assert rc == 0, err
    robot = actionframes.load_robot(urdf)
    lines = out.splitlines()
    assert lines[0] == f"robot:   {robot.name}"
    assert lines[1] == f"dof:     {robot.dof} ({int(np.sum(robot.controlled))} controlled)"
    assert lines[3] == f"mass:    {robot.mass:.3f} kg"
    assert [line.split()[1] for line in lines[5 : 5 + robot.dof]] == list(robot.joint_names)


@pytest.fixture
def hostile_plugins(tmp_path, monkeypatch):
    """A distribution with a malformed entry point value and one whose module calls sys.exit(0)."""
    site = tmp_path / "site"
    monkeypatch.syspath_prepend(str(site))
    fakes = [
        fake_distribution(site, "cli-malformed", "0.1", {registry.TASKS: {"oops_fake": "no good!"}}),
        fake_distribution(
            site,
            "cli-exiting",
            "0.2",
            {registry.FRAMES: {"bye_fake": "cli_exit_mod:Bye"}},
            {"cli_exit_mod": "import sys\nsys.exit(0)"},
        ),
    ]
    real = registry._installed_distributions
    monkeypatch.setattr(registry, "_installed_distributions", lambda: [*real(), *fakes])
    yield fakes
    sys.modules.pop("cli_exit_mod", None)


def test_plugins_lists_a_malformed_and_an_exiting_plugin_as_broken(capsys, hostile_plugins):
    rc, out, err = run(capsys, "plugins")
    assert rc == 1
    assert err == "actionframes: 2 plugin(s) could not be loaded\n"
    assert "ERROR: cli-malformed[oops_fake] (actionframes.tasks): malformed entry point value 'no good!'" in out
    assert (
        "ERROR: cli-exiting[bye_fake] (actionframes.frames): cannot import cli_exit_mod:Bye: "
        "the module called sys.exit(0)" in out
    )
    assert "position" in out  # the built-ins are still listed


def test_a_malformed_plugin_does_not_break_a_scenario_that_does_not_use_it(tmp_path, capsys, hostile_plugins):
    scenario = tmp_path / "builtins_only.toml"
    scenario.write_text(
        '[robot]\nname = "humanoid"\n[simulation]\nduration = 0.02\ncontrol_rate = 100\n'
        'physics_rate = 100\n[[tasks]]\ntype = "position"\neffector = "r_hand"\n',
        encoding="utf-8",
    )
    rc, out, err = run(capsys, "run", str(scenario), "--no-physics")
    assert rc == 0, err
    assert "no physics: only the goals" in out
