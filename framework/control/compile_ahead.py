"""Compile the control tick in a second process while the first compiles the rest.

With an empty kernel cache a run compiles, one after the other, the kernels of the Python
path (loading the robot, each task's first value: about 16 % of the compile) and then the
control tick (``tick.TICK_KERNEL``, the rest); numba compiles in one thread. The tick's arguments
are six packed arrays whose types do not depend on the robot or the scenario
(:func:`tick_signature`), so a second process can compile it (into the shared kernel
folder) from the start: :func:`start`, called when the first kernel is being compiled.

Compiles of the tick are claimed across processes (:mod:`actionframes._jit.claims`): the
first process, when it needs the tick, waits for the second one's and loads it from the cache.

``ACTIONFRAMES_COMPILE_AHEAD=0`` turns the second process off (the claims stay).
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
from typing import Any

#: The environment variable that turns the second process off ("0").
ENV_SWITCH = "ACTIONFRAMES_COMPILE_AHEAD"


def tick_signature() -> tuple:
    """The numba argument types of ``_tick`` and ``_tick_with_potentials`` as the controller
    calls them: the plan's header (read-only records), the packed ints and floats (read-only),
    then ``dyn``, ``given`` and ``work`` (writable float64), all one-dimensional."""
    import numba
    import numpy as np

    from actionframes.control._plan import HEADER

    def read_only(a: Any) -> Any:
        a.setflags(write=False)
        return a

    arrays = (
        read_only(np.zeros(0, dtype=HEADER)),
        read_only(np.zeros(0, dtype=np.int64)),
        read_only(np.zeros(0)),
        np.zeros(0),
        np.zeros(0),
        np.zeros(0),
    )
    return tuple(numba.typeof(a) for a in arrays)


def _tick_cached() -> bool:
    """Whether the kernel folder has an index for ``_tick`` (it is compiled for one signature)."""
    from actionframes.control import _tick as tick

    cache = getattr(tick.TICK_KERNEL, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return index is None or os.path.exists(index)


_STARTED: list[subprocess.Popen] = []


def start() -> subprocess.Popen | None:
    """Start the second process compiling the tick (once per process), unless turned off
    (:data:`ENV_SWITCH`), without a kernel folder of ours, or when the tick is in the cache."""
    from actionframes._jit.cache import kernel_folder

    if _STARTED or os.environ.get(ENV_SWITCH, "1") == "0" or kernel_folder() is None or _tick_cached():
        return None
    env = dict(os.environ, **{ENV_SWITCH: "0"})
    child = subprocess.Popen(
        [sys.executable, "-m", "actionframes.control.compile_ahead"],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _STARTED.append(child)
    atexit.register(_end, child)
    return child


def _end(child: subprocess.Popen) -> None:
    """At exit: a second process still compiling is stopped (this command is over and did not
    need its tick), a finished one is reaped."""
    if child.poll() is None:
        child.terminate()
    child.wait()


def compile_tick_with_potentials() -> None:
    """Compile ``_tick_with_potentials`` (the tick of controllers with collision potentials or
    distance tasks) for :func:`tick_signature` into the kernel cache, in this process: what the
    install's compile step does while the second process compiles ``_tick``."""
    from actionframes.control import _tick as tick

    tick.TICK_WITH_POTENTIALS_KERNEL.compile(tick_signature())


def main() -> int:
    """Compile ``_tick`` for :func:`tick_signature` into the kernel cache (the second process)."""
    from actionframes.control import _tick as tick

    tick.TICK_KERNEL.compile(tick_signature())
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["ENV_SWITCH", "compile_tick_with_potentials", "start", "tick_signature"]
