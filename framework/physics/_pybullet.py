"""Import PyBullet without its build-time banner (it writes one line to file descriptor 2
on import, which would break the command line's one-line error messages), and catch what
it prints there later (:func:`captured_stderr`)."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager


def _import_quietly():
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        saved = os.dup(2)
    except OSError:  # no stderr descriptor at all
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet


pb = _import_quietly()


@contextmanager
def captured_stderr() -> Iterator[list[str]]:
    """Catch what C code writes to file descriptor 2 inside the block (PyBullet's
    b3Warning lines: "Bad inertia tensor properties ...", unknown URDF tags, ...).

    Yields:
        A list, filled on leaving the block with the non-empty lines written, in order.
    """
    lines: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no stderr descriptor: nothing to catch
        yield lines
        return
    sys.stderr.flush()
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


__all__ = ["pb", "captured_stderr"]
