"""Compile the control tick in a second process while the first compiles the rest.

With an empty kernel cache a run compiles, one after the other, the kernels of the Python
path (loading the robot, each task's first value: about 16 % of the compile) and then the
control tick (``tick._tick``, the rest); numba compiles in one thread. The tick's arguments
are six packed arrays whose types do not depend on the robot or the scenario
(:func:`tick_signature`), so a second process can compile it (into the shared kernel
folder) from the start: :func:`start`, called when the first kernel is being compiled.

Compiles of the tick are claimed across processes (:func:`claimed`: a file lock in the
kernel folder): a process that needs a tick another one is compiling waits for it and then
loads it from the cache instead of compiling it a second time. That also keeps the test
workers and a machine's sweep workers from compiling the same tick at once.

``ACTIONFRAMES_COMPILE_AHEAD=0`` turns the second process off (the claims stay).
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: The environment variable that turns the second process off ("0").
ENV_SWITCH = "ACTIONFRAMES_COMPILE_AHEAD"

#: The kernels whose compiles are claimed across processes: (module, name).
CLAIMED = (("actionframes.tick", "_tick"), ("actionframes.tick", "_tick_with_potentials"))

#: Called with the kernel's name and the seconds waited so far while this process waits for
#: another one's compile (set by :func:`~actionframes._numba_cache.note_compilation`).
WAITING: list[Callable[[str, float], None]] = []


def tick_signature() -> tuple:
    """The numba argument types of ``_tick`` and ``_tick_with_potentials`` as the controller
    calls them: the plan's header (read-only records), the packed ints and floats (read-only),
    then ``dyn``, ``given`` and ``work`` (writable float64), all one-dimensional."""
    import numba
    import numpy as np

    from .plan import HEADER

    def read_only(a: Any) -> Any:
        a.setflags(write=False)
        return a

    arrays = (read_only(np.zeros(0, dtype=HEADER)), read_only(np.zeros(0, dtype=np.int64)), read_only(np.zeros(0)),
              np.zeros(0), np.zeros(0), np.zeros(0))
    return tuple(numba.typeof(a) for a in arrays)


def _claim_path(module: str, name: str) -> Path | None:
    from ._numba_cache import kernel_folder

    folder = kernel_folder()
    return None if folder is None else folder / f".{module.rsplit('.', 1)[-1]}.{name}.compiling"


@contextmanager
def claimed(module: str, name: str) -> Iterator[None]:
    """Hold the claim on compiling kernel ``module.name`` for the block; when another process
    holds it, first wait (telling :data:`WAITING`) until it is done (its kernel is then in
    the cache). Without a kernel folder or ``fcntl`` (Windows), no claim."""
    path = _claim_path(module, name)
    try:
        import fcntl
    except ImportError:
        path = None
    if path is None:
        yield
        return
    with open(path, "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # another process compiles it: wait for it, telling how long
            from ._numba_cache import counted_as_compiling

            start = time.perf_counter()
            with counted_as_compiling():
                while True:
                    for tell in WAITING:
                        tell(f"{module.rsplit('.', 1)[-1]}.{name}", time.perf_counter() - start)
                    try:
                        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                        break
                    except OSError:
                        time.sleep(0.5)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def install_claims() -> None:
    """Make numba's compile of a :data:`CLAIMED` kernel (one not yet in this process) hold its
    claim (:func:`claimed`); numba's compile loads the kernel from the cache when it is there."""
    from numba.core import dispatcher, sigutils

    own = dispatcher.Dispatcher.compile
    if getattr(own, "claimed", False):
        return

    def compile(self, sig):
        func = self.py_func
        if (func.__module__, func.__name__) not in CLAIMED or self._cache is None:
            return own(self, sig)
        args, _ = sigutils.normalize_signature(sig)
        if tuple(args) in self.overloads:
            return own(self, sig)
        with claimed(func.__module__, func.__name__):
            return own(self, sig)

    compile.claimed = True  # type: ignore[attr-defined]
    dispatcher.Dispatcher.compile = compile  # type: ignore[method-assign]


def _tick_cached() -> bool:
    """Whether the kernel folder has an index for ``_tick`` (it is compiled for one signature)."""
    from . import tick

    cache = getattr(tick._tick, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return index is None or os.path.exists(index)


_STARTED: list[subprocess.Popen] = []


def start() -> subprocess.Popen | None:
    """Start the second process compiling the tick (once per process), unless turned off
    (:data:`ENV_SWITCH`), without a kernel folder of ours, or when the tick is in the cache."""
    from ._numba_cache import kernel_folder

    if _STARTED or os.environ.get(ENV_SWITCH, "1") == "0" or kernel_folder() is None or _tick_cached():
        return None
    env = dict(os.environ, **{ENV_SWITCH: "0"})
    child = subprocess.Popen([sys.executable, "-m", "actionframes._compile_ahead"], env=env,
                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _STARTED.append(child)
    atexit.register(_end, child)
    return child


def _end(child: subprocess.Popen) -> None:
    """At exit: a second process still compiling is stopped (this command is over and did not
    need its tick), a finished one is reaped."""
    if child.poll() is None:
        child.terminate()
    child.wait()


def main() -> int:
    """Compile ``_tick`` for :func:`tick_signature` into the kernel cache (the second process)."""
    from . import tick

    tick._tick.compile(tick_signature())
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["CLAIMED", "ENV_SWITCH", "WAITING", "claimed", "install_claims", "start", "tick_signature"]
