"""The compiled kernels are kept once per machine: two installs of the same sources share
them, a changed source compiles anew (never the old code), and a read-only preferred
folder falls back to a temporary one."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: A kernel file added to each copy: a kernel calling a kernel of another file, so that a
#: stale cache would show (numba stamps a kernel with its own file only).
PROBE = """
import numpy as np
from numba import njit

from ._jit import cache as _numba_cache

_numba_cache.configure()
from ._rotation_kernels import matrix_from_euler  # noqa: E402


@njit(cache=True)
def probe(e):
    R = np.empty((3, 3))
    matrix_from_euler(e, 0, R)
    return R
"""

#: Run in each copy: how many of the package's kernels compiled, and the probe's result.
RUN = """
import numpy as np
from numba.core import event

compiled = []


class Count(event.Listener):
    def on_start(self, ev):
        f = getattr(ev.data.get("dispatcher"), "py_func", None)
        if f is not None and f.__module__.startswith("actionframes"):
            compiled.append(f.__qualname__)

    def on_end(self, ev):
        pass


event.register("numba:compile", Count())
import actionframes
from actionframes._probe_kernels import probe

R = probe(np.array([0.1, 0.2, 0.3]))
print(actionframes.__file__)
print(len(compiled))
print(repr(R.tolist()))
"""


def _install(where: Path) -> Path:
    """A copy of the package laid out as pip installs it (plugins inside), plus the probe."""
    package = where / "actionframes"
    shutil.copytree(ROOT / "framework", package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "plugins", package / "plugins", ignore=shutil.ignore_patterns("__pycache__"))
    (package / "_probe_kernels.py").write_text(PROBE)
    return where


def _run(site: Path, env: dict) -> tuple[str, int, str]:
    proc = subprocess.run(
        [sys.executable, "-c", RUN],
        cwd=site,
        env={**env, "PYTHONPATH": str(site)},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    path, count, result = proc.stdout.split("\n")[:3]
    return path, int(count), result


@pytest.fixture
def clean_env(tmp_path):
    """No cache settings of the caller's (the test suite's own NUMBA_CACHE_DIR, locators)."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES", "ACTIONFRAMES_KERNEL_CACHE")
    }
    env["XDG_CACHE_HOME"] = str(tmp_path / "user-cache")
    return env


def test_two_installs_of_the_same_sources_share_one_cache_and_a_changed_source_compiles_anew(tmp_path, clean_env):
    shared = tmp_path / "kernels"
    env = {**clean_env, "ACTIONFRAMES_KERNEL_CACHE": str(shared)}
    first, second, edited = (_install(tmp_path / name) for name in ("venv-a", "venv-b", "venv-c"))
    path, count, result = _run(first, env)
    assert path.startswith(str(first)) and count >= 2  # the probe and the callee were compiled
    path, count, again = _run(second, env)
    assert path.startswith(str(second)) and count == 0 and again == result  # loaded: nothing compiled
    # a changed callee in another file: the probe must not come from the cache with the old one in it
    with open(edited / "actionframes" / "_rotation_kernels.py", "a") as f:
        f.write("\n\n@njit(cache=True)\ndef matrix_from_euler(e, o, R):  # changed\n    R[:] = 7.0\n")
    path, count, changed = _run(edited, env)
    assert count >= 2 and changed == repr([[7.0] * 3] * 3)
    assert len([p for p in shared.iterdir() if p.is_dir()]) == 2  # one folder per state of the sources
    assert _run(first, env)[1:] == (0, result)  # the first sources' kernels are still there
    assert not (Path(clean_env["XDG_CACHE_HOME"])).exists()  # nothing went to the default folder


def test_the_default_folder_is_the_users_cache_folder(tmp_path, clean_env):
    site = _install(tmp_path / "venv")
    path, count, _ = _run(site, clean_env)
    assert count >= 2
    kernels = Path(clean_env["XDG_CACHE_HOME"]) / "actionframes" / "kernels"
    folders = [p for p in kernels.iterdir() if p.is_dir()]
    assert len(folders) == 1 and any(folders[0].glob("_probe_kernels.probe-*.nbi"))
    assert not any((site / "actionframes").rglob("*.nbi"))  # nothing beside the sources


