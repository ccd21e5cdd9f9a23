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
def captured_output() -> Iterator[list[str]]:
    """Catch what C code prints to file descriptors 1 and 2 inside the block (PyBullet's
    b3Warning lines, "Bad inertia tensor properties ..." among them, go to standard output).

    Yields:
        A list, filled on leaving the block with the non-empty lines printed, in order
        (standard output's, then standard error's).
    """
    lines: list[str] = []
    saved: dict[int, int] = {}
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, ValueError):
            pass
    sinks = {fd: tempfile.TemporaryFile(mode="w+b") for fd in (1, 2)}
    try:
        for fd, sink in sinks.items():
            try:
                saved[fd] = os.dup(fd)
            except OSError:  # no such descriptor: nothing to catch there
                continue
            os.dup2(sink.fileno(), fd)
        yield lines
    finally:
        for fd, old in saved.items():
            os.dup2(old, fd)
            os.close(old)
        for sink in sinks.values():
            sink.seek(0)
            text = sink.read().decode("utf-8", errors="replace")
            sink.close()
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


__all__ = ["pb", "captured_output"]
