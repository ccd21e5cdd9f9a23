"""``actionframes sweep``: sweep files, dotted keys, variants checked up front, results
streamed to disk, Dask (a real local cluster, a worker killed mid-sweep), resume, maps."""

from __future__ import annotations

import csv
import json
import os
import signal
import sys
import textwrap
import threading
import time
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from actionframes import cli
from actionframes.scenario.definition import parse
from actionframes.sweep import definition as sweep
from actionframes.sweep import execution as sweep_run

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]

SCENARIO = """
[robot]
name = "humanoid"

[simulation]
duration = {duration}
control_rate = {rate}
physics_rate = {rate}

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
schedule = [{{ time = 0.1, target = [0.25, -0.22, 0.85], duration = 0.4 }}]
"""

AXES = """
[[sweep.axes]]
key = "tasks.reach.schedule.0.target.0"
name = "x"
grid = { start = 0.2, stop = 0.29, num = 4 }

[[sweep.axes]]
key = "tasks.reach.schedule.0.target.2"
name = "z"
values = [0.8, 0.9]
"""


def write_sweep(tmp_path, head="", axes=AXES, duration=0.6, rate=240, name="sweep.toml") -> str:
    (tmp_path / "scenario.toml").write_text(SCENARIO.format(duration=duration, rate=rate), encoding="utf-8")
    text = '[sweep]\nscenario = "scenario.toml"\n' + textwrap.dedent(head) + textwrap.dedent(axes)
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def read_csv(path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def without_wall_time(rows):
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def reports(out) -> dict[str, dict]:
    return {
        p.stem: {k: v for k, v in json.loads(p.read_text()).items() if k != "wall_time"}
        for p in sorted(Path(out, "reports").glob("*.json"))
    }


def run_cli(capsys, *args) -> tuple[int, str, str]:
    status = cli.main(["sweep", *map(str, args)])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# ----------------------------------------------------------------------------------------
# the file: keys, values, TOML
# ----------------------------------------------------------------------------------------
def test_dotted_keys_address_tables_by_name_and_lists_by_index():
    data = {
        "simulation": {"duration": 1.0},
        "tasks": [
            {"name": "a", "target": [1.0, 2.0]},
            {"name": "reach", "schedule": [{"time": 0.0}, {"time": 1.0, "target": [0, 0, 0]}]},
        ],
    }
    out = sweep.apply(
        data,
        [
            ("tasks.reach.schedule.1.target.2", 0.9),
            ("tasks.0.target", [3.0]),
            ("simulation.control_rate", 240),
            ("render.width", 64),
        ],
    )
    assert out["tasks"][1]["schedule"][1]["target"] == [0, 0, 0.9]
    assert out["tasks"][0]["target"] == [3.0]
    assert out["simulation"] == {"duration": 1.0, "control_rate": 240}
    assert out["render"] == {"width": 64}  # an optional table the scenario leaves out
    assert data["tasks"][1]["schedule"][1]["target"] == [0, 0, 0]  # the original is untouched
    for key, words in [
        ("tasks.rech.target", ["no entry named 'rech'", "'reach'"]),
        ("tasks.reach.schedule.5.target", ["2 entries", "index 5"]),
        ("simulation.duration.x", ["is a number"]),
        ("robots.name", ["no table [robots]", "'robot'"]),
        ("tasks..target", ["not a dotted key"]),
    ]:
        with pytest.raises(KeyError) as info:
            sweep.apply(data, [(key, 1)])
        for w in words:
            assert w in info.value.args[0], (key, info.value.args[0])


def scenario_documents():
    paths = sorted(ROOT.glob("examples/*.toml")) + sorted(ROOT.glob("tests/scenarios/*.toml"))
    paths.append(Path(str(resources.files("actionframes") / "scenarios" / "demo.toml")))
    return [p for p in paths if "[sweep]" not in p.read_text(encoding="utf-8")]


@pytest.mark.parametrize("path", scenario_documents(), ids=lambda p: p.name)
def test_toml_written_back_reads_the_same(path):
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    text = sweep.toml_dumps(data)
    assert tomllib.loads(text) == data
    assert parse(text, path=path).tasks == parse(path.read_text(encoding="utf-8"), path=path).tasks


def test_toml_values_with_awkward_keys_and_strings():
    data = {
        "a b": {"x.y": 'quote " backslash \\ newline \n tab \t é', "n": -0.0, "e": 1e-300, "big": 12345678901234},
        "list": [[1, 2.5], [], [{"k": True}]],
    }
    assert tomllib.loads(sweep.toml_dumps(data)) == data


def test_axes_grid_random_zip_and_variant_order(tmp_path):
    path = write_sweep(
        tmp_path,
        head="seed = 7\n",
        axes="""
        [[sweep.axes]]
        key = "tasks.reach.schedule.0.target"
        name = "target"
        grid = { start = [0.2, -0.3, 0.8], stop = [0.3, -0.2, 0.9], num = 3 }
        [[sweep.axes]]
        key = "tasks.reach.schedule.0.duration"
        random = { low = 0.1, high = 0.2, num = 2 }
    """,
    )
    s = sweep.load(path)
    assert s.shape == (3, 2) and [v.id for v in s.variants] == [f"v{i:04d}" for i in range(6)]
    assert s.axes[0].values == (
        [0.2, -0.3, 0.8],
        [0.25, -0.25, 0.85],
        [0.3, -0.2, 0.9],
    )  # rounded, no 0.30000000000000004
    durations = s.axes[1].values
    assert durations == sweep.load(path).axes[1].values  # seeded
    assert all(0.1 <= d <= 0.2 for d in durations) and durations[0] != durations[1]
    assert [v.index for v in s.variants] == [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)]  # the first axis slowest
    reach = tomllib.loads(s.variants[3].text)["tasks"][3]["schedule"][0]
    assert reach["target"] == [0.25, -0.25, 0.85] and reach["duration"] == durations[1]

    other = write_sweep(
        tmp_path,
        head="seed = 8\n",
        axes="""
        [[sweep.axes]]
        key = "tasks.reach.schedule.0.duration"
        random = { low = 0.1, high = 0.2, num = 2 }
    """,
        name="other.toml",
    )
    assert sweep.load(other).axes[0].values != durations  # another seed, other samples

    zipped = write_sweep(tmp_path, head='combine = "zip"\n', axes=AXES.replace("num = 4", "num = 2"), name="zip.toml")
    z = sweep.load(zipped)
    assert z.shape == (2,) and [dict(v.values) for v in z.variants] == [{"x": 0.2, "z": 0.8}, {"x": 0.29, "z": 0.9}]


