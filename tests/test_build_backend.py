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


def _load_backend():
    spec = importlib.util.spec_from_file_location("kernel_backend", ROOT / "build_backend" / "kernel_backend.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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


@pytest.mark.slow
def test_building_a_wheel_fills_the_kernel_cache(tmp_path):
    """The real thing: setuptools' wheel, then the demo's kernels compiled into an empty kernel
    cache (a few minutes on a 2-core machine); the tick's kernel is then in it."""
    import setuptools

    if importlib.util.find_spec("wheel") is None and int(setuptools.__version__.split(".")[0]) < 70:
        pytest.skip("building a wheel needs setuptools >= 70.1 or the wheel package (pip's build environment has them)")
    cache = tmp_path / "kernels"
    env = dict(os.environ, ACTIONFRAMES_KERNEL_CACHE=str(cache))
    env.pop("ACTIONFRAMES_BUILD_KERNELS", None)
    code = (
        "import sys; sys.path.insert(0, 'build_backend'); import kernel_backend; "
        f"print(kernel_backend.build_wheel({str(tmp_path / 'dist')!r}))"
    )
    (tmp_path / "dist").mkdir()
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "kernels ready in this machine's cache" in done.stderr, done.stderr[-3000:]
    folders = [p for p in cache.iterdir() if p.is_dir()]
    assert len(folders) == 1 and (folders[0] / ".compiled-at-install").exists()
    assert list(folders[0].glob("tick._tick-*.nbi")), sorted(p.name for p in folders[0].rglob("*.nbi"))
