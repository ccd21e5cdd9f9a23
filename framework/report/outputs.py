"""Output files: checked before a run starts, written atomically when it ends.

A long run that fails at its very end because ``--report`` names a folder wastes the
run, so :func:`check_output` refuses such a path up front. :func:`write_atomic` writes
to a temporary file in the destination's own folder and renames it into place
(``os.replace``, atomic on POSIX and Windows), so a reader sees the old file or the
whole new one, never half of it, and a failed write (a full disk) leaves nothing behind.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from actionframes.errors import ParameterError


class OutputError(ParameterError):
    """An output path cannot be written (a folder, under a file, a missing or read-only folder, a full disk)."""


def check_output(path: str | os.PathLike, option: str) -> Path:
    """Refuse an output path that cannot be written, before any work is done.

    Args:
        path: the file to be written.
        option: what names it in messages, e.g. ``"--report"``.

    Returns:
        The path.

    Raises:
        OutputError: the path is a folder, lies under a file, its folder does not exist
            or cannot be written to (tried with a real temporary file, so it also holds
            for root and for read-only file systems).
    """
    p = Path(path)
    where = f"{option} {str(path)!r}"
    if str(path) == "" or p.name in ("", ".", ".."):
        raise OutputError(f"{where}: give a file name, not a folder")
    if p.exists() and not p.is_dir() and not p.is_file():  # /dev/stdout, a pipe: written in place
        return p
    if p.is_dir():
        raise OutputError(f"{where}: is a folder; give a file name inside it (e.g. {str(p / 'out')!r})")
    p = Path(os.path.realpath(p)) if p.is_symlink() else p  # a link's target is written
    parent = p.parent
    ancestor = parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        raise OutputError(f"{where}: {str(ancestor)!r} is a file, not a folder")
    if not parent.exists():
        raise OutputError(f"{where}: the folder {str(parent)!r} does not exist")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=f".{p.name}.", suffix=".probe")
    except OSError as exc:
        raise OutputError(f"{where}: cannot write in the folder {str(parent)!r} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(probe)
    return p


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(
    path: str | os.PathLike, mode: str = "w", *, encoding: str | None = "utf-8", option: str = "output"
) -> Iterator[IO]:
    """A file object for ``path`` that appears there only once the block has ended without error.

    Args:
        path: the destination.
        mode: ``"w"`` (text) or ``"wb"`` (bytes).
        encoding: for text mode.
        option: what names the path in messages.

    Raises:
        OutputError: the temporary file cannot be made or written (the destination is
            left as it was and no temporary file is left behind).
    """
    if mode not in ("w", "wb"):
        raise ParameterError(f"atomic_open: mode must be 'w' or 'wb', got {mode!r}")
    p = Path(path)
    if p.exists() and not p.is_file():  # /dev/stdout, a pipe: no rename possible, written in place
        try:
            with open(p, mode, encoding=None if "b" in mode else encoding) as fh:
                yield fh
        except OSError as exc:
            raise OutputError(f"{option} {str(path)!r}: cannot write ({exc.strerror or exc})") from exc
        return
    if p.is_symlink():  # replace the link's target, keep the link
        p = Path(os.path.realpath(p))
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"{option} {str(path)!r}: cannot write ({exc.strerror or exc})") from None
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # the permissions a plain open() would give
        with os.fdopen(fd, mode, encoding=None if "b" in mode else encoding) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OutputError(
                f"{option} {str(path)!r}: cannot write ({exc.strerror or exc}); the file was left as it was"
            ) from exc
        raise


def write_atomic(path: str | os.PathLike, data: bytes | str, *, option: str = "output") -> Path:
    """Write ``data`` (bytes, or text as UTF-8) to ``path`` atomically; returns the path.

    Raises:
        OutputError: as for :func:`atomic_open`.
    """
    with atomic_open(path, "wb" if isinstance(data, bytes) else "w", option=option) as fh:
        fh.write(data)
    return Path(path)


__all__ = ["OutputError", "check_output", "atomic_open", "write_atomic"]
