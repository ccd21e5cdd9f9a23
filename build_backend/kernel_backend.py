"""The build backend: setuptools', then the kernels compiled into this machine's kernel cache.

The kernels are numba functions compiled on first use (about 90 s of CPU for a first
``actionframes demo``) and cached in one folder per machine and user, keyed on what the
compiled code depends on (``actionframes._jit.cache.cache_key``: the version, Python,
numba, the CPU and a hash of the kernels' sources; its files name the kernels by their path
inside the package). A wheel built here is built on the machine it will run on, so after
building it this backend unpacks it into a temporary folder and, in a subprocess with that
folder on ``PYTHONPATH``, runs what a first run compiles (:mod:`warm_kernels`) into the
folder the installed package will use: the first run after ``pip install .`` then loads its
kernels instead of compiling them.

The step never fails the build: an error or a timeout prints one warning line and the
kernels compile on first use, as without it. It is skipped when the kernel folder already
holds them (a second virtual environment on the same machine) and when
``ACTIONFRAMES_BUILD_KERNELS=0``. What it does goes to stderr (``pip install -v`` shows it).

The build environment gets numba, numpy and what the kernel modules import when imported
(:data:`KERNEL_REQUIRES`). When it resolves another numba than the one installed with the
package, the kernel folder's name differs (it holds numba's version) and the first run
compiles as without this step: a cache miss, never a kernel from another numba.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path
from typing import Any

from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # noqa: F403  # every hook setuptools has, ours wrap two

#: What compiling the kernels imports besides the package: numba and numpy (the kernels),
#: scipy (the solver's module), pybullet (``pybullet_data``, imported by the robots package).
KERNEL_REQUIRES = ["numba>=0.58", "numpy>=1.24", "scipy>=1.10", "pybullet>=3.2.5", 'tomli>=2; python_version<"3.11"']

#: The environment variable that turns the step off ("0"), and the one giving its timeout [s].
ENV_SWITCH = "ACTIONFRAMES_BUILD_KERNELS"
ENV_TIMEOUT = "ACTIONFRAMES_BUILD_KERNELS_TIMEOUT"

#: The default timeout [s] of the compile step: about ten times the compile on an idle 2-core machine.
TIMEOUT = 1200.0

#: The script run in the subprocess (beside this file).
WARM_SCRIPT = Path(__file__).resolve().parent / "warm_kernels.py"


def _say(message: str) -> None:
    sys.stderr.write(f"actionframes-build: {message}\n")
    sys.stderr.flush()


def get_requires_for_build_wheel(config_settings: dict[str, Any] | None = None) -> list[str]:
    """setuptools' requirements and :data:`KERNEL_REQUIRES` (unless the step is off)."""
    own = _setuptools.get_requires_for_build_wheel(config_settings)
    return own + ([] if _switched_off() else KERNEL_REQUIRES)


def get_requires_for_build_editable(config_settings: dict[str, Any] | None = None) -> list[str]:
    """setuptools' requirements and :data:`KERNEL_REQUIRES` (unless the step is off)."""
    own = _setuptools.get_requires_for_build_editable(config_settings)
    return own + ([] if _switched_off() else KERNEL_REQUIRES)


def build_wheel(
    wheel_directory: str, config_settings: dict[str, Any] | None = None, metadata_directory: str | None = None
) -> str:
    """setuptools' wheel, then its kernels compiled into this machine's cache (:func:`compile_kernels`)."""
    name = _setuptools.build_wheel(wheel_directory, config_settings, metadata_directory)
    compile_kernels(Path(wheel_directory) / name)
    return name


def build_editable(
    wheel_directory: str, config_settings: dict[str, Any] | None = None, metadata_directory: str | None = None
) -> str:
    """setuptools' editable wheel, then the kernels compiled from a regular wheel of the same
    sources built beside it (an editable wheel holds only a path to the sources; the kernels'
    cache names them by their path inside the package, so they load in either)."""
    name = _setuptools.build_editable(wheel_directory, config_settings, metadata_directory)
    if not _switched_off():
        with tempfile.TemporaryDirectory(prefix="actionframes-wheel-") as folder:
            try:
                regular = _setuptools.build_wheel(folder, config_settings)
            except Exception as exc:  # never fail the editable install for the kernels
                _say(f"warning: kernels not compiled ahead ({type(exc).__name__}: {exc}); they compile on first use")
                return name
            compile_kernels(Path(folder) / regular)
    return name


def _switched_off() -> bool:
    return os.environ.get(ENV_SWITCH, "1").strip() == "0"


def _timeout() -> float:
    try:
        return float(os.environ.get(ENV_TIMEOUT, TIMEOUT))
    except ValueError:
        return TIMEOUT


def compile_kernels(wheel: Path) -> bool:
    """Compile the kernels of ``wheel`` into this machine's kernel cache, never raising.

    Returns:
        True when the kernels are in the cache (compiled now or before), False when the
        step was off or failed (one warning line on stderr says why).
    """
    if _switched_off():
        _say(f"{ENV_SWITCH}=0: kernels not compiled ahead; they compile on first use")
        return False
    start = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory(prefix="actionframes-kernels-") as folder:
            with zipfile.ZipFile(wheel) as zf:
                zf.extractall(folder)
            _run_warm_script(folder, _timeout())
    except Exception as exc:  # the build succeeds whatever happens here
        _say(f"warning: kernels not compiled ahead ({type(exc).__name__}: {exc}); they compile on first use")
        return False
    _say(f"kernels ready in this machine's cache ({time.perf_counter() - start:.0f} s)")
    return True


def _run_warm_script(folder: str, timeout: float) -> None:
    """Run :data:`WARM_SCRIPT` with ``folder`` (the unpacked wheel) first on ``PYTHONPATH``,
    its output passed through to stderr; on a timeout, its whole process group is stopped
    (the second process compiling the tick included).

    Raises:
        RuntimeError: the script failed or timed out.
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([folder] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    try:
        out: Any = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # a stream without a file (captured): the child's own stderr
        out = None
    child = subprocess.Popen(
        [sys.executable, str(WARM_SCRIPT)],
        env=env,
        cwd=folder,
        stdin=subprocess.DEVNULL,
        stdout=out,
        stderr=out,
        start_new_session=True,
    )
    try:
        code = child.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        _stop_group(child)
        raise RuntimeError(f"compiling took longer than {timeout:.0f} s (set {ENV_TIMEOUT} to wait longer)") from None
    except BaseException:
        _stop_group(child)
        raise
    if code != 0:
        _stop_group(child)
        raise RuntimeError(f"the compile step exited with status {code}")


def _stop_group(child: subprocess.Popen) -> None:
    try:
        os.killpg(child.pid, signal.SIGTERM)
    except OSError:
        pass
    try:
        child.wait(timeout=10)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