def test_an_unwritable_kernel_folder_warns_once_and_falls_back_to_a_temporary_one(tmp_path, clean_env):
    """As root, read-only permissions cannot be simulated: the folders lie under a regular file."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    env = {
        **clean_env,
        "ACTIONFRAMES_KERNEL_CACHE": str(blocker / "kernels"),
        "NUMBA_CACHE_DIR": str(blocker / "nb"),
        "XDG_CACHE_HOME": str(blocker / "cache"),
        "HOME": str(blocker / "home"),
        "TMPDIR": str(scratch),
    }
    site = _install(tmp_path / "venv")
    proc = subprocess.run(
        [sys.executable, "-W", "always", "-c", RUN],
        cwd=site,
        env={**env, "PYTHONPATH": str(site)},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.count("KernelCacheWarning") == 1, proc.stderr
    assert f"ACTIONFRAMES_KERNEL_CACHE={str(blocker / 'kernels')!r}" in proc.stderr
    assert any(scratch.rglob("_probe_kernels.probe-*.nbi"))  # the kernels were cached there


#: A run of the command line on a small scenario (its stderr: what a user sees first), then
#: the demo's controller (two priority levels, the compiled tick) for 40 ticks without
#: physics: every q, to the last bit, on stdout's last line.
TICKS = """
import sys
from importlib import resources

from actionframes import cli
from actionframes.scenario.definition import build, load

assert cli.main(["run", sys.argv[1], "--no-physics"]) == 0
scenario = load(str(resources.files("actionframes") / "scenarios" / "demo.toml"))
controller = build(scenario).controller
assert controller.compiled
bits = []
for _ in range(40):
    result = controller.step(1.0 / scenario.simulation.control_rate)
    bits.extend(float(v).hex() for v in result.q)
print(" ".join(bits))
"""

SMALL = """
[robot]
name = "planar_arm"

[simulation]
duration = 0.05
control_rate = 100
physics_rate = 100

