"""Claims on compiling a kernel, across processes: a file lock in the kernel folder.

A process that needs a kernel another one is compiling (the control tick, compiled ahead in
a second process, or by another test or sweep worker) waits for it and then loads it from
the cache instead of compiling it a second time. The kernel cache
(:mod:`actionframes._jit.cache`) installs the claims and tells where its folder is.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

#: The kernels whose compiles are claimed across processes: (module, name).
CLAIMED = (("actionframes.control._tick", "_tick"), ("actionframes.control._tick", "_tick_with_potentials"))

#: Called with the kernel's name and the seconds waited so far while this process waits for
#: another one's compile (set by :func:`~actionframes._jit.cache.note_compilation`).
WAITING: list[Callable[[str, float], None]] = []

#: The kernel folder's getter and the compile-time counter, given by :func:`install_claims`.
FOLDER: list[Callable[[], Path | None]] = []
COUNTING: list[Callable[[], Any]] = []


def _claim_path(module: str, name: str) -> Path | None:
    folder = FOLDER[0]() if FOLDER else None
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
            start = time.perf_counter()
            with COUNTING[0]() if COUNTING else nullcontext():
                while True:
                    for tell in WAITING:
                        tell(f"{module.rsplit('.', 1)[-1].lstrip('_')}.{name}", time.perf_counter() - start)
                    try:
                        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                        break
                    except OSError:
                        time.sleep(0.5)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def install_claims(folder: Callable[[], Path | None], counting: Callable[[], Any]) -> None:
    """Make numba's compile of a :data:`CLAIMED` kernel (one not yet in this process) hold its
    claim (:func:`claimed`); numba's compile loads the kernel from the cache when it is there.
    ``folder`` gives the kernel folder (None: no claims), ``counting`` a context manager under
    which waiting counts as compiling."""
    from numba.core import dispatcher, sigutils

    FOLDER[:] = [folder]
    COUNTING[:] = [counting]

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


__all__ = ["CLAIMED", "WAITING", "claimed", "install_claims"]
