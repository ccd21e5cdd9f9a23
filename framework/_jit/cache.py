"""Where numba keeps the compiled kernels, and what the command line says while it compiles them.

The kernels are compiled with ``cache=True``. numba would keep them beside each source file
(or under a folder named after its path), so every virtual environment, container or
checkout compiled them again. :func:`configure` - run before the first kernel is defined -
registers a locator that keeps them in one folder per machine and user instead, named
after what the compiled code depends on (:func:`cache_key`: the package version, a hash of
every file of kernels, Python, numba and the CPU): a second environment with the same
sources, and every Dask worker on the machine, load what the first compiled. The folder
is, in order of preference:

- ``ACTIONFRAMES_KERNEL_CACHE`` when set (a shared folder for a cluster's workers);
- ``NUMBA_CACHE_DIR``/actionframes when that is set;
- the user's cache folder (``~/.cache/actionframes/kernels`` on Linux);
- with none of those writable (a read-only home, a common container), a folder in the
  system's temporary directory, with one warning.

With ``NUMBA_CACHE_LOCATOR_CLASSES`` set numba's own locators are used as asked, each
kernel stamped with the hash of all files of kernels (:func:`_stamp_with_all_sources`).
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

#: Rough time [s] to compile the kernels on a first run: `actionframes demo` took 110 s with an
#: empty cache (90 s of CPU) against 3.8 s cached on a quiet 2-core AMD EPYC, before the tick was
#: compiled in a second process (docs/cold_start.md).
COMPILE_SECONDS = 90

#: The environment variable naming the kernel folder (a cluster's shared folder).
ENV_FOLDER = "ACTIONFRAMES_KERNEL_CACHE"

_ROOT = Path(__file__).resolve().parent.parent  # the package, actionframes/


class KernelCacheWarning(UserWarning):
    """No writable cache location for the compiled kernels: a temporary one is used."""


def _roots() -> dict[str, Path]:
    """The folders holding kernels, by the name their files have inside the installed
    package: installed, the plugins lie in actionframes/plugins; in a checkout, in ../plugins."""
    if (_ROOT / "plugins").is_dir():
        return {"": _ROOT}
    return {"": _ROOT, "plugins": _ROOT.parent / "plugins"}


def _relative(py_file: str) -> str | None:
    """``py_file``'s path inside the installed package ("plugins/tasks/x.py"), or None
    when it is not one of ours."""
    path = Path(os.path.abspath(py_file))
    for prefix, root in _roots().items():
        try:
            inner = path.relative_to(root)
        except ValueError:
            continue
        if prefix == "" and inner.parts[:1] == ("plugins",) and len(_roots()) > 1:
            continue  # a checkout's framework/plugins would be a different package
        return "/".join(([prefix] if prefix else []) + list(inner.parts))
    return None


_DIGEST: list[bytes] = []


def sources_digest() -> bytes:
    """One sha256 of every file of kernels (those that mention ``njit``), named by their
    path inside the package, so that a checkout and an install of the same sources agree.

    A kernel has the kernels it calls from other modules compiled into it, so a change to
    any of them must recompile them all."""
    if not _DIGEST:
        h = hashlib.sha256()
        files = sorted(
            (rel, path)
            for path in (p for root in _roots().values() for p in root.rglob("*.py"))
            if (rel := _relative(str(path))) is not None
        )
        for rel, path in files:
            text = path.read_bytes()
            if b"njit" in text:  # only kernels are compiled into kernels
                h.update(rel.encode() + b"\0" + hashlib.sha256(text).digest())
        _DIGEST.append(h.digest())
    return _DIGEST[0]


def _cpu() -> str:
    """The CPU the kernels are compiled for (numba's ``NUMBA_CPU_NAME`` and
    ``NUMBA_CPU_FEATURES`` when set): its name and a hash of its features."""
    import llvmlite.binding as ll  # type: ignore[import-untyped]
    from numba.core import config

    # numba's config attributes are set at run time
    name = getattr(config, "CPU_NAME", None) or ll.get_host_cpu_name()
    features = getattr(config, "CPU_FEATURES", None)
    if features is None:
        features = ll.get_host_cpu_features().flatten()
    return f"{name}-{hashlib.sha256(features.encode()).hexdigest()[:8]}"


def cache_key() -> str:
    """The name of the kernel folder: what the compiled code depends on (package version,
    Python, numba, numpy's major.minor, CPU, the hash of the kernels' sources). An environment
    with another numpy (the peers' extra pins an older one) gets kernels of its own."""
    from importlib import metadata

    import numba
    import numpy

    try:
        version = metadata.version("actionframes")
    except metadata.PackageNotFoundError:  # a checkout on sys.path, not installed
        version = "dev"
    py = f"py{sys.version_info[0]}{sys.version_info[1]}"
    np_version = ".".join(numpy.__version__.split(".")[:2])
    return f"{version}-{py}-numba{numba.__version__}-numpy{np_version}-{_cpu()}-{sources_digest().hex()[:16]}"


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
        return True
    except OSError:
        return False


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


def _preferred_folders() -> list[tuple[str, Path]]:
    """Where the kernels should go, best first, each with how it was chosen."""
    from numba.misc.appdirs import AppDirs

    out = []
    if os.environ.get(ENV_FOLDER):
        out.append((f"{ENV_FOLDER}={os.environ[ENV_FOLDER]!r}", Path(os.environ[ENV_FOLDER])))
    if os.environ.get("NUMBA_CACHE_DIR"):
        out.append(
            (f"NUMBA_CACHE_DIR={os.environ['NUMBA_CACHE_DIR']!r}", Path(os.environ["NUMBA_CACHE_DIR"]) / "actionframes")
        )
    user = Path(AppDirs(appname="actionframes", appauthor=False).user_cache_dir) / "kernels"
    out.append((f"the user cache folder {str(user)!r}", user))
    return out


_FOLDER: list[Path] = []  # the kernel folder chosen (for this key), once configured


def kernel_folder() -> Path | None:
    """The folder the kernels are kept in (``<base>/<cache_key()>``), None when numba's own
    locators were asked for (``NUMBA_CACHE_LOCATOR_CLASSES``) or before :func:`configure`."""
    return _FOLDER[0] if _FOLDER else None


def _make_locator() -> type:
    from numba.core import caching

    class KernelLocator(caching._CacheLocator):
        """Our kernels in :func:`kernel_folder`, whatever the path of the installed package."""

        def __init__(self, py_func: Any, py_file: str, relative: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(_FOLDER[0].joinpath(*relative.split("/")[:-1]))

        def get_cache_path(self) -> str:
            return self._cache_path

        def get_source_stamp(self) -> bytes:
            return sources_digest()

        def get_disambiguator(self) -> str:
            return str(self._lineno)

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> KernelLocator | None:
            relative = _relative(py_file) if _FOLDER else None
            if relative is None:
                return None  # not ours: numba's locators
            self = cls(py_func, py_file, relative)
            try:
                self.ensure_cache_path()
            except OSError:
                return None
            return self

    return KernelLocator


def _lock_index_writes() -> None:
    """Make writing a cache index under the kernel folder one writer at a time (a file lock),
    so that processes compiling at once (Dask or pytest-xdist workers) cannot give two
    signatures the same data file; numba writes each file atomically but picks the data
    file's number from the index it read."""
    try:
        import fcntl
    except ImportError:  # not on Windows: numba's own, unlocked
        return
    from numba.core import caching

    own = caching.IndexDataCacheFile.save
    if getattr(own, "locked", False):
        return

    def save(self, key, data):
        if not _FOLDER or not str(self._cache_path).startswith(str(_FOLDER[0])):
            return own(self, key, data)
        with open(os.path.join(self._cache_path, ".lock"), "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                return own(self, key, data)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    save.locked = True  # type: ignore[attr-defined]
    caching.IndexDataCacheFile.save = save  # type: ignore[method-assign]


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


def _stamp_with_all_sources() -> None:
    """Make numba's cache stamp of every kernel of ours :func:`sources_digest` (for numba's
    own locators, which stamp a kernel with the hash of its own file only: after a change
    to a kernel it calls, an edited checkout or an upgrade, its cache would still hold the
    old code). Another numba, without ``caching._hash_source_file``, keeps its own stamps."""
    from numba.core import caching

    own = getattr(caching, "_hash_source_file", None)
    if own is None or getattr(own, "all_sources", False):
        return

    def stamp(path, st_mtime, st_size):
        return sources_digest() if _relative(str(path)) is not None else own(path, st_mtime, st_size)

    stamp.all_sources = True  # type: ignore[attr-defined]
    caching._hash_source_file = stamp  # type: ignore[assignment]  # numba's lru_cache wrapper in its place


def _compile_once_per_type() -> None:
    """Make a kernel of ours called from another kernel compile once per argument type:

    - with a constant int or bool, once for the argument's type, not once per constant:
      numba types a constant argument as a literal first, so ``int_part(ints, 3)``
      compiled a ``int_part`` for every part index (23 of them in the demo). After
      inlining, the constant folds the same. A kernel that needs the literal (a
      heterogeneous tuple indexed by it) still gets it.
    - with a writable array where the kernel neither writes nor returns that parameter
      (:func:`actionframes._jit.written.read_only_parameters`), as with a read-only one: the
      Python callers pass their inputs read-only, the tick its writable workspace, and
      numba compiled a version for each (the cast is free, the code the same)."""
    from numba.core import dispatcher, errors, types

    from actionframes._jit.written import read_only_parameters

    own = dispatcher.Dispatcher.get_call_template
    if getattr(own, "once_per_type", False):
        return

    def plain(t):
        return types.unliteral(t) if isinstance(t, (types.IntegerLiteral, types.BooleanLiteral)) else t

    def read_only(t, i, unchanged):
        return t.copy(readonly=True) if type(t) is types.Array and t.mutable and i in unchanged else t

    def get_call_template(self, args, kws):
        if getattr(self.py_func, "__module__", "").startswith("actionframes"):
            kws_ = {k: plain(v) for k, v in kws.items()}
            tries = [tuple(plain(a) for a in args)]
            if self.targetoptions.get("inline", "never") == "never":
                unchanged = read_only_parameters(self.py_func)
                tries.insert(0, tuple(read_only(a, i, unchanged) for i, a in enumerate(tries[0])))
            for typed in dict.fromkeys(tries):  # (the same once when nothing changes)
                if typed == tuple(args) and kws_ == kws:
                    break
                try:
                    return own(self, typed, kws_)
                except errors.TypingError:
                    pass
        return own(self, args, kws)

    get_call_template.once_per_type = True  # type: ignore[attr-defined]
    dispatcher.Dispatcher.get_call_template = get_call_template  # type: ignore[method-assign]


_CONFIGURED: list[str | None] = []


def configure() -> str | None:
    """Choose where the compiled kernels are kept (see the module's docstring) and make sure
    a kernel's cache is used only with the sources it was compiled from. Runs once.

    Returns:
        The temporary folder when none of the preferred ones was writable (a
        :class:`KernelCacheWarning` is issued), else None.
    """
    if _CONFIGURED:
        return _CONFIGURED[0]
    from numba.core import caching, config

    from actionframes._jit import claims as _compile_claims

    _stamp_with_all_sources()
    _compile_once_per_type()
    _compile_claims.install_claims(kernel_folder, counted_as_compiling)
    chosen = None
    if not getattr(config, "CACHE_LOCATOR_CLASSES", None):
        tried = _preferred_folders()
        base = next((folder for _, folder in tried if _writable(folder / cache_key())), None)
        if base is None:
            fallback = _fallback_dir()
            base = Path(fallback) / "actionframes" if fallback else None
            where = "no writable cache location for the compiled kernels (" + ", ".join(w for w, _ in tried) + ")"
            if base is None or not _writable(base / cache_key()):
                warnings.warn(
                    f"actionframes: {where}, nor a temporary folder: numba may refuse the kernels; "
                    f"set {ENV_FOLDER} to a writable folder",
                    KernelCacheWarning,
                    stacklevel=3,
                )
                base = None
            else:
                chosen = str(base)
                warnings.warn(
                    f"actionframes: {where}; using {base} (set {ENV_FOLDER} to a writable folder to choose)",
                    KernelCacheWarning,
                    stacklevel=3,
                )
        if base is not None:
            _FOLDER.append(base / cache_key())
            locators = caching.CacheImpl._locator_classes
            if not any(getattr(c, "__name__", "") == "KernelLocator" for c in locators):
                locators.insert(0, _make_locator())  # type: ignore[arg-type]  # numba's list is untyped
            _lock_index_writes()
        _CONFIGURED.append(chosen)
        return chosen
    # numba's own locators, as asked: beside the sources, the home folder or NUMBA_CACHE_DIR
    sources = [
        _ROOT / "model" / "_kernels.py",
        _ROOT / "plugins" / "__init__.py",
        _ROOT.parent / "plugins" / "__init__.py",
    ]
    sources = [s for s in sources if s.exists()] or [Path(__file__)]
    if not all(_locatable(s) for s in sources):
        asked = os.environ.get("NUMBA_CACHE_DIR", "")
        folder = _fallback_dir()
        where = (
            "no writable cache location for the compiled kernels (beside the sources, in the home folder"
            + (f", NUMBA_CACHE_DIR={asked!r}" if asked else "")
            + ")"
        )
        if folder is None:
            warnings.warn(
                f"actionframes: {where}, nor a temporary folder: numba may refuse the kernels; "
                "set NUMBA_CACHE_DIR to a writable folder",
                KernelCacheWarning,
                stacklevel=3,
            )
        else:
            config.CACHE_DIR = folder  # type: ignore[attr-defined]  # numba's config attributes are set at run time
            warnings.warn(
                f"actionframes: {where}; using {folder} (set NUMBA_CACHE_DIR to a writable folder to choose)",
                KernelCacheWarning,
                stacklevel=3,
            )
            chosen = folder
    _CONFIGURED.append(chosen)
    return chosen


#: What the first run says, once, when numba starts compiling.
COMPILING_NOTE = f"compiling kernels (first run only, ~{COMPILE_SECONDS} s)"


_COMPILING = [0.0, 0, 0.0]  # seconds spent compiling (outermost compiles), depth, start of the current one


def compile_seconds() -> float:
    """Seconds spent so far compiling kernels inside :func:`note_compilation` blocks (the
    outermost compiles: a kernel's callees compile within it; waiting for another process's
    compile of the tick counts too), the current one included; progress estimates take it
    out of the running time."""
    total, depth, start = _COMPILING
    return total + (time.perf_counter() - start if depth else 0.0)


@contextmanager
def counted_as_compiling() -> Iterator[None]:
    """Count the block's time as compiling (:func:`compile_seconds`), once when nested."""
    if _COMPILING[1] == 0:
        _COMPILING[2] = time.perf_counter()
    _COMPILING[1] += 1
    try:
        yield
    finally:
        _COMPILING[1] -= 1
        if _COMPILING[1] == 0:
            _COMPILING[0] += time.perf_counter() - _COMPILING[2]


@contextmanager
def note_compilation(stream: TextIO, ahead: Callable[[], object] | None = None) -> Iterator[None]:
    """Within the block, say :data:`COMPILING_NOTE` on ``stream`` when numba starts compiling
    (never when every kernel comes from the cache), once, and then call ``ahead`` (a run that
    will call the control tick starts compiling the tick in a second process:
    :func:`actionframes.control.compile_ahead.start`); on a terminal, the line then names the kernel being
    compiled, or the one this process waits for. The time spent compiling is counted
    (:func:`compile_seconds`)."""
    from numba.core import event

    from actionframes._jit import claims as _compile_claims

    terminal = bool(getattr(stream, "isatty", lambda: False)())

    class Note(event.Listener):
        said = False
        waited = False

        def say(self, what: str | None, start_ahead: bool = True) -> None:
            if not self.said:
                self.said = True
                stream.write(COMPILING_NOTE + ("" if terminal else "\n"))
                if ahead is not None and start_ahead:
                    ahead()
            elif terminal and what is not None:
                stream.write(f"\r{COMPILING_NOTE}: {what} ({compile_seconds():.0f} s)\033[K")
            stream.flush()

        def on_start(self, ev) -> None:
            if _COMPILING[1] == 0:
                func = getattr(ev.data.get("dispatcher"), "py_func", None)
                self.say(None if func is None else f"{func.__module__.rsplit('.', 1)[-1].lstrip('_')}.{func.__name__}")
            if _COMPILING[1] == 0:
                _COMPILING[2] = time.perf_counter()
            _COMPILING[1] += 1

        def on_end(self, ev) -> None:
            _COMPILING[1] -= 1
            if _COMPILING[1] == 0:
                _COMPILING[0] += time.perf_counter() - _COMPILING[2]

        def waiting(self, name: str, seconds: float) -> None:
            if not self.said or terminal:
                self.say(f"{name}, in another process", start_ahead=False)
            elif not self.waited:
                stream.write(f"compiling {name} in another process: waiting for it\n")
                stream.flush()
            self.waited = True

    note = Note()
    _compile_claims.WAITING.append(note.waiting)
    try:
        with event.install_listener("numba:compile", note):
            yield
    finally:
        _compile_claims.WAITING.remove(note.waiting)


def compiled_note(seconds: float) -> str:
    """The line saying how long the kernels took to compile (after :data:`COMPILING_NOTE`)."""
    return f"kernels compiled in {seconds:.0f} s (cached for the next runs)"


__all__ = [
    "COMPILE_SECONDS",
    "COMPILING_NOTE",
    "ENV_FOLDER",
    "KernelCacheWarning",
    "cache_key",
    "configure",
    "compile_seconds",
    "counted_as_compiling",
    "compiled_note",
    "kernel_folder",
    "note_compilation",
    "sources_digest",
]