[[tasks]]
name = "reach"
type = "position"
effector = "tip"
components = "xz"
"""


def _install_cache() -> Path | None:
    """This install's kernel folder when its build compiled the kernels into it (the tick in
    a process of its own, with every callee compiled in that process), else None."""
    import actionframes.model._kernels  # noqa: F401  (importing it configures the kernel folder)
    from actionframes._jit import cache

    folder = cache.kernel_folder()
    return folder if folder is not None and (folder / ".compiled-at-install").exists() else None


def _copy_kernels(source: Path, into: Path, which) -> None:
    """Copy the kernels of ``source`` (index and data files) whose index ``which`` accepts
    and ``into`` lacks (a kernel's files come from one folder: their numbers must match)."""
    for index in source.rglob("*.nbi"):
        target = into / index.relative_to(source)
        if which(index.name) and not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            for p in index.parent.glob(index.name[: -len(".nbi")] + ".*"):
                shutil.copy2(p, target.parent / p.name)


def _is_tick(name: str) -> bool:
    return name.startswith("_tick._tick-")


@pytest.mark.slow
def test_kernels_compiled_in_the_process_and_loaded_from_the_cache_agree_bit_for_bit(tmp_path):
    """Three ways to the same kernels: compiled in the process, all loaded from the cache,
    and the tick compiled anew against callees loaded from the cache (which it then cannot
    inline). The first run says that it compiles, before its progress; the runs that load
    are quiet. (One test: compiling is a minute or two.)

    When the install compiled the kernels, they are used as a first run would have made
    them: the first run starts from the install's tick (compiled as a first run compiles it,
    in a second process with its callees) and compiles the rest itself; before the third
    run, the callees only the tick calls come from the install too, so that the tick is
    compiled against cached callees only, as without the install."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES")}
    env["ACTIONFRAMES_KERNEL_CACHE"] = str(tmp_path / "kernels")
    small = tmp_path / "s.toml"
    small.write_text(SMALL, encoding="utf-8")
    from actionframes._jit import cache

    installed, ours = _install_cache(), tmp_path / "kernels" / cache.cache_key()
    if installed is not None:
        _copy_kernels(installed, ours, _is_tick)

    def ticks() -> tuple[str, list[str]]:
        proc = subprocess.run(
            [sys.executable, "-c", TICKS, str(small)], env=env, capture_output=True, text=True, timeout=1800
        )
        assert proc.returncode == 0, proc.stderr
        return proc.stdout.splitlines()[-1], proc.stderr.splitlines()  # (the run's summary, then the bits)

    compiled, first = ticks()
    loaded, second = ticks()
    tick_files = [p for p in ours.rglob("_tick._tick-*") if p.suffix in (".nbi", ".nbc")]
    assert tick_files
    for p in tick_files:
        p.unlink()
    if installed is not None:
        _copy_kernels(installed, ours, lambda name: not _is_tick(name))
    relinked, _ = ticks()
    assert compiled.strip() and len(compiled.split()) % 40 == 0
    assert loaded == compiled
    assert relinked == compiled
    progress = next(i for i, line in enumerate(first) if line.startswith("s.toml: "))
    assert first[0].startswith("compiling kernels (first run only, ~"), first
    assert first[progress - 1].startswith("kernels compiled in "), first  # (waiting for the tick's process between)
    assert first[progress].startswith("s.toml:  20% after"), first
    assert not any("compiling" in line for line in second) and second[0].startswith("s.toml:  20% after")


def test_a_claimed_tick_compile_waits_for_the_process_holding_the_claim_and_says_so():
    """Two holders of the claim on compiling the tick (two open files: what two processes
    hold): the second waits until the first lets go, telling the note that it waits."""
    import threading
    import time

    from actionframes._jit import claims as _compile_claims

    assert _compile_claims._claim_path("actionframes.control._tick", "_tick") is not None  # a kernel folder of ours
    told: list[tuple[str, float]] = []
    entered: list[float] = []

    def second() -> None:
        with _compile_claims.claimed("actionframes.control._tick", "_tick"):
            entered.append(time.perf_counter())

    _compile_claims.WAITING.append(lambda name, seconds: told.append((name, seconds)))
    try:
        with _compile_claims.claimed("actionframes.control._tick", "_tick"):
            released = time.perf_counter() + 1.0
            thread = threading.Thread(target=second)
            thread.start()
            time.sleep(1.0)
            assert not entered
        thread.join(timeout=30)
    finally:
        _compile_claims.WAITING.pop()
    assert entered and entered[0] >= released - 0.05
    assert told and told[0][0] == "tick._tick"


def test_the_second_process_is_started_once_and_for_a_first_run_only_when_the_tick_is_not_cached(monkeypatch):
    from actionframes.control import compile_ahead as _compile_ahead

    started: list[tuple[list[str], dict]] = []

    class Child:
        def __init__(self, args, env, **kw):
            started.append((args, env))

        def poll(self):
            return 0

        def wait(self):
            return 0

    monkeypatch.setattr(_compile_ahead.subprocess, "Popen", Child)
    monkeypatch.setattr(_compile_ahead, "_STARTED", [])
    monkeypatch.delenv(_compile_ahead.ENV_SWITCH, raising=False)
    monkeypatch.setattr(_compile_ahead, "_tick_cached", lambda: True)
    assert _compile_ahead.start() is None and not started
    monkeypatch.setattr(_compile_ahead, "_tick_cached", lambda: False)
    monkeypatch.setenv(_compile_ahead.ENV_SWITCH, "0")
    assert _compile_ahead.start() is None and not started
    monkeypatch.delenv(_compile_ahead.ENV_SWITCH)
    assert _compile_ahead.start() is not None
    assert _compile_ahead.start() is None  # once per process
    ((args, env),) = started
    assert args[1:] == ["-m", "actionframes.control.compile_ahead"] and env[_compile_ahead.ENV_SWITCH] == "0"
    monkeypatch.setattr(_compile_ahead, "_STARTED", [])
    assert _compile_ahead.start(and_python_path=True) is not None  # the install's: then the Python path's kernels
    assert started[1][0][1:] == ["-m", "actionframes.control.compile_ahead", "--and-python-path"]
    # the install's even when earlier runs of the same sources left the tick in the folder
    # (without the Python path's kernels: it has work to do)
    monkeypatch.setattr(_compile_ahead, "_STARTED", [])
    monkeypatch.setattr(_compile_ahead, "_tick_cached", lambda: True)
    assert _compile_ahead.start(and_python_path=True) is not None
    assert started[2][0][1:] == ["-m", "actionframes.control.compile_ahead", "--and-python-path"]


def test_the_second_process_compiles_the_python_path_after_the_tick_when_asked(monkeypatch):
    from actionframes.control import _tick as tick
    from actionframes.control import compile_ahead as _compile_ahead

    done: list[str] = []
    monkeypatch.setattr(tick.TICK_KERNEL, "compile", lambda signature: done.append("tick"))
    monkeypatch.setattr(_compile_ahead, "compile_python_path", lambda: done.append("python path"))
    assert _compile_ahead.main([]) == 0 and done == ["tick"]
    assert _compile_ahead.main(["--and-python-path"]) == 0 and done == ["tick", "tick", "python path"]


@pytest.mark.slow
def test_the_tick_compiled_ahead_is_the_one_the_controller_calls():
    """The second process compiles the tick for :func:`tick_signature`: the types the demo's
    controller calls it with (or it would compile for nothing)."""
    from importlib import resources

    from actionframes.control import _tick as tick
    from actionframes.control import compile_ahead as _compile_ahead
    from actionframes.scenario.definition import build, load

    scenario = load(str(resources.files("actionframes") / "scenarios" / "demo.toml"))
    controller = build(scenario).controller
    controller.step(1.0 / scenario.simulation.control_rate)
    called = {tuple(s) for d in (tick._tick, tick._tick_with_potentials) for s in d.signatures}
    assert called == {_compile_ahead.tick_signature()}  # (both variants, when this process ran both)
