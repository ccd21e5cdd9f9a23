"""Bad input and failure semantics: exit statuses, output files, scenario messages, API
numerics, shapes and the kernel cache. Every case asserts the message a user sees."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from actionframes import cli, load_robot
from actionframes.errors import ConfigurationError, ParameterError, ScenarioError, UnknownNameError
from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Sphere
from actionframes.report import outputs, render
from actionframes.run import runner

ROOT = Path(__file__).resolve().parents[1]

TINY = """
[robot]
name = "planar_arm"

[simulation]
duration = {duration}
control_rate = 100
physics_rate = 100
{simulation}

[[tasks]]
name = "reach"
type = "position"
effector = "tip"
components = "xz"
{extra}
"""


def scenario(tmp_path, duration=0.05, simulation="", extra="", name="s.toml"):
    path = tmp_path / name
    path.write_text(
        textwrap.dedent(TINY.format(duration=duration, simulation=simulation, extra=extra)), encoding="utf-8"
    )
    return str(path)


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def leftovers(folder: Path) -> list[str]:
    """Temporary files of the atomic writer left in ``folder``."""
    return sorted(
        p.name for p in folder.iterdir() if p.name.startswith(".") and (".tmp" in p.name or ".probe" in p.name)
    )


# ----------------------------------------------------------------------------------------
# exit statuses
# ----------------------------------------------------------------------------------------
def test_help_documents_every_exit_status(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for status in ("0 ", "1 ", "2 ", "3 ", "130 "):
        assert f"\n  {status}" in out, out
    assert "--debug" in out and "ACTIONFRAMES_DEBUG=1" in out


def test_an_internal_error_exits_3_with_one_line_and_how_to_see_the_traceback(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)

    def broken(*args, **kwargs):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(runner, "run", broken)
    code, out, err = run(capsys, "run", scenario(tmp_path), "--no-physics")
    assert code == 3  # never 1, the status of a failed check
    assert err == (
        "actionframes: internal error: ZeroDivisionError: division by zero; run again with --debug "
        "(or ACTIONFRAMES_DEBUG=1) for the traceback; please report it\n"
    )
    assert "Traceback" not in err and out == ""


@pytest.mark.parametrize("how", ["flag first", "flag last", "environment"])
def test_debug_shows_the_traceback(tmp_path, capsys, monkeypatch, how):
    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    monkeypatch.setattr(runner, "run", lambda *a, **k: 1 / 0)
    argv = ["run", scenario(tmp_path), "--no-physics"]
    if how == "flag first":
        argv.insert(0, "--debug")
    elif how == "flag last":
        argv.append("--debug")
    else:
        monkeypatch.setenv(cli.DEBUG_ENV, "1")
    code, _, err = run(capsys, *argv)
    assert code == 3
    assert "Traceback (most recent call last)" in err and "ZeroDivisionError" in err


def test_ctrl_c_exits_130_with_one_line_and_no_report(tmp_path, capsys, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "run", interrupted)
    report = tmp_path / "r.json"
    code, out, err = run(capsys, "run", scenario(tmp_path), "--report", str(report))
    assert code == 130
    assert err == "actionframes: interrupted\n" and out == ""
    assert not report.exists() and leftovers(tmp_path) == []


def test_bad_input_exits_2_from_a_shell_without_a_traceback(tmp_path):
    path = scenario(tmp_path, simulation="contol_rate = 240\nvalidation_rate = 1000")  # not a validation_rate problem
    proc = subprocess.run(
        [sys.executable, "-m", "actionframes.cli", "run", path, "--no-physics"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "[simulation] key 'contol_rate': unknown key; did you mean 'control_rate'" in proc.stderr


# ----------------------------------------------------------------------------------------
# outputs: checked before the run, written atomically
# ----------------------------------------------------------------------------------------
@pytest.fixture
def no_run(monkeypatch):
    """Fail the test if the run starts: output errors must come first."""

    def refuse(*args, **kwargs):
        raise AssertionError("the run started before its output paths were checked")

    monkeypatch.setattr(runner, "run", refuse)


@pytest.mark.parametrize("option", ["--report", "--render"])
@pytest.mark.parametrize(
    ("case", "target", "message"),
    [
        ("a folder", lambda tmp: tmp, "is a folder; give a file name inside it"),
        ("under a file", lambda tmp: tmp / "s.toml" / "out", "'{tmp}/s.toml' is a file, not a folder"),
        ("a missing folder", lambda tmp: tmp / "nowhere" / "out", "the folder '{tmp}/nowhere' does not exist"),
        ("the scenario itself", lambda tmp: tmp / "s.toml", "is also the scenario; give another file name"),
    ],
)
def test_a_bad_output_path_is_refused_before_the_run(tmp_path, capsys, no_run, option, case, target, message):
    path = scenario(tmp_path)
    before = Path(path).read_text()
    code, out, err = run(capsys, "run", path, option, str(target(tmp_path)))
    assert code == 2, err
    assert err.startswith(f"actionframes: error: {option} '") and err.count("\n") == 1
    assert message.format(tmp=tmp_path) in err, err
    assert Path(path).read_text() == before and out == ""


def test_report_and_picture_cannot_share_a_file(tmp_path, capsys, no_run):
    same = str(tmp_path / "out")
    code, _, err = run(capsys, "run", scenario(tmp_path), "--report", same, "--render", same)
    assert code == 2 and "--render" in err and "is also --report" in err


def test_an_unwritable_folder_is_found_with_a_real_probe(tmp_path, monkeypatch):
    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(outputs.tempfile, "mkstemp", denied)
    with pytest.raises(
        outputs.OutputError, match=r"--report '.*r.json': cannot write in the folder .*Permission denied"
    ):
        outputs.check_output(tmp_path / "r.json", "--report")


def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("the old report\n")
    with pytest.raises(
        outputs.OutputError,
        match=r"'.*report.json': cannot write \(No space left on device\); "
        "the file was left as it was",
    ):
        with outputs.atomic_open(target, option="--report") as fh:
            fh.write('{"half": ')
            raise OSError(errno.ENOSPC, "No space left on device")
    assert target.read_text() == "the old report\n"
    assert leftovers(tmp_path) == []


def test_an_interrupted_write_leaves_nothing_behind(tmp_path):
    target = tmp_path / "picture.png"
    with pytest.raises(KeyboardInterrupt):
        with outputs.atomic_open(target, "wb") as fh:
            fh.write(b"\x89PNG half")
            raise KeyboardInterrupt
    assert not target.exists() and leftovers(tmp_path) == []


def test_atomic_writes_replace_whole_files_with_ordinary_permissions(tmp_path):
    target = tmp_path / "a.json"
    outputs.write_atomic(target, "first\n")
    outputs.write_atomic(target, "second\n")
    assert target.read_text() == "second\n" and leftovers(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


def test_the_png_writer_is_atomic(tmp_path, monkeypatch):
    image = np.zeros((4, 5, 3), dtype=np.uint8)
    path = render.write_png(tmp_path / "p.png", image)
    assert render.read_png(path).shape == (4, 5, 3) and leftovers(tmp_path) == []

    def fail(src, dst):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(outputs.os, "replace", fail)
    with pytest.raises(outputs.OutputError, match="picture '.*p.png': cannot write"):
        render.write_png(tmp_path / "p.png", np.full((4, 5, 3), 255, dtype=np.uint8))
    assert render.read_png(path).max() == 0 and leftovers(tmp_path) == []  # the old picture, whole


def test_the_report_is_written_whole(tmp_path, capsys):
    report = tmp_path / "r.json"
    code, out, err = run(capsys, "run", scenario(tmp_path), "--no-physics", "--report", str(report))
    assert code == 0, err
    assert json.loads(report.read_text())["physics"] is False and leftovers(tmp_path) == []


# ----------------------------------------------------------------------------------------
# runner: too short to tick, nothing checked
# ----------------------------------------------------------------------------------------
def test_a_duration_shorter_than_one_tick_is_bad_input(tmp_path, capsys):
    code, out, err = run(capsys, "run", scenario(tmp_path, duration=0.001), "--no-physics")
    assert code == 2
    assert (
        "[simulation] key 'duration': must last at least one control tick (1/control_rate = 0.01 s), got 0.001 s" in err
    )


def test_a_one_tick_run_reports_no_infinite_real_time_factor(tmp_path, capsys):
    code, out, err = run(capsys, "run", scenario(tmp_path, duration=0.01), "--no-physics")
    assert code == 0, err
    assert "inf" not in out and "nan" not in out.lower()


def test_a_physics_run_without_validators_is_not_a_pass(tmp_path, capsys):
    path = scenario(
        tmp_path, extra="[validators]\nbalance = false\ncollisions = false\ntracking = false\ngoals = false"
    )
    report = tmp_path / "r.json"
    code, out, err = run(capsys, "run", path, "--report", str(report))
    assert code == 1, out + err
    assert "no checks ran" in out and "all checks pass" not in out
    assert json.loads(report.read_text())["passed"] is False


def test_progress_off_a_terminal_is_a_line_every_ten_percent():
    class Log:
        def __init__(self):
            self.text = ""

        def write(self, s):
            self.text += s

        def flush(self):
            pass

    log = Log()
    bar = runner.ProgressBar(log, "demo.toml")
    for k in range(1, 201):
        bar(k / 200)
    lines = log.text.splitlines()
    assert [line.split()[1] for line in lines] == [f"{p}%" for p in range(10, 101, 10)]
    assert "s left" in lines[0] and "\r" not in log.text


def test_progress_on_a_terminal_shows_the_time_left():
    class Terminal:
        text = ""

        def isatty(self):
            return True

        def write(self, s):
            Terminal.text += s

        def flush(self):
            pass

    bar = runner.ProgressBar(Terminal(), "demo.toml")
    bar(0.25)  # the rate is known from the second call on
    bar(0.5)
    assert "50.0%" in Terminal.text and "s left" in Terminal.text


def test_the_time_left_leaves_the_compiling_out(monkeypatch):
    """99 s of compiling before the first tick, then 10 s for 9 % of the run: 100 s left, not 990."""

    class Clock:
        now = 0.0

        @staticmethod
        def perf_counter():
            return Clock.now

    class Log:
        text = ""

        def write(self, s):
            Log.text += s

        def flush(self):
            pass

    compiled = [0.0]
    monkeypatch.setattr(runner, "time", Clock)
    monkeypatch.setattr(runner, "compile_seconds", lambda: compiled[0])
    bar = runner.ProgressBar(Log(), "demo.toml", step=0.05)
    Clock.now, compiled[0] = 100.0, 99.0
    bar(0.01)
    Clock.now = 110.0
    bar(0.1)
    lines = Log.text.splitlines()
    assert lines[0] == "kernels compiled in 99 s (cached for the next runs)"
    assert lines[1] == "demo.toml:  10% after 110.0 s, 100 s left"


def test_the_note_comes_when_numba_compiles_and_only_then():
    import io

    from numba import njit

    from actionframes._jit import cache as _numba_cache

    @njit(cache=False)
    def never_compiled_before(x):
        return x + 1

    stream = io.StringIO()
    with _numba_cache.note_compilation(stream):
        assert never_compiled_before(1) == 2
        never_compiled_before(2.5)  # a second compilation: no second note
    assert stream.getvalue() == f"compiling kernels (first run only, ~{_numba_cache.COMPILE_SECONDS} s)\n"
    quiet = io.StringIO()
    with _numba_cache.note_compilation(quiet):
        never_compiled_before(3)  # compiled already
    assert quiet.getvalue() == ""


# ----------------------------------------------------------------------------------------
# scenario messages
# ----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("simulation", "extra", "message"),
    [
        (
            "contol_rate = 240\nvalidation_rate = 1000",
            "",
            "[simulation] key 'contol_rate': unknown key; did you mean 'control_rate'",
        ),
        (
            "solver_iterations = 99999999999",
            "",
            "[simulation] key 'solver_iterations': must be an integer in [1, 10000], got 99999999999",
        ),
        ("solver_iterations = 20000", "", "must be an integer in [1, 10000], got 20000"),
        ("", "[render]\nframes = 40", "[render] key 'frames': must be an integer in [1, 32], got 40"),
        ("", "[render]\nwidth = 5000", "[render] key 'width': must be an integer in [16, 4096], got 5000"),
        ("", "[render]\nframs = 3\nwidth = 1", "[render] key 'frams': unknown key; did you mean 'frames'"),
        ("", "[report]\nrat = 10\nrate = -1", "[report] key 'rat': unknown key; did you mean 'rate'"),
    ],
)
def test_scenario_keys_are_checked_before_values_and_from_above(tmp_path, capsys, simulation, extra, message):
    code, out, err = run(capsys, "run", scenario(tmp_path, simulation=simulation, extra=extra), "--no-physics")
    assert code == 2
    assert message in err, err
    assert err.count("\n") == 1 and out == ""


def test_an_object_schedule_still_takes_its_keys(tmp_path):
    from actionframes.scenario.definition import parse

    text = TINY.format(duration=1.0, simulation="", extra="") + textwrap.dedent("""
        [[objects]]
        name = "ball"
        shape = "sphere"
        radius = 0.05
        free = true
        schedule = [{ time = 0.5, position = [0.3, 0.0, 0.5] }]
    """)
    (ball,) = parse(text).objects
    assert ball.schedule[0].position == (0.3, 0.0, 0.5)
    with pytest.raises(ScenarioError, match=r"key 'schedule\[0\].rpi': unknown key; did you mean 'rpy'"):
        parse(text.replace("position = [0.3", "rpi = [0, 0, 0], position = [0.3"))


# ----------------------------------------------------------------------------------------
# robot queries, objects and shapes
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda r: r.body_index(-1),
            UnknownNameError,
            r"body index -1 is out of range for robot 'humanoid': "
            r"valid indices are 0 \.\. 33",
        ),
        (lambda r: r.body_index(True), UnknownNameError, "unknown body True"),
        (lambda r: r.joint_index(-1), UnknownNameError, r"joint index -1 is out of range .* 0 \.\. 34"),
        (lambda r: r.joint_index(10**6), UnknownNameError, "joint index 1000000 is out of range"),
        (lambda r: r.subtree(-2), UnknownNameError, "body index -2 is out of range"),
        (lambda r: r.ancestor_dofs(10**6), UnknownNameError, "body index 1000000 is out of range"),
        (lambda r: r.body(-1), UnknownNameError, "body index -1 is out of range"),
        (lambda r: r.check_q(np.ones(35) * 1j), ConfigurationError, "q must be real numbers"),
        (lambda r: r.random_configuration(0, margin=0.8), ParameterError, r"margin must be in \[0, 0.5\)"),
        (
            lambda r: r.random_configuration(0, margin=float("nan")),
            ParameterError,
            r"margin must be in \[0, 0.5\), got nan",
        ),
        (lambda r: r.random_configuration("seed"), ParameterError, "rng must be a numpy Generator or an integer seed"),
    ],
)
def test_robot_queries_refuse_bad_input(humanoid, call, error, message):
    with pytest.raises(error, match=message):
        call(humanoid)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": -1}, "object 'box': mass must be finite and >= 0 [kg], got -1"),
        ({"mass": float("nan")}, "object 'box': mass must be finite and >= 0 [kg], got nan"),
        ({"mass": "heavy"}, "object 'box': mass must be a number [kg], got 'heavy'"),
        ({"position": "abc"}, "object 'box': parameter 'position' must be 3 numbers"),
        ({"position": (0, 0)}, "object 'box': parameter 'position' must have 3 element(s)"),
        ({"rpy": (0, float("inf"), 0)}, "object 'box': parameter 'rpy' must be finite"),
        ({"collisions": [Sphere(0.1)]}, "object 'box': collisions must be Collision records"),
    ],
)
def test_add_object_checks_its_numbers(kwargs, message):
    robot = load_robot("planar_arm")
    kwargs = {"collisions": [Collision(Box((0.1, 0.1, 0.1)))], **kwargs}
    n = len(robot.bodies)
    with pytest.raises(ParameterError) as info:
        robot.add_object("box", **kwargs)
    assert message in str(info.value), str(info.value)
    assert len(robot.bodies) == n  # nothing half-added


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Sphere(-0.04), r"Sphere: radius must be finite and > 0 \[m\], got -0.04"),
        (lambda: Sphere(0.0), "Sphere: radius must be finite and > 0"),
        (lambda: Sphere(float("nan")), "Sphere: radius must be finite"),
        (lambda: Sphere("big"), "Sphere: radius must be a number"),
        (lambda: Box((1, 0, 1)), r"Box: size must be 3 edge lengths > 0 \[m\], got \(1, 0, 1\)"),
        (lambda: Box((1, float("nan"), 1)), "Box: size must be finite"),
        (lambda: Box((1, 1)), "Box: size must be 3 numbers"),
        (lambda: Cylinder(0.1, -1), "Cylinder: length must be finite and > 0"),
        (lambda: Cylinder(float("inf"), 1), "Cylinder: radius must be finite"),
        (lambda: Capsule(-0.1, 0.2), "Capsule: radius must be finite and > 0"),
        (lambda: Capsule(0.1, -0.2), "Capsule: length must be finite and ≥ 0"),
        (lambda: Mesh("", (1, 1, 1)), "Mesh: filename must be a non-empty string"),
        (lambda: Mesh("a.stl", (0, 1, 1)), "Mesh: scale of 'a.stl' must be nonzero per axis"),
        (lambda: Mesh("a.stl", (1, float("nan"), 1)), "Mesh: scale of 'a.stl' must be finite"),
        (lambda: ConvexMesh(np.zeros((0, 3)), "a.stl"), r"ConvexMesh of 'a.stl': vertices must be \(k, 3\)"),
        (lambda: ConvexMesh(np.full((4, 3), np.nan)), "ConvexMesh: vertices must be"),
        (lambda: Collision("sphere"), "Collision: shape must be a Box, Sphere"),
        (lambda: Collision(Sphere(0.1), R=np.ones((3, 3))), r"Collision: R must be a \(3, 3\) rotation matrix"),
        (lambda: Collision(Sphere(0.1), p=np.array([0.0, np.nan, 0.0])), "Collision: p must be 3 finite numbers"),
    ],
)
def test_shapes_refuse_unphysical_sizes(make, message):
    with pytest.raises(ParameterError, match=message):
        make()


def test_valid_shapes_keep_their_values():
    assert Box([0.1, 0.2, 0.3]).size == (0.1, 0.2, 0.3)
    assert Capsule(0.1, 0.0).length == 0.0  # a sphere
    assert Mesh("a.stl", (-1, 1, 1)).scale == (-1.0, 1.0, 1.0)  # mirrored
    assert Sphere(1).radius == 1.0 and isinstance(Sphere(1).radius, float)


# ----------------------------------------------------------------------------------------
# the kernel cache
# ----------------------------------------------------------------------------------------
def test_no_writable_kernel_cache_warns_once_and_falls_back_to_a_temporary_folder(tmp_path):
    """As root, read-only permissions cannot be simulated; numba is told to look only in
    NUMBA_CACHE_DIR, which lies under a regular file (unwritable for anyone), as is HOME."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = {
        **os.environ,
        "NUMBA_CACHE_LOCATOR_CLASSES": "UserProvidedCacheLocator",
        "NUMBA_CACHE_DIR": str(blocker / "cache"),
        "HOME": str(blocker / "home"),
        "TMPDIR": str(scratch),
    }
    code = (
        "import numba, actionframes\n"
        "r = actionframes.load_robot('planar_arm')\n"
        "print(r.kinematics(r.q_home).jacobian('tip').shape, numba.config.CACHE_DIR)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "no locator available" not in proc.stderr
    assert proc.stderr.count("KernelCacheWarning") == 1, proc.stderr
    assert "no writable cache location for the compiled kernels" in proc.stderr
    assert f"NUMBA_CACHE_DIR={str(blocker / 'cache')!r}" in proc.stderr
    shape, folder = proc.stdout.split(") ")
    assert shape == "(6, 3" and Path(folder.strip()).parent == scratch
    assert any(Path(folder.strip()).rglob("*.nbi"))  # the kernels were cached there


def test_a_kernel_cache_is_stale_when_any_source_of_the_package_changed(tmp_path):
    """A kernel has the kernels it calls from other modules compiled into it (the compiled
    tick has the solver's): the cache stamp of every kernel file is one hash of all the
    package's sources, so that an edit of solver.py recompiles the tick too. Files of
    other packages keep numba's own stamp, their file's hash."""
    import hashlib

    from numba.core import caching

    import actionframes.control._tick
    import actionframes.control.solver

    stamp = caching._hash_source_file
    tick, solver = Path(actionframes.control._tick.__file__), Path(actionframes.control.solver.__file__)
    assert stamp(str(tick), 0.0, 0) == stamp(str(solver), 1.0, 1)
    assert stamp(str(tick), 0.0, 0) != hashlib.sha256(tick.read_bytes()).digest()
    other = tmp_path / "other.py"
    other.write_text("x = 1\n")
    assert stamp(str(other), 0.0, 7) == hashlib.sha256(b"x = 1\n").digest()


# ----------------------------------------------------------------------------------------
# found beyond the list (by hand and by tests/test_bad_input_fuzz.py)
# ----------------------------------------------------------------------------------------
OBJECT = """
[[objects]]
name = "ball"
shape = "sphere"
radius = 0.05
free = true
position = {position}
{schedule}
"""


@pytest.mark.parametrize(
    ("position", "schedule", "message"),
    [
        ("[0, 0, 11]", "", "[[objects]] #1 ('ball') key 'position': a free object stays within ±10 m of the origin"),
        (
            "[0, 0, 1]",
            "schedule = [{ time = 0.01, position = [1e308, 0, 1] }]",
            "key 'schedule[0].position': must hold numbers of magnitude ≤ 1e+06, got 1e+308",
        ),
        (
            "[0, 0, 1]",
            "schedule = [{ time = 0.01, position = [20, 0, 1] }]",
            "key 'schedule[0].position': a free object stays within ±10 m of the origin along each axis, got [20.0, 0.0, 1.0]",
        ),
    ],
)
def test_a_free_object_out_of_reach_is_bad_input_before_the_run(tmp_path, capsys, position, schedule, message):
    path = scenario(tmp_path, extra=OBJECT.format(position=position, schedule=schedule))
    code, out, err = run(capsys, "run", path, "--no-physics")
    assert code == 2 and message in err and err.count("\n") == 1, err  # before: mid-run, naming no file


def test_add_object_refuses_a_free_object_out_of_reach():
    robot = load_robot("planar_arm")
    with pytest.raises(
        ParameterError, match=r"object 'ball': a free object must start within ±10 m .* \[0.0, 0.0, 12.0\]"
    ):
        robot.add_object("ball", [Collision(Sphere(0.05))], position=(0, 0, 12), free=True)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            "schedule = [{ time = 0.01, target = [1e308, 0.2] }]",
            "[[tasks]] #1 ('reach') key 'schedule[0].target': must hold numbers of magnitude ≤ 1e+06, got 1e+308",
        ),
        (
            '[[criteria]]\ntype = "joint_limits"\nalpha = 1e308',
            "[[criteria]] #1 ('joint_limits') key 'alpha': must be ≤ 1e+06, got 1e+308",
        ),
    ],
)
def test_numbers_that_overflow_mid_run_are_refused_up_front(tmp_path, capsys, extra, message):
    """Both used to turn q into NaN a few ticks in: 'q holds non-finite values', no culprit."""
    code, out, err = run(capsys, "run", scenario(tmp_path, extra=extra), "--no-physics")
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_an_error_of_a_scheduled_entry_names_the_file_the_task_and_the_time(tmp_path, capsys):
    path = scenario(tmp_path, extra="schedule = [{ time = 0.01, target = [0.3, 0.2], duration = 1e300 }]")
    code, out, err = run(capsys, "run", path, "--no-physics")
    assert code == 2
    last = err.splitlines()[-1]
    assert last == (
        f"actionframes: error: {path}: [[tasks]] #1 ('reach') key 'schedule': the entry at 0.01 s: "
        "MinimumJerk: duration must be finite and in [0, 1e+06] [s], got 1e+300"
    ), err


