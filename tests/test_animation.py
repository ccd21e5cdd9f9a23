"""Animations: frame timing, verdicts overlaid as they stood, key frames with their times."""

from __future__ import annotations

import io
import math
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from actionframes.errors import ParameterError
from actionframes.report import animation

PASSED = SimpleNamespace(name="collisions", passed=True, figures={"first_violation_at": None})
FELL = SimpleNamespace(
    name="balance", passed=False, figures={"fell_at": 0.6, "cop_margin_failed_at": 0.4, "slipped_at": None}
)
UNTIMED = SimpleNamespace(name="tracking", passed=False, figures={"max_joint_error": 0.3})


def red(image):
    return ((image[:, :, 0] > 150) & (image[:, :, 1] < 90) & (image[:, :, 2] < 90)).sum()


def green(image):
    return ((image[:, :, 1] > 100) & (image[:, :, 0] < 70) & (image[:, :, 2] < 100)).sum()


def test_a_verdict_fails_from_its_earliest_failure_time():
    assert animation.failure_time(PASSED) == math.inf
    assert animation.failure_time(FELL) == 0.4
    assert animation.failure_time(UNTIMED) == 0.0
    texts = [text.strip() for text, _ in animation.verdict_line([PASSED, FELL], 0.3)]
    assert texts == ["collisions ok", "balance ok"]
    runs = animation.verdict_line([PASSED, FELL], 0.4)
    assert runs[1] == ("  balance FAIL", animation.FAIL_RGB)


def test_key_frames_spread_over_the_run():
    times = [0.1 * k for k in range(31)]
    assert animation.key_frames(4, times) == [0, 10, 20, 30]
    assert animation.key_frames(1, times) == [30]
    assert animation.key_frames(50, times[:3]) == [0, 1, 2]
    assert animation.frame_count(3.0) == 31


def test_the_gif_has_every_frame_timed_scaled_and_labelled():
    grey = np.full((300, 480, 3), 200, dtype=np.uint8)
    times = [0.0, 0.2, 0.4, 0.6]
    data = animation.gif_bytes([grey] * 4, times, [FELL])
    with Image.open(io.BytesIO(data)) as gif:
        assert gif.format == "GIF" and gif.n_frames == 4 and gif.size == (animation.MAX_WIDTH, 225)
        durations, frames = [], []
        for k in range(4):
            gif.seek(k)
            durations.append(gif.info["duration"])
            frames.append(np.asarray(gif.convert("RGB")))
        assert gif.info.get("loop") == 0
    assert durations[:3] == [200, 200, 200] and durations[3] >= 1000
    assert green(frames[0]) > 10 and red(frames[0]) == 0  # balance ok before t = 0.4 s
    assert red(frames[2]) > 10  # and failed from then on
    assert not np.array_equal(frames[0], frames[1])  # the time label changes


def test_an_animation_needs_frames_with_times():
    with pytest.raises(ParameterError, match="frame"):
        animation.gif_bytes([], [])
    with pytest.raises(ParameterError, match="time"):
        animation.labelled_strip([np.zeros((4, 4, 3), np.uint8)], [0.0, 1.0], 2)


def test_the_strip_labels_each_key_frame_with_its_time():
    frames = [np.full((60, 120, 3), 255, dtype=np.uint8) for _ in range(5)]
    strip = animation.labelled_strip(frames, [0.0, 0.5, 1.0, 1.5, 2.0], 3)
    assert strip.shape == (60, 3 * 120 + 2 * 4, 3)
    for k in range(3):
        part = strip[:, k * 124 : k * 124 + 120]
        assert (part.sum(axis=2) < 200).sum() > 10  # dark text on each frame
