"""Where numba keeps the compiled kernels, and a note on stderr when it compiles them.

The kernels are compiled with ``cache=True``: numba writes them beside the sources
(``__pycache__``), else under the user's cache folder, or in ``NUMBA_CACHE_DIR`` when
that is set. With none of those writable (read-only site-packages and home, a common
container) numba refuses to even define a cached function ("cannot cache function
'forward': no locator available"), so :func:`configure` - run before the first kernel is
defined - falls back to a folder in the system's temporary directory, with one warning.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TextIO

#: Rough time [s] to compile the kernels on a first run: `actionframes demo` took 69 s with an
#: empty cache against 2.9 s cached on a shared 2-core Intel Xeon machine (on a 2-core AMD EPYC,
#: before the compiled tick held the whole tick, 18.9 s against 3.1 s).
COMPILE_SECONDS = 60

_ROOT = Path(__file__).resolve().parent


class KernelCacheWarning(UserWarning):
    """No writable cache location for the compiled kernels: a temporary one is used."""


def _locatable(source: Path) -> bool:
    """Whether numba finds a writable cache location for functions defined in ``source``
    (asked the way numba asks when a cached function is defined)."""
    from numba.core import caching

    namespace: dict = {}
    exec(compile("def probe():\n    pass\n", str(source), "exec"), namespace)  # a function "from" source
    try:
        caching.FunctionCache(namespace["probe"])
    except RuntimeError:
        return False
    return True


def _fallback_dir() -> str | None:
    """A writable folder for the cache under the temporary directory (kept across runs
    when possible, so only the first run compiles)."""
    uid = getattr(os, "getuid", lambda: "user")()
    stable = Path(tempfile.gettempdir()) / f"actionframes-numba-cache-{uid}"
    try:
        stable.mkdir(mode=0o700, exist_ok=True)
        tempfile.TemporaryFile(dir=stable).close()
        return str(stable)
    except OSError:
        pass
    try:
        return tempfile.mkdtemp(prefix="actionframes-numba-cache-")
    except OSError:
        return None


def _stamp_with_all_sources(roots: list[Path]) -> None:
    """Make the cache stamp of every kernel under ``roots`` one hash of all their files of
    kernels.

    numba stamps a kernel's cache with a hash of its own file only, but a kernel has the
    kernels it calls from other modules compiled into it: after a change to those (an
    edited checkout, an upgrade that leaves the caller's file as it was) its cache would
    still hold the old code. With this stamp any change to a file of kernels recompiles
    them all. Another numba, without ``caching._hash_source_file``, keeps its own stamps."""
    from numba.core import caching

    own = getattr(caching, "_hash_source_file", None)
    if own is None or getattr(own, "all_sources", False):
        return
    prefixes = tuple(str(r) + os.sep for r in roots)
    digest: list[bytes] = []

    def stamp(path, st_mtime, st_size):
        if not str(path).startswith(prefixes):
            return own(path, st_mtime, st_size)
        if not digest:
            h = hashlib.sha256()
            for root in roots:
                for source in sorted(root.rglob("*.py")):
                    text = source.read_bytes()
                    if b"njit" in text:  # only kernels are compiled into kernels
                        h.update(source.name.encode() + text)
            digest.append(h.digest())
        return digest[0]

    stamp.all_sources = True  # type: ignore[attr-defined]
    caching._hash_source_file = stamp  # type: ignore[assignment]  # numba's lru_cache wrapper in its place


def configure() -> str | None:
    """Make sure numba has somewhere to write the compiled kernels, and that a kernel's
    cache is used only with the sources it was compiled from (:func:`_stamp_with_all_sources`).

    Returns:
        The fallback folder when one had to be chosen (``numba.config.CACHE_DIR`` is set
        to it and a :class:`KernelCacheWarning` is issued), else None.
    """
    from numba.core import config

    # installed, the plugins lie in actionframes/plugins; in a checkout, in ../plugins
    _stamp_with_all_sources([_ROOT] if (_ROOT / "plugins").is_dir() else [_ROOT, _ROOT.parent / "plugins"])
    # the plugins' kernels sit in actionframes/plugins once installed, in ../plugins in a checkout
    sources = [_ROOT / "_kernels.py", _ROOT / "plugins" / "__init__.py", _ROOT.parent / "plugins" / "__init__.py"]
    sources = [s for s in sources if s.exists()] or [Path(__file__)]
    if all(_locatable(s) for s in sources):
        return None
    asked = os.environ.get("NUMBA_CACHE_DIR", "")
    folder = _fallback_dir()
    where = ("no writable cache location for the compiled kernels (beside the sources, in the home folder"
             + (f", NUMBA_CACHE_DIR={asked!r}" if asked else "") + ")")
    if folder is None:
        warnings.warn(f"actionframes: {where}, nor a temporary folder: numba may refuse the kernels; "
                      "set NUMBA_CACHE_DIR to a writable folder", KernelCacheWarning, stacklevel=3)
        return None
    config.CACHE_DIR = folder  # type: ignore[attr-defined]  # numba's config attributes are set at run time
    warnings.warn(f"actionframes: {where}; using {folder} (set NUMBA_CACHE_DIR to a writable folder to choose)",
                  KernelCacheWarning, stacklevel=3)
    return folder


#: What the first run says, once, when numba starts compiling.
COMPILING_NOTE = f"compiling kernels (first run only, ~{COMPILE_SECONDS} s)"


@contextmanager
def note_compilation(stream: TextIO) -> Iterator[None]:
    """Within the block, say :data:`COMPILING_NOTE` on ``stream`` when numba starts compiling
    (never when every kernel comes from the cache), once."""
    from numba.core import event

    class Note(event.Listener):
        said = False

        def on_start(self, ev) -> None:
            if not self.said:
                self.said = True
                stream.write(COMPILING_NOTE + "\n")
                stream.flush()

        def on_end(self, ev) -> None:
            pass

    with event.install_listener("numba:compile", Note()):
        yield


__all__ = ["COMPILE_SECONDS", "COMPILING_NOTE", "KernelCacheWarning", "configure", "note_compilation"]