# ----------------------------------------------------------------------------------------
# bad input: exit 2, one line naming the culprit, nothing written
# ----------------------------------------------------------------------------------------
BAD = [
    (
        "unknown key",
        "",
        '[[sweep.axes]]\nkey = "tasks.rech.schedule.0.target"\nvalues = [[0.3, -0.2, 0.9]]\n',
        ["#1", "tasks.rech", "no entry named 'rech'", "'reach'"],
    ),
    (
        "unknown scenario key",
        "",
        '[[sweep.axes]]\nkey = "simulation.contol_rate"\nvalues = [240]\n',
        ["#1", "contol_rate", "variant v0000", "control_rate"],
    ),
    (
        "unknown task parameter",
        "",
        '[[sweep.axes]]\nkey = "tasks.reach.gian"\nvalues = [0.5]\n',
        ["#1", "gian", "variant v0000", "gain"],
    ),
    (
        "wrong value type",
        "",
        '[[sweep.axes]]\nkey = "simulation.control_rate"\nvalues = [240, "fast"]\n',
        ["#1", "simulation.control_rate", 'value "fast"', "variant v0001", "must be a number"],
    ),
    (
        "wrong target length",
        "",
        AXES + '[[sweep.axes]]\nkey = "tasks.reach.schedule.0.target"\n'
        'name = "t"\nvalues = [[0.3, -0.2, 0.9], [0.3, 0.2]]\n',
        ["#3", "value [0.3, 0.2]", "variant v0001", "3 element(s)"],
    ),
    (
        "empty axis",
        "",
        '[[sweep.axes]]\nkey = "simulation.control_rate"\nvalues = []\n',
        ["#1", "simulation.control_rate", "empty"],
    ),
    (
        "empty grid",
        "",
        '[[sweep.axes]]\nkey = "simulation.duration"\ngrid = { start = 0.2, stop = 0.3, num = 0 }\n',
        ["#1", "num", "≥ 1"],
    ),
    ("no axes", "", "", ["[[sweep.axes]]", "at least one axis"]),
    ("unknown sweep key", "workers = 2\n", AXES, ["[sweep] key 'workers'", "unknown key"]),
    ("zip of unequal axes", 'combine = "zip"\n', AXES, ["zip", "x 4", "z 2"]),
    (
        "interaction",
        "",
        '[[sweep.axes]]\nkey = "simulation.duration"\nvalues = [0.6, 0.3]\n'
        '[[sweep.axes]]\nkey = "tasks.reach.schedule.0.time"\nvalues = [0.1, 0.4]\n',
        ["variant v0003", "simulation.duration = 0.3", "schedule[0].time", "after the end"],
    ),
    (
        "unknown map figure",
        'map = ["balance.min_cop_margn"]\n',
        AXES,
        ["map", "min_cop_margn", "balance.min_cop_margin"],
    ),
]


