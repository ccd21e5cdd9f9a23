"""The build backend compiles the kernels into this machine's cache after building a wheel,
and never fails the build for it: an error or a timeout of the compile step is one warning
line, the kernels then compile on first use."""

import importlib.util
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_build_module(name: str):
    """A module of build_backend/ (not a package: loaded from its file)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "build_backend" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _load_backend():
    return _load_build_module("kernel_backend")


@pytest.fixture
def backend(monkeypatch):
    monkeypatch.delenv("ACTIONFRAMES_BUILD_KERNELS", raising=False)
    monkeypatch.delenv("ACTIONFRAMES_BUILD_KERNELS_TIMEOUT", raising=False)
    return _load_backend()


def _a_wheel(folder: Path) -> Path:
    wheel = folder / "actionframes-0-py3-none-any.whl"
    with zipfile.ZipFile(wheel, "w") as zf:
        zf.writestr("actionframes/__init__.py", "")
    return wheel


def test_pyproject_names_the_backend():
    text = (ROOT / "pyproject.toml").read_text()
    assert 'build-backend = "kernel_backend"' in text and 'backend-path = ["build_backend"]' in text


def test_build_wheel_compiles_the_built_wheels_kernels(backend, monkeypatch, tmp_path):
    monkeypatch.setattr(backend._setuptools, "build_wheel", lambda d, c=None, m=None: "x-1-py3-none-any.whl")
    compiled = []
    monkeypatch.setattr(backend, "compile_kernels", compiled.append)
    assert backend.build_wheel(str(tmp_path)) == "x-1-py3-none-any.whl"
    assert compiled == [tmp_path / "x-1-py3-none-any.whl"]


def test_build_editable_compiles_from_a_regular_wheel(backend, monkeypatch, tmp_path):
    monkeypatch.setattr(backend._setuptools, "build_editable", lambda d, c=None, m=None: "x-1-editable.whl")
    monkeypatch.setattr(backend._setuptools, "build_wheel", lambda d, c=None, m=None: "x-1-py3-none-any.whl")
    compiled = []
    monkeypatch.setattr(backend, "compile_kernels", lambda w: compiled.append(w.name))
    assert backend.build_editable(str(tmp_path)) == "x-1-editable.whl"
    assert compiled == ["x-1-py3-none-any.whl"]


def test_a_failing_regular_wheel_does_not_fail_the_editable_build(backend, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(backend._setuptools, "build_editable", lambda d, c=None, m=None: "x-1-editable.whl")

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(backend._setuptools, "build_wheel", broken)
    assert backend.build_editable(str(tmp_path)) == "x-1-editable.whl"
    assert "warning: kernels not compiled ahead (OSError: disk full)" in capsys.readouterr().err


def test_a_failing_compile_step_does_not_fail_the_build(backend, monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(backend._setuptools, "build_wheel", lambda d, c=None, m=None: _a_wheel(tmp_path).name)

    def broken(folder, timeout):
        raise RuntimeError("the compile step exited with status 1")

    monkeypatch.setattr(backend, "_run_warm_script", broken)
    assert backend.build_wheel(str(tmp_path)) == "actionframes-0-py3-none-any.whl"
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "actionframes-build: warning: kernels not compiled ahead (RuntimeError: the compile step "
        "exited with status 1); they compile on first use"
    ]


@pytest.mark.parametrize(
    ("script", "timeout", "message"),
    [
        ("import sys; sys.exit(3)", 60.0, "exited with status 3"),
        ("import time; time.sleep(60)", 0.5, "longer than 0 s"),
    ],
)
def test_the_compile_step_fails_on_an_error_or_a_timeout(backend, monkeypatch, tmp_path, script, timeout, message):
    warm = tmp_path / "warm.py"
    warm.write_text(script)
    monkeypatch.setattr(backend, "WARM_SCRIPT", warm)
    with pytest.raises(RuntimeError, match=message):
        backend._run_warm_script(str(tmp_path), timeout)


def test_the_compile_step_runs_with_the_unpacked_wheel_on_the_path(backend, monkeypatch, tmp_path):
    warm = tmp_path / "warm.py"
    seen = tmp_path / "seen"
    warm.write_text(f"import actionframes, pathlib; pathlib.Path({str(seen)!r}).write_text(actionframes.__file__)")
    monkeypatch.setattr(backend, "WARM_SCRIPT", warm)
    assert backend.compile_kernels(_a_wheel(tmp_path))
    assert Path(seen.read_text()).parent.parent.name.startswith("actionframes-kernels-")


def test_switched_off_no_compile_and_no_extra_requirements(backend, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("ACTIONFRAMES_BUILD_KERNELS", "0")
    monkeypatch.setattr(backend, "_run_warm_script", lambda *a: pytest.fail("compiled although switched off"))
    assert not backend.compile_kernels(_a_wheel(tmp_path))
    assert "ACTIONFRAMES_BUILD_KERNELS=0" in capsys.readouterr().err
    monkeypatch.setattr(backend._setuptools, "get_requires_for_build_wheel", lambda c=None: ["wheel"])
    assert backend.get_requires_for_build_wheel() == ["wheel"]


def test_the_build_environment_gets_what_compiling_imports(backend, monkeypatch):
    monkeypatch.setattr(backend._setuptools, "get_requires_for_build_wheel", lambda c=None: ["wheel"])
    monkeypatch.setattr(backend._setuptools, "get_requires_for_build_editable", lambda c=None: ["wheel"])
    for requires in (backend.get_requires_for_build_wheel(), backend.get_requires_for_build_editable()):
        names = {r.split(">")[0].split(";")[0] for r in requires}
        assert {"wheel", "numba", "numpy", "scipy", "pybullet"} <= names


@pytest.mark.slow
def test_a_marked_kernel_folder_is_not_compiled_again(tmp_path):
    from actionframes._jit import cache as _numba_cache

    folder = tmp_path / _numba_cache.cache_key()
    folder.mkdir()
    (folder / ".compiled-at-install").write_text("")
    env = dict(os.environ, ACTIONFRAMES_KERNEL_CACHE=str(tmp_path))
    done = subprocess.run(
        [sys.executable, str(ROOT / "build_backend" / "warm_kernels.py")],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "kernels already in" in done.stderr
    assert not list(folder.rglob("*.nbi"))


@pytest.mark.parametrize("second_process", [True, False])
def test_the_compile_step_compiles_the_python_path_with_or_without_a_second_process(
    monkeypatch, tmp_path, second_process
):
    """The Python path's kernels are compiled before the marker: by the second process, or,
    when there is none (ACTIONFRAMES_COMPILE_AHEAD=0), by the compile step's own."""
    import actionframes.run.runner
    from actionframes._jit import cache
    from actionframes.control import compile_ahead

    done: list[str] = []

    class Second:
        def wait(self):
            done.append("waited for the second process")
            return 0

    monkeypatch.setattr(cache, "kernel_folder", lambda: tmp_path)
    monkeypatch.setattr(compile_ahead, "start", lambda and_python_path: Second() if second_process else None)
    monkeypatch.setattr(compile_ahead, "compile_tick_with_potentials", lambda: done.append("tick with potentials"))
    monkeypatch.setattr(compile_ahead, "compile_python_path", lambda: done.append("python path"))
    monkeypatch.setattr(actionframes.run.runner, "run", lambda scenario, physics: done.append("demo"))
    assert _load_build_module("warm_kernels").main() == 0
    last = "waited for the second process" if second_process else "python path"
    assert done == ["tick with potentials", "demo", last]
    assert (tmp_path / ".compiled-at-install").exists()


