"""``actionframes run`` and ``actionframes demo``: verdict table, report, pictures, exit status."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

from actionframes import cli
from actionframes.report import render

SHORT = """
[robot]
name = "humanoid"

[simulation]
duration = 0.6
control_rate = 240
physics_rate = 240
{extra}

[[tasks]]
name = "left_foot"
type = "pose"
effector = "l_sole"

[[tasks]]
name = "right_foot"
type = "pose"
effector = "r_sole"

[[tasks]]
name = "cog"
type = "com"
reference = "support"
components = "xy"

[[tasks]]
name = "reach"
type = "position"
effector = "r_hand_tip"
{reach}
"""
REACH = "schedule = [{ time = 0.1, target = [0.2, -0.22, 0.8], duration = 0.4 }]"


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def short(tmp_path, extra="", reach=REACH, name="s.toml"):
    return write(tmp_path, SHORT.format(extra=extra, reach=reach), name)


def test_run_passes_writes_report_and_picture(tmp_path, capsys):
    scenario = short(tmp_path)
    report, picture = tmp_path / "r.json", tmp_path / "p.png"
    code = cli.main(["run", scenario, "--report", str(report), "--render", str(picture), "--frames", "3"])
    out, err = capsys.readouterr()
    assert code == 0, out
    progress = [line for line in err.splitlines() if not line.startswith("compiling kernels")]
    assert 9 <= len(progress) <= 10 and all(line.startswith("s.toml: ") for line in progress), err  # every 10 %
    assert progress[-1].startswith("s.toml: 100% after ")
    assert "balance" in out and "collisions" in out and "tracking" in out and "all checks pass" in out
    data = json.loads(report.read_text())
    assert data["passed"] is True
    assert [v["name"] for v in data["verdicts"]] == ["balance", "collisions", "tracking", "goals"]
    assert data["versions"]["pybullet"] and data["versions"]["actionframes"]
    assert data["scenario"]["content"]["robot"] == {"name": "humanoid"}
    assert set(data["tasks"]) == {"left_foot", "right_foot", "cog", "reach"}
    assert len(data["series"]["tasks"]["reach.error"]) == len(data["series"]["tasks"]["t"])
    assert data["tasks"]["reach"]["max_error"] > 0.05 > data["tasks"]["reach"]["final_error"]
    image = render.read_png(picture)
    assert image.shape == (360, 3 * 480 + 2 * 4, 3)


def test_a_schedule_blends_a_task_in_and_the_report_has_task_values(tmp_path):
    from actionframes.run import runner
    from actionframes.scenario import definition as scenario

    text = SHORT.format(extra="", reach="") + textwrap.dedent("""
        [[tasks]]
        name = "pan"
        type = "joint"
        joints = "head_pan"
        target = [0.4]
        trajectory = "step"
        activation = 0.0
        schedule = [{ time = 0.3, activation = 1.0, duration = 0.1 }]
    """)
    result = runner.run(scenario.parse(text, path=str(tmp_path / "blend.toml")), physics=False)
    series = result.report["series"]["tasks"]
    t = series["t"]
    pan = [v[0] for v in series["pan.value"]]
    assert len(pan) == len(t) and len(series["cog.value"][0]) == 2
    before = [p for tt, p in zip(t, pan) if tt < 0.3]
    assert max(abs(p) for p in before) < 1e-9  # inactive: the pan stays where it was
    assert pan[-1] == pytest.approx(0.4, abs=0.02)  # active: it went to its target
    assert series["pan.error"][-1] == pytest.approx(abs(0.4 - pan[-1]), abs=1e-6)


def test_the_same_scenario_gives_the_same_report(tmp_path):
    scenario = short(tmp_path)
    reports = []
    for k in range(2):
        path = tmp_path / f"r{k}.json"
        assert cli.main(["run", scenario, "--report", str(path)]) == 0
        reports.append(path.read_bytes())
    assert reports[0] == reports[1]


def test_a_failed_physics_check_exits_1(tmp_path, capsys):
    scenario = short(tmp_path, extra="motors = false")
    assert cli.main(["run", scenario]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "fell" in out


def test_no_physics_runs_the_controller_only(tmp_path, capsys):
    assert cli.main(["run", short(tmp_path), "--no-physics"]) == 0
    out = capsys.readouterr().out
    assert "no physics: only the goals, on the controller's state" in out and "goals" in out
    assert "balance" not in out


@pytest.mark.parametrize(
    ("case", "text", "culprit"),
    [
        ("bad TOML", "[robot\nname = 'humanoid'", "not valid TOML"),
        (
            "unknown task type",
            SHORT.format(extra="", reach=REACH).replace('type = "com"', 'type = "cog"'),
            "key 'type': unknown task type 'cog'",
        ),
        ("unknown body", SHORT.format(extra="", reach=REACH).replace('"r_hand_tip"', '"r_hand_top"'), "key 'effector'"),
        (
            "target of the wrong length",
            SHORT.format(extra="", reach=REACH.replace("-0.22, 0.8", "-0.22")),
            "key 'schedule[0].target': must have 3 element(s)",
        ),
        ("NaN", SHORT.format(extra="gravity = nan", reach=REACH), "simulation.gravity: must be a finite number"),
        (
            "unknown validator body",
            SHORT.format(extra="", reach=REACH) + '[validators]\ncollisions = { allowed = [["r_hand", "bal"]] }',
            "[validators] collisions",
        ),
    ],
    ids=lambda v: v if isinstance(v, str) and len(v) < 30 else None,
)
def test_malformed_scenarios_exit_2_with_one_line(tmp_path, capsys, case, text, culprit):
    path = write(tmp_path, text, "bad.toml")
    assert cli.main(["run", path]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = [line for line in err.strip().splitlines() if not line.startswith("compiling kernels")]  # a first run
    assert len(lines) == 1, err
    assert lines[0].startswith("actionframes: error: ") and "bad.toml" in lines[0]
    assert culprit in lines[0], lines[0]
    assert "Traceback" not in err


def test_from_a_shell_the_error_is_one_line_without_banner(tmp_path):
    path = write(
        tmp_path,
        "[robot]\nname = 'humanoid'\n[[tasks]]\ntype = 'position'\neffector = 'r_hand'\ntarget = [0.1, 0.2]\n",
        "bad.toml",
    )
    proc = subprocess.run(
        [sys.executable, "-m", "actionframes.cli", "run", path], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "key 'target'" in proc.stderr, proc.stderr


def test_missing_scenario_and_bad_output_folder(tmp_path, capsys):
    assert cli.main(["run", str(tmp_path / "none.toml")]) == 2
    assert "no such scenario file" in capsys.readouterr().err
    assert cli.main(["run", short(tmp_path), "--report", str(tmp_path / "no" / "r.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_demo_runs_and_passes(tmp_path, capsys):
    report = tmp_path / "demo.json"
    assert cli.main(["demo", "--report", str(report)]) == 0
    out = capsys.readouterr().out
    assert "all checks pass" in out
    data = json.loads(report.read_text())
    assert data["scenario"]["file"].endswith("demo.toml")
    assert all(v["passed"] for v in data["verdicts"])


# -- the physics cases of the issue, through the controller ---------------------------------
SCENARIOS = __import__("pathlib").Path(__file__).parent / "scenarios"


def verdicts_of(name):
    from actionframes.run import runner
    from actionframes.scenario import definition as scenario

    result = runner.run(scenario.load(SCENARIOS / name))
    return result, {v.name: v for v in result.verdicts}


@pytest.mark.parametrize("name", ["quiet_stand.toml", "weight_shift.toml"])
def test_quiet_stand_and_slow_weight_shift_pass(name, capsys):
    assert cli.main(["run", str(SCENARIOS / name)]) == 0
    result, verdicts = verdicts_of(name)
    assert result.passed
    assert verdicts["balance"].figures["min_cop_margin"] > 0.05
    if name == "weight_shift.toml":
        assert verdicts["balance"].series["com_y"].min() < -0.035  # the weight did move


def test_motors_off_falls(capsys):
    assert cli.main(["run", str(SCENARIOS / "motors_off.toml")]) == 1
    _, verdicts = verdicts_of("motors_off.toml")
    assert verdicts["balance"].figures["fell"]


def test_sway_too_fast_fails_the_margin_before_the_fall(capsys):
    assert cli.main(["run", str(SCENARIOS / "sway_too_fast.toml")]) == 1
    _, verdicts = verdicts_of("sway_too_fast.toml")
    f = verdicts["balance"].figures
    assert f["cop_margin_failed_at"] is not None and f["fell_at"] is not None
    assert f["cop_margin_failed_at"] < f["fell_at"] - 0.5


def test_hand_into_torso_is_reported_as_self_collision(capsys):
    assert cli.main(["run", str(SCENARIOS / "hand_into_torso.toml")]) == 1
    out = capsys.readouterr().out
    assert "collisions  FAIL" in out and "upper_body" in out
    _, verdicts = verdicts_of("hand_into_torso.toml")
    assert verdicts["balance"].passed
    pairs = [tuple(e["bodies"]) for e in verdicts["collisions"].events]
    assert any("upper_body" in p and ("r_hand" in p or "r_forearm" in p) for p in pairs), pairs
    assert verdicts["collisions"].figures["min_distances"]["r_hand|upper_body"] <= 0.0
    # the controller put the hand tip inside the torso; the body in the physics stopped it: a missed goal
    goals = verdicts["goals"]
    assert not goals.passed and goals.figures["failed_tasks"] == ["reach"]
    worst = goals.figures["worst"]
    assert worst["error"] > 0.1 and worst["controller_error"] < 1e-3 and worst["source"] == "physics"


def test_free_objects_follow_their_schedule_and_held_ones_the_hand(tmp_path):
    from actionframes.run import runner
    from actionframes.scenario import definition as scenario

    text = SHORT.format(extra="", reach="") + textwrap.dedent("""
        [[objects]]
        name = "ball"
        shape = "sphere"
        radius = 0.04
        position = [0.5, 0.3, 0.9]
        free = true
        schedule = [{ time = 0.3, position = [0.6, 0.4, 1.0] }]

        [[objects]]
        name = "cup"
        shape = "cylinder"
        radius = 0.03
        length = 0.08
        parent = "l_hand_tip"
        position = [0.04, 0.0, 0.0]
        mass = 0.1
    """)
    result = runner.run(scenario.parse(text, path=str(tmp_path / "objects.toml")))
    assert result.passed, runner.summary(result)
    final = result.report["final_q"]
    assert (final["ball_x"], final["ball_y"], final["ball_z"]) == pytest.approx((0.6, 0.4, 1.0))
    collisions = next(v for v in result.verdicts if v.name == "collisions")
    assert ["cup", "l_hand_tip"] in collisions.figures["allowed_by_default"]


@pytest.mark.parametrize("frames", ["0", "33", "1000000000"])
def test_frames_out_of_range_is_bad_input_before_the_run(tmp_path, capsys, frames):
    """A billion frames used to start the run and exhaust the memory."""
    code = cli.main(["run", short(tmp_path), "--render", str(tmp_path / "p.png"), "--frames", frames])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err == f"actionframes: error: --frames must be in [1, 32], got {frames}\n"