@pytest.mark.parametrize("head,axes,words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_sweep_files_exit_2_with_one_line(tmp_path, capsys, head, axes, words):
    path = write_sweep(tmp_path, head=head, axes=axes)
    status, out, err = run_cli(capsys, path, "--out", tmp_path / "out", "--workers", "1")
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("actionframes: error: "), err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not (tmp_path / "out" / "results.csv").exists()


def test_unknown_scheduler_address_exits_2(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(sweep_run, "CONNECT_TIMEOUT", "1s")  # (nothing listens there: no need to wait 10 s)
    path = write_sweep(tmp_path)
    status, out, err = run_cli(
        capsys, path, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9", "--no-physics"
    )
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--scheduler tcp://127.0.0.1:9" in lines[0] and "cannot reach" in lines[0], err
    assert not (tmp_path / "out").exists()  # nothing written: the same command runs once the cluster is up


def test_bad_options_and_folders_exit_2(tmp_path, capsys):
    path = write_sweep(tmp_path)
    assert run_cli(capsys, path, "--out", tmp_path / "o", "--workers", "0")[0] == 2
    status, _, err = run_cli(capsys, path, "--out", tmp_path / "o", "--workers", "2", "--scheduler", "tcp://x:1")
    assert status == 2 and "not both" in err
    (tmp_path / "file").write_text("x")
    status, _, err = run_cli(capsys, path, "--out", tmp_path / "file", "--workers", "1")
    assert status == 2 and "is a file" in err


# ----------------------------------------------------------------------------------------
# running: in-process, outcomes, resume
# ----------------------------------------------------------------------------------------
def test_in_process_sweep_writes_rows_reports_map_and_progress(tmp_path, capsys):
    path = write_sweep(
        tmp_path,
        head='map = ["balance.min_cop_margin", "tasks.reach.final_error"]\n',
        axes=AXES
        + """
        [[sweep.axes]]
        key = "simulation.motors"
        name = "motors"
        values = [true, false]
    """,
    )
    out = tmp_path / "out"
    status, text, err = run_cli(capsys, path, "--out", out, "--workers", "1")
    assert status == 1  # the variants with the motors off fall: a check failed
    rows = read_csv(out / "results.csv")
    assert [r["variant"] for r in rows] == [f"v{i:04d}" for i in range(16)]
    assert list(rows[0])[:7] == ["variant", "x", "z", "motors", "status", "outcome", "passed"]
    assert {
        "balance",
        "balance.min_cop_margin",
        "collisions.violating_pairs",
        "tracking.max_joint_error",
        "tasks.reach.final_error",
        "tasks.cog.final_error",
        "wall_time",
        "error",
    } <= set(rows[0])
    for r in rows:
        assert (r["outcome"], r["passed"], r["balance"]) == (
            ("passed", "true", "pass") if r["motors"] == "true" else ("failed", "false", "FAIL")
        )
        record = json.loads((out / "reports" / f"{r['variant']}.json").read_text())
        assert record["report"]["tasks"]["reach"]["final_error"] == float(r["tasks.reach.final_error"])
        assert record["values"] == {"x": float(r["x"]), "z": float(r["z"]), "motors": r["motors"] == "true"}
        target = record["report"]["scenario"]["content"]["tasks"][3]["schedule"][0]["target"]
        assert target == [float(r["x"]), -0.22, float(r["z"])]  # the variant's own scenario ran
    assert {r["x"] for r in rows} == {"0.2", "0.23", "0.26", "0.29"}
    assert "16 of 16 variant(s) (4 × 2 × 2): 8 passed, 8 failed" in text
    assert "sweep: 16/16 done, 8 failed, 0 crashed, 0:00 left" in err  # the progress line
    picture = (out / "map.png").read_bytes()
    assert picture[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = _png_pixels(out / "map.png")  # outcome maps show both passed (green) and failed (red) cells
    for colour in ("#3a9d5d", "#d1495b"):
        rgb = np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)]) / 255
        assert (np.abs(pixels[..., :3] - rgb).max(axis=-1) < 0.02).sum() > 500, colour