def test_the_install_under_test_compiled_its_kernels():
    """The real thing, on the install this suite runs on: pip built its wheel with this backend,
    which compiled the demo's kernels and both ticks into the machine's kernel folder (the one the package
    computes once installed) and marked it. CI installs afresh, so there it must have; an install
    made with ACTIONFRAMES_BUILD_KERNELS=0 (CONTRIBUTING's editable one) skips."""
    import actionframes.model._kernels  # noqa: F401  (importing it configures the kernel folder)
    from actionframes._jit import cache

    folder = cache.kernel_folder()
    assert folder is not None
    backend = _load_backend()
    if not (folder / ".compiled-at-install").exists():
        if os.environ.get("CI"):
            pytest.fail(f"pip install compiled no kernels into {folder} (its warning says why)")
        pytest.skip(f"this install left its kernels to the first run ({backend.ENV_SWITCH}=0, or an older install)")
    cached = sorted(str(p.relative_to(folder)) for p in folder.rglob("*.nbi"))
    for kernel in ("_tick", "_tick_with_potentials"):  # the tick, and the one with collision potentials
        assert any(Path(name).name.startswith(f"_tick.{kernel}-") for name in cached), (kernel, cached)
    # and, before the marker, kernels of a first script's calls from Python the demo does not make
    # (compile_ahead.compile_python_path): euler expressed in a derived frame, a plan's errors, GJK
    marked = (folder / ".compiled-at-install").stat().st_mtime
    for kernel in (
        "_relative_kernels._k_euler_in-",
        "_relative_kernels._plan_with_errors-",
        "distance.closest_points_kernel-",
    ):
        first = [p for p in folder.rglob("*.1.nbc") if p.name.startswith(kernel)]
        assert first and first[0].stat().st_mtime <= marked, (kernel, first)
