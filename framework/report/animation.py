"""Animations of a run: every frame labelled with its time and the verdicts so far, as GIF.

A verdict is drawn "ok" (green) until the time of its first failure and "FAIL" (red) from
then on; a failed check whose failure has no time (e.g. a margin judged over the whole run)
is drawn failed from the start. The key-frame strip takes evenly spaced frames of the same
run, each labelled with its time.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from actionframes.errors import ParameterError
from actionframes.report import render

OK_RGB = (20, 130, 50)
FAIL_RGB = (200, 30, 30)
#: Frames per second of animations, and the width [px] they are scaled down to at most.
FPS = 10.0
MAX_WIDTH = 360


def failure_time(verdict: Any) -> float:
    """[s] at which a verdict first failed: +inf when it passed, 0 when its failure has no time.

    The time is the earliest of the validator's figures named ``*_at`` (``fell_at``,
    ``first_violation_at``, ``joint_failed_at``...).
    """
    if verdict.passed:
        return math.inf
    times = [
        float(v)
        for k, v in verdict.figures.items()
        if k.endswith("_at") and isinstance(v, (int, float)) and math.isfinite(v)
    ]
    return min(times, default=0.0)


def verdict_line(verdicts: Sequence[Any], t: float) -> list[tuple[str, Sequence[int]]]:
    """The verdicts as coloured runs of text at time ``t`` [s]."""
    runs: list[tuple[str, Sequence[int]]] = []
    for k, v in enumerate(verdicts):
        failed = t >= failure_time(v)
        runs.append((("  " if k else "") + f"{v.name} {'FAIL' if failed else 'ok'}", FAIL_RGB if failed else OK_RGB))
    return runs


def annotate(image: NDArray[np.uint8], t: float, verdicts: Sequence[Any] = (), size: int = 14) -> NDArray[np.uint8]:
    """A frame with ``t = … s`` and, when given, the verdicts at that time in its top-left corner."""
    lines: list[Any] = [f"t = {t:.2f} s"]
    if verdicts:
        lines.append(verdict_line(verdicts, t))
    return render.label(image, lines, size=size, corner="bottom-left")


def key_frames(count: int, times: Sequence[float]) -> list[int]:
    """Indices of ``count`` frames evenly spread over a run's frames (first and last kept)."""
    n = len(times)
    if n == 0:
        return []
    if count <= 1:
        return [n - 1]
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, min(count, n))})


def labelled_strip(images: Sequence[NDArray[np.uint8]], times: Sequence[float], count: int) -> NDArray[np.uint8]:
    """``count`` key frames of a run side by side, each labelled with its time."""
    if len(images) != len(times):
        raise ParameterError(f"labelled_strip: {len(images)} image(s) but {len(times)} time(s)")
    picks = key_frames(count, times)
    if not picks:
        raise ParameterError("labelled_strip needs at least one image")
    return render.strip([annotate(images[k], times[k]) for k in picks])


def gif_bytes(
    images: Sequence[NDArray[np.uint8]],
    times: Sequence[float],
    verdicts: Sequence[Any] = (),
    *,
    max_width: int = MAX_WIDTH,
) -> bytes:
    """An animated GIF of a run's frames (each shown for its share of the run's time), looping.

    Args:
        images: (h, w, 3) uint8 frames; times: their times [s], increasing.
        verdicts: the run's verdicts, overlaid as they stood at each frame's time.
        max_width: frames wider than this [px] are scaled down (keeps the file small).
    """
    if not images or len(images) != len(times):
        raise ParameterError(
            f"an animation needs frames with their times, got {len(images)} frame(s) and {len(times)} time(s)"
        )
    frames = []
    for image, t in zip(images, times):
        picture = Image.fromarray(image)
        if picture.width > max_width:
            scale = max_width / picture.width
            picture = picture.resize((max_width, max(1, round(picture.height * scale))), Image.Resampling.LANCZOS)
        labelled = annotate(np.asarray(picture), t, verdicts, size=12)
        frames.append(Image.fromarray(labelled).quantize(colors=128, method=Image.Quantize.MEDIANCUT))
    steps = np.diff(np.asarray(times, dtype=float))
    durations = [int(round(1000 * d)) for d in steps] + [1500]  # hold the last frame
    durations = [max(20, d) for d in durations]
    buffer = io.BytesIO()
    frames[0].save(
        buffer,
        format="GIF",
        save_all=True,
        append_images=frames[1:],
        duration=durations,
        loop=0,
        optimize=True,
        disposal=1,
    )
    return buffer.getvalue()


def write_gif(
    path: str | Path, images: Sequence[NDArray[np.uint8]], times: Sequence[float], verdicts: Sequence[Any] = ()
) -> Path:
    """Write :func:`gif_bytes` to ``path``; returns the path."""
    path = Path(path)
    path.write_bytes(gif_bytes(images, times, verdicts))
    return path


def frame_count(duration: float, fps: float = FPS) -> int:
    """Frames of an animation of a run of ``duration`` [s] at ``fps`` (first and last included)."""
    return max(2, int(round(duration * fps)) + 1)


__all__ = [
    "failure_time",
    "verdict_line",
    "annotate",
    "key_frames",
    "labelled_strip",
    "gif_bytes",
    "write_gif",
    "frame_count",
    "FPS",
    "MAX_WIDTH",
    "OK_RGB",
    "FAIL_RGB",
]