def _png_pixels(path):
    import matplotlib.image

    return matplotlib.image.imread(str(path))


def test_crash_and_timeout_are_recorded_and_the_sweep_goes_on(tmp_path, capsys, monkeypatch):
    from actionframes.run import runner

    real = runner.run

    def flaky(scenario, **kw):  # (the sweep's warm-up runs first, with other scenarios)
        if _reach_target(scenario)[0] == 0.23:
            raise RuntimeError("solver exploded")
        return real(scenario, **kw)

    monkeypatch.setattr(runner, "run", flaky)
    path = write_sweep(tmp_path)
    status, text, err = run_cli(capsys, path, "--out", tmp_path / "out", "--workers", "1", "--no-physics")
    assert status == 3
    rows = {r["variant"]: r for r in read_csv(tmp_path / "out" / "results.csv")}
    assert len(rows) == 8
    crashed = {v for v, r in rows.items() if r["status"] == "3"}
    assert crashed == {"v0002", "v0003"}  # x = 0.23
    assert all(rows[v]["outcome"] == "crashed" and "RuntimeError: solver exploded" in rows[v]["error"] for v in crashed)
    assert all(r["outcome"] == "ran" and r["status"] == "0" for v, r in rows.items() if v not in crashed)
    assert "v0002 crashed: RuntimeError: solver exploded" in text

    monkeypatch.setattr(runner, "run", real)
    slow = write_sweep(tmp_path, head="timeout = 0.05\n", duration=3.0, rate=1000, name="slow.toml")
    status, text, err = run_cli(capsys, slow, "--out", tmp_path / "slow", "--workers", "1", "--no-physics")
    rows = read_csv(tmp_path / "slow" / "results.csv")
    assert status == 3 and len(rows) == 8
    assert all(r["outcome"] == "timeout" and r["status"] == "3" and "0.05 s" in r["error"] for r in rows)
    assert all(float(r["wall_time"]) < 1.0 for r in rows)  # stopped early, not after the 3 s run


def test_resume_runs_only_what_has_no_verdict(tmp_path, capsys):
    path = write_sweep(tmp_path)
    out = tmp_path / "out"
    assert run_cli(capsys, path, "--out", out, "--workers", "1", "--no-physics")[0] == 0
    full = read_csv(out / "results.csv")
    before = {p.name: p.stat().st_mtime_ns for p in (out / "reports").glob("*.json")}
    (out / "reports" / "v0001.json").unlink()  # never finished
    record = json.loads((out / "reports" / "v0005.json").read_text())
    record.update(status=3, outcome="crashed", error="worker lost", report=None)
    (out / "reports" / "v0005.json").write_text(json.dumps(record))  # crashed: runs again
    lines = (out / "results.csv").read_text().splitlines()
    (out / "results.csv").write_text("\n".join(lines[:4]) + "\nv0004,0.3")  # a half-written last row

    status, _, err = run_cli(capsys, path, "--out", out, "--workers", "1", "--no-physics")
    assert status == 2 and "--resume" in err  # a folder with results is never overwritten silently
    status, text, err = run_cli(capsys, path, "--out", out, "--workers", "1", "--no-physics", "--resume")
    assert status == 0
    after = {p.name: p.stat().st_mtime_ns for p in (out / "reports").glob("*.json")}
    rerun = {n for n in after if after[n] != before.get(n)}
    assert rerun == {"v0001.json", "v0005.json"}
    assert without_wall_time(read_csv(out / "results.csv")) == without_wall_time(full)
    assert "sweep: 8/8 done" in err

    changed = write_sweep(tmp_path, axes=AXES.replace("0.9]", "0.85]"), name="changed.toml")
    status, _, err = run_cli(capsys, changed, "--out", out, "--workers", "1", "--no-physics", "--resume")
    assert status == 2 and "different sweep" in err
    status, _, err = run_cli(capsys, path, "--out", out, "--workers", "1", "--resume")  # now with physics
    assert status == 2 and "different sweep" in err