def test_a_move_too_long_to_compute_is_refused_by_the_trajectory():
    """T⁵ in the minimum-jerk coefficients raised a bare OverflowError (exit 3)."""
    from actionframes.control.trajectory import MinimumJerk

    gen = MinimumJerk()
    gen.reset(np.zeros(2))
    with pytest.raises(ParameterError, match=r"MinimumJerk: duration must be finite and in \[0, 1e\+06\] \[s\]"):
        gen.set_goal(np.ones(2), 1e300)


def test_a_flag_is_not_a_number():
    from actionframes.parameters import number

    with pytest.raises(ParameterError, match=r"Solver: damping must be a number, got True"):
        number(True, "damping", "Solver", low=0.0)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: render.strip([np.zeros((4, 5, 3), np.uint8), np.zeros((4, 5), np.uint8)]),
            r"strip: image 1 must be a \(h, w, 3\) uint8 RGB array, got uint8 \(4, 5\)",
        ),
        (
            lambda: render.strip([np.zeros((4, 5, 3))]),
            r"strip: image 0 must be a \(h, w, 3\) uint8 RGB array, got float64",
        ),
        (lambda: render.png_bytes(np.zeros((0, 0, 3), np.uint8)), r"png_bytes: the image is empty"),
    ],
)
def test_pictures_refuse_bad_images(call, message):
    with pytest.raises(ParameterError, match=message):
        call()