# ----------------------------------------------------------------------------------------
# Dask
# ----------------------------------------------------------------------------------------
def test_local_dask_cluster_gives_the_in_process_results_row_for_row(tmp_path, capsys):
    pytest.importorskip("distributed")
    path = write_sweep(tmp_path)  # 8 variants with physics
    # (here the kernels may be compiled in this process, on the workers they are loaded from the
    # disk cache: the same to the last bit, test_kernel_cache.py)
    status_1, _, _ = run_cli(capsys, path, "--out", tmp_path / "one", "--workers", "1")
    status_2, text, err = run_cli(capsys, path, "--out", tmp_path / "two", "--workers", "2")
    one, two = read_csv(tmp_path / "one" / "results.csv"), read_csv(tmp_path / "two" / "results.csv")
    assert status_1 == status_2 == 0 and len(one) == 8
    assert without_wall_time(one) == without_wall_time(two)
    assert reports(tmp_path / "one") == reports(tmp_path / "two")
    assert all(float(r["wall_time"]) > 0 for r in two)
    assert "8 passed" in text


def _kill_a_busy_worker_mid_sweep(tmp_path, allowed_failures: int):
    """Run 8 variants on a 2-worker cluster, SIGKILL a worker running one; the sweep's result."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    path = write_sweep(tmp_path, duration=2.0, rate=1000)  # 8 variants of ~0.3 s without physics
    loaded = sweep.load(path)
    out = tmp_path / "out"
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures}),
        LocalCluster(
            n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=logging.CRITICAL
        ) as cluster,
        Client(cluster) as client,
    ):
        outcome: dict = {}

        def go():
            try:
                outcome["result"] = sweep_run.run_sweep(loaded, out, scheduler=cluster.scheduler_address, physics=False)
            except BaseException as exc:  # pragma: no cover - reported below
                outcome["error"] = exc

        thread = threading.Thread(target=go)
        thread.start()
        deadline = time.monotonic() + 120
        while not list(out.glob("reports/*.json")):  # the first variant is done, the others under way
            assert time.monotonic() < deadline and thread.is_alive(), outcome
            time.sleep(0.05)
        busy = next(w for w, keys in client.processing().items() if keys)
        pid = client.run(os.getpid, workers=[busy])[busy]
        os.kill(pid, signal.SIGKILL)  # mid-variant
        thread.join(timeout=180)
        assert pid not in client.run(os.getpid).values()  # the worker did die (and its nanny started another)
    assert not thread.is_alive() and "error" not in outcome, outcome
    result = outcome["result"]
    assert [r["variant"] for r in result.records] == [v.id for v in loaded.variants]
    assert len(read_csv(out / "results.csv")) == 8
    return result


def test_a_worker_killed_mid_sweep_and_every_variant_still_reported(tmp_path):
    pytest.importorskip("distributed")
    result = _kill_a_busy_worker_mid_sweep(tmp_path, allowed_failures=3)
    assert all(r["status"] == 0 and r["outcome"] == "ran" for r in result.records)  # the lost one ran again


def test_a_variant_whose_worker_dies_too_often_is_recorded_as_crashed(tmp_path):
    pytest.importorskip("distributed")
    result = _kill_a_busy_worker_mid_sweep(tmp_path, allowed_failures=0)  # no second try
    crashed = [r for r in result.records if r["status"] == 3]
    assert len(crashed) >= 1 and all(r["outcome"] == "crashed" and "KilledWorker" in r["error"] for r in crashed)
    assert all(r["outcome"] == "ran" for r in result.records if r["status"] != 3)
    assert result.status == 3


def test_the_example_sweep_is_valid_and_maps_over_100_targets():
    s = sweep.load(ROOT / "examples" / "reach_balance_map.toml")
    assert len(s.variants) >= 100 and s.shape == (11, 11)
    assert s.scenario_path.name == "demo.toml"
    targets = {tuple(tomllib.loads(v.text)["tasks"][4]["schedule"][1]["target"]) for v in s.variants}
    assert len(targets) == len(s.variants)  # every variant its own target
    assert {t[1] for t in targets} == {-0.2}  # in front of the right shoulder, forward and up
    assert sweep_run.columns(s, True)[-4:-2] == ["tasks.gaze.final_error", "tasks.reach.final_error"]


def test_two_targets_of_the_example_map_as_the_readme_says(tmp_path, capsys):
    """A near target passes every check; a far one at shoulder height tips the robot onto its
    soles' edges (with the controller's default acceleration bound it has not fallen by the
    end, 3 s; without it, it falls at 2.6 s)."""
    example = (ROOT / "examples" / "reach_balance_map.toml").read_text(encoding="utf-8")
    example = example.replace("[sweep]\n", '[sweep]\ncombine = "zip"\n')
    example = example.replace("grid = { start = 0.1, stop = 0.6, num = 11 }", "values = [0.2, 0.55]")
    example = example.replace("grid = { start = 0.6, stop = 1.4, num = 11 }", "values = [0.8, 1.16]")
    (tmp_path / "two.toml").write_text(example, encoding="utf-8")
    status, _, _ = run_cli(capsys, tmp_path / "two.toml", "--out", tmp_path / "out", "--workers", "1")
    near, far = read_csv(tmp_path / "out" / "results.csv")
    assert status == 1
    assert near["outcome"] == "passed" and float(near["balance.min_cop_margin"]) >= 0.022
    assert float(near["tasks.reach.final_error"]) < 1e-12
    assert far["outcome"] == "failed" and far["balance"] == "FAIL"
    assert float(far["balance.min_cop_margin"]) < 1e-3 and far["goals"] == "FAIL"


def test_without_physics_the_map_leaves_out_the_checks_figures(tmp_path, capsys):
    path = write_sweep(tmp_path, head='map = ["balance.min_cop_margin", "tasks.reach.final_error"]\n')
    status, _, err = run_cli(capsys, path, "--out", tmp_path / "out", "--workers", "1", "--no-physics")
    assert status == 0 and "without physics, balance.min_cop_margin left out" in err
    assert "balance" not in read_csv(tmp_path / "out" / "results.csv")[0]
    assert (tmp_path / "out" / "map.png").is_file()


def test_one_axis_and_zipped_axes_draw_their_maps(tmp_path, capsys):
    one = write_sweep(
        tmp_path,
        axes=AXES.split("[[sweep.axes]]")[0] + "[[sweep.axes]]" + AXES.split("[[sweep.axes]]")[1],
        name="one.toml",
    )
    zipped = write_sweep(tmp_path, head='combine = "zip"\n', axes=AXES.replace("num = 4", "num = 2"), name="zip.toml")
    for path, n in ((one, 4), (zipped, 2)):
        out = tmp_path / Path(path).stem
        assert run_cli(capsys, path, "--out", out, "--workers", "1", "--no-physics")[0] == 0
        assert len(read_csv(out / "results.csv")) == n
        pixels = _png_pixels(out / "map.png")
        rgb = np.array([0x6C, 0x8E, 0xBF]) / 255  # the colour of "ran" (no physics)
        assert (np.abs(pixels[..., :3] - rgb).max(axis=-1) < 0.02).sum() > 200


def test_without_a_default_figure_the_map_has_the_outcome_only():
    from dataclasses import replace

    from actionframes.sweep.maps import figures_to_map

    s = replace(sweep.load(ROOT / "examples" / "reach_balance_map.toml"), map=())
    assert figures_to_map(s, ["variant", "tasks.reach.final_error", "balance.min_cop_margin"]) == [
        "balance.min_cop_margin"
    ]
    assert figures_to_map(s, ["variant", "tasks.reach.final_error"]) == ["tasks.reach.final_error"]
    assert figures_to_map(s, ["variant", "collisions.violating_pairs"]) == []  # no figure named None


# ----------------------------------------------------------------------------------------
# a variant that hangs inside compiled code, crashes the interpreter or runs out of memory
# ----------------------------------------------------------------------------------------
TWO = """
[[sweep.axes]]
key = "tasks.reach.schedule.0.target.0"
name = "x"
values = [0.2, 0.23]
"""


def _reach_target(scenario):
    tasks = scenario.data["tasks"]
    return tasks[3]["schedule"][0]["target"] if len(tasks) > 3 and "schedule" in tasks[3] else [None] * 3


def _misbehaving_run(kind: str, z: float | None = None, real=None):
    """``runner.run`` for the variant with x = 0.23 (and ``z``, if given) doing ``kind``; the
    others go on to ``real`` (default: the real run)."""
    from actionframes.run import runner

    real = real or getattr(runner.run, "real", runner.run)

    def run(scenario, **kw):
        target = _reach_target(scenario)
        if target[0] == 0.23 and z in (None, target[2]):
            if kind == "hang":
                time.sleep(600)  # blocked in C: no tick ends, the run's own check never runs
            elif kind == "segfault":
                os.kill(os.getpid(), signal.SIGSEGV)
            elif kind == "killed":  # what the out-of-memory killer does
                os.kill(os.getpid(), signal.SIGKILL)
            elif kind == "out of memory":  # a real allocation beyond the process' address-space limit
                import resource

                size = next(
                    int(line.split()[1]) * 1024 for line in open("/proc/self/status") if line.startswith("VmSize:")
                )
                resource.setrlimit(resource.RLIMIT_AS, (size + (256 << 20), resource.RLIM_INFINITY))
                bytearray(1 << 30)
        return real(scenario, **kw)

    run.real = real
    return run


MISBEHAVIOURS = {
    "hang": ("timeout", "killed after"),
    "segfault": ("crashed", "SIGSEGV (a segmentation fault)"),
    "killed": ("crashed", "SIGKILL (perhaps the out-of-memory killer)"),
    "out of memory": ("crashed", "MemoryError"),
}


@pytest.mark.parametrize("kind", sorted(MISBEHAVIOURS))
def test_a_variant_that_hangs_in_c_crashes_or_runs_out_of_memory_is_recorded_and_the_sweep_goes_on(
    tmp_path, capsys, monkeypatch, kind
):
    from actionframes.run import runner

    if kind == "out of memory" and not Path("/proc/self/status").exists():
        pytest.skip("needs /proc (Linux)")
    monkeypatch.setattr(runner, "run", _misbehaving_run(kind))
    path = write_sweep(tmp_path, head="timeout = 1.0\n", axes=TWO)
    started = time.perf_counter()
    status, text, err = run_cli(capsys, path, "--out", tmp_path / "out", "--workers", "1", "--no-physics")
    rows = {r["x"]: r for r in read_csv(tmp_path / "out" / "results.csv")}
    outcome, words = MISBEHAVIOURS[kind]
    assert status == 3 and len(rows) == 2
    assert (rows["0.2"]["status"], rows["0.2"]["outcome"]) == ("0", "ran")  # the other variant, after it
    bad = rows["0.23"]
    assert (bad["status"], bad["outcome"]) == ("3", outcome) and words in bad["error"], bad
    if kind == "hang":  # killed at the hard timeout, not after the 600 s
        assert sweep_run.hard_timeout(1.0) <= float(bad["wall_time"]) < sweep_run.hard_timeout(1.0) + 5
        assert time.perf_counter() - started < 120
    assert f"v0001 {outcome}: " in text


def test_on_dask_too_a_hang_or_a_segfault_is_the_variants_status(tmp_path):
    pytest.importorskip("distributed")
    import logging

    from distributed import Client, LocalCluster

    path = write_sweep(
        tmp_path,
        head="timeout = 1.0\n",
        axes=TWO
        + """
        [[sweep.axes]]
        key = "tasks.reach.schedule.0.target.2"
        name = "z"
        values = [0.8, 0.9]
    """,
    )
    loaded = sweep.load(path)

    def misbehave():  # on each worker: z = 0.8 hangs, z = 0.9 segfaults (for x = 0.23)
        from actionframes.run import runner

        runner.run = _misbehaving_run("segfault", z=0.9, real=_misbehaving_run("hang", z=0.8))

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=logging.CRITICAL
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(misbehave)
        result = sweep_run.run_sweep(loaded, tmp_path / "out", scheduler=cluster.scheduler_address, physics=False)
        assert len(client.run(os.getpid)) == 2  # no worker died
    by = {(r["values"]["x"], r["values"]["z"]): r for r in result.records}
    assert [by[0.2, z]["outcome"] for z in (0.8, 0.9)] == ["ran", "ran"]
    assert by[0.23, 0.8]["outcome"] == "timeout" and "killed after" in by[0.23, 0.8]["error"]
    assert by[0.23, 0.9]["outcome"] == "crashed" and "SIGSEGV" in by[0.23, 0.9]["error"]
    assert result.status == 3