def test_reading_a_missing_or_truncated_picture_names_the_file(tmp_path):
    with pytest.raises(ParameterError, match=r"none.png: cannot read the picture \(No such file or directory\)"):
        render.read_png(tmp_path / "none.png")
    half = tmp_path / "half.png"
    half.write_bytes(render.png_bytes(np.zeros((4, 5, 3), np.uint8))[:30])
    with pytest.raises(ParameterError, match=r"half.png: a truncated or damaged PNG file"):
        render.read_png(half)


def test_the_readme_lists_the_exit_statuses_of_the_command():
    import re

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Exit statuses, errors and output files", 1)[1].split("\n## ", 1)[0]
    assert [int(n) for n in re.findall(r"^\| (\d+) \|", section, flags=re.M)] == list(cli.EXIT_STATUSES)
    assert "NUMBA_CACHE_DIR" in section and "--debug" in section and "ACTIONFRAMES_DEBUG=1" in section


#: ``actionframes run`` whose run, once under way, waits for the signal: its first progress
#: line says so and then the progress callback blocks, so the run cannot end before the
#: signal comes however fast the machine (a real Ctrl-C, not one raced against a timer).
_WAITING_RUN = """
import signal, sys, time

# Ctrl-C as a terminal gives it: a process a test worker starts may inherit it ignored
signal.signal(signal.SIGINT, signal.default_int_handler)

from actionframes import cli
from actionframes.run import runner

shown = runner.ProgressBar.__call__


def waiting(self, fraction):
    shown(self, fraction)
    if fraction > 0 and not getattr(self, "waited", False):
        self.waited = True
        if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:  # the package took Ctrl-C over
            self.stream.write(f"test: Ctrl-C handled by {signal.getsignal(signal.SIGINT)!r}\\n")
        self.stream.write("test: the run is under way\\n")
        self.stream.flush()
        time.sleep(600)


runner.ProgressBar.__call__ = waiting
sys.exit(cli.main(sys.argv[1:]))
"""


def test_a_real_ctrl_c_during_a_run_exits_130_without_traceback_or_report(tmp_path):
    import signal

    report = tmp_path / "r.json"
    path = scenario(tmp_path, duration=1.0)
    proc = subprocess.Popen(
        [sys.executable, "-c", _WAITING_RUN, "run", path, "--no-physics", "--report", str(report)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    err = ""
    while "test: the run is under way" not in err:  # the state the signal needs, however long it takes
        line = proc.stderr.readline()
        assert line, f"the run ended before it was under way: {err}"
        err += line
    assert "Ctrl-C handled by" not in err, err
    proc.send_signal(signal.SIGINT)
    try:
        out, rest = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"no exit 120 s after Ctrl-C (this process's SIGINT: {signal.getsignal(signal.SIGINT)!r}): {err}")
    err += rest
    assert proc.returncode == 130, err
    assert err.splitlines()[-1] == "actionframes: interrupted" and "Traceback" not in err, err
    assert out == "" and not report.exists() and leftovers(tmp_path) == []


def test_a_symbolic_link_keeps_pointing_at_the_new_report(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old\n")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    outputs.check_output(link, "--report")
    outputs.write_atomic(link, "new\n")
    assert link.is_symlink() and real.read_text() == "new\n" and leftovers(tmp_path) == []


@pytest.mark.parametrize("through_a_link", [False, True])  # /dev/stdout is a link to /proc/self/fd/1
def test_a_report_to_a_pipe_is_written_in_place(tmp_path, through_a_link):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    target = fifo
    if through_a_link:
        target = tmp_path / "stdout"
        target.symlink_to(fifo)
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE, text=True)
    outputs.check_output(target, "--report")
    outputs.write_atomic(target, '{"passed": true}\n')
    assert reader.communicate(timeout=30)[0] == '{"passed": true}\n'
    assert leftovers(tmp_path) == []


def test_an_interrupt_inside_a_compiled_kernel_still_exits_130(tmp_path, capsys, monkeypatch):
    """numba's dispatcher returns a Ctrl-C raised during a compiled call as a SystemError
    chained to the KeyboardInterrupt: that is an interruption (130), not an internal error (3)."""
    from actionframes import cli as cli_module

    def interrupted_inside_a_kernel(*args, **kwargs):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("CPUDispatcher(<function k>) returned a result with an exception set") from exc

    monkeypatch.setattr(cli_module, "cmd_run", interrupted_inside_a_kernel)
    code = cli_module.main(["run", scenario(tmp_path), "--no-physics"])
    err = capsys.readouterr().err
    assert code == 130 and err.strip().endswith("interrupted") and "internal error" not in err
