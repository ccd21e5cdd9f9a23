"""Headless pictures of a simulation with PyBullet's TinyRenderer; PNG files and text labels
with Pillow."""

from __future__ import annotations

import io
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from actionframes.errors import ParameterError
from actionframes.physics._pybullet import pb
from actionframes.report.colours import neutral_visuals
from actionframes.report.outputs import write_atomic

if TYPE_CHECKING:
    from actionframes.physics import Simulation


_NEUTRAL: weakref.WeakSet = weakref.WeakSet()


def snapshot(
    sim: Simulation,
    *,
    width: int = 480,
    height: int = 360,
    distance: float = 2.0,
    yaw: float = 30.0,
    pitch: float = -12.0,
    target: Sequence[float] = (0.1, 0.0, 0.7),
    fov: float = 50.0,
) -> NDArray[np.uint8]:
    """A picture of the simulation's current state, (height, width, 3) uint8 RGB; the robot's
    visuals without a material drawn grey (:func:`actionframes.report.colours.neutral_visuals`).

    Args:
        sim: a :class:`~actionframes.physics.Simulation`.
        width, height: [px].
        distance: camera distance from ``target`` [m]; yaw, pitch: camera angles [deg]
            (PyBullet's debug-camera convention: yaw 0 looks along +y, from the right of a robot
            facing +x; 90 from its front; pitch < 0 looks down).
        target: the point looked at [m].
        fov: vertical field of view [deg].
    """
    if sim not in _NEUTRAL:  # once per simulation: visuals without a material in grey, not white
        neutral_visuals(sim)
        _NEUTRAL.add(sim)
    view = pb.computeViewMatrixFromYawPitchRoll(
        list(map(float, target)), float(distance), float(yaw), float(pitch), 0.0, 2, physicsClientId=sim.client
    )
    proj = pb.computeProjectionMatrixFOV(float(fov), width / height, 0.05, 20.0, physicsClientId=sim.client)
    _, _, rgba, _, _ = pb.getCameraImage(
        int(width),
        int(height),
        view,
        proj,
        renderer=pb.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0],
        shadow=0,
        physicsClientId=sim.client,
    )
    image = np.asarray(rgba, dtype=np.uint8).reshape(int(height), int(width), 4)
    return np.ascontiguousarray(image[:, :, :3])


def strip(
    images: Sequence[NDArray[np.uint8]], gap: int = 4, color: Sequence[int] = (255, 255, 255)
) -> NDArray[np.uint8]:
    """Key frames side by side, separated by ``gap`` pixels of ``color``, (h, w·k + gap·(k−1), 3)."""
    if not images:
        raise ParameterError("strip needs at least one image")
    for k, im in enumerate(images):
        if not isinstance(im, np.ndarray) or im.dtype != np.uint8 or im.ndim != 3 or im.shape[2] != 3:
            raise ParameterError(
                f"strip: image {k} must be a (h, w, 3) uint8 RGB array, got "
                f"{getattr(im, 'dtype', type(im).__name__)} {np.shape(im)}"
            )
    h = max(im.shape[0] for im in images)
    parts = []
    for k, im in enumerate(images):
        if k:
            parts.append(np.broadcast_to(np.asarray(color, dtype=np.uint8), (h, gap, 3)))
        if im.shape[0] < h:
            pad = np.broadcast_to(np.asarray(color, dtype=np.uint8), (h - im.shape[0], im.shape[1], 3))
            im = np.concatenate([im, pad])
        parts.append(im)
    return np.ascontiguousarray(np.concatenate(parts, axis=1))


def _checked(image: NDArray[np.uint8], what: str) -> NDArray[np.uint8]:
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] != 3):
        raise ParameterError(f"{what} takes a (h, w, 3) or (h, w) uint8 image, got {a.dtype} {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise ParameterError(f"{what}: the image is empty ({a.shape})")
    return np.ascontiguousarray(a)


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    """An RGB (h, w, 3) or grey (h, w) uint8 image encoded as PNG."""
    buffer = io.BytesIO()
    Image.fromarray(_checked(image, "png_bytes")).save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def write_png(path: str | Path, image: NDArray[np.uint8], *, option: str = "picture") -> Path:
    """Write an image as a PNG file, atomically (a reader never sees half a picture); returns the path.

    Raises:
        OutputError: the file cannot be written (``option`` names it in the message).
    """
    return write_atomic(path, png_bytes(image), option=option)


def read_png(path: str | Path) -> NDArray[np.uint8]:
    """Read a PNG file as (h, w, 3) RGB or (h, w) grey uint8 pixels.

    Raises:
        ParameterError: the file cannot be read, is not a PNG, or is truncated.
    """
    try:
        with Image.open(path) as picture:
            if picture.format != "PNG":
                raise ParameterError(f"{path}: not a PNG file (a {picture.format} image)")
            mode = "L" if picture.mode in ("L", "1", "I;16") else "RGB"
            return np.asarray(picture.convert(mode), dtype=np.uint8)
    except FileNotFoundError:
        raise ParameterError(f"{path}: cannot read the picture (No such file or directory)") from None
    except (OSError, ValueError) as exc:  # Pillow's UnidentifiedImageError is an OSError
        raise ParameterError(f"{path}: a truncated or damaged PNG file, or not a PNG at all ({exc})") from None


def font(size: int = 14) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's bundled sans-serif font at ``size`` [px] (no system fonts needed)."""
    return ImageFont.load_default(size=size)


def label(
    image: NDArray[np.uint8],
    lines: Sequence[str | Sequence[tuple[str, Sequence[int]]]],
    *,
    size: int = 14,
    corner: str = "top-left",
) -> NDArray[np.uint8]:
    """Text on a translucent white box in a corner of a copy of an RGB image.

    Args:
        image: (h, w, 3) uint8.
        lines: one entry per line: a string (drawn black), or runs of (text, RGB colour).
        size: font size [px].
        corner: "top-left", "top-right", "bottom-left" or "bottom-right".
    """
    corners = ("top-left", "top-right", "bottom-left", "bottom-right")
    if corner not in corners:
        raise ParameterError(f"label corner {corner!r}: expected one of {', '.join(corners)}")
    picture = Image.fromarray(_checked(image, "label")).convert("RGBA")
    typeface = font(size)
    runs = [[(line, (0, 0, 0))] if isinstance(line, str) else list(line) for line in lines]
    step = int(round(size * 1.25))
    widths = [sum(typeface.getlength(text) for text, _ in line) for line in runs]
    box_w, box_h = int(max(widths, default=0)) + 8, step * len(runs) + 6
    x0 = 4 if corner.endswith("left") else picture.width - box_w - 4
    y0 = 4 if corner.startswith("top") else picture.height - box_h - 4
    overlay = Image.new("RGBA", picture.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(overlay)
    draw.rectangle((x0, y0, x0 + box_w, y0 + box_h), fill=(255, 255, 255, 200))
    for k, line in enumerate(runs):
        x = x0 + 4.0
        for text, colour in line:
            draw.text((x, y0 + 3 + k * step), text, fill=(*map(int, colour), 255), font=typeface)
            x += typeface.getlength(text)
    return np.asarray(Image.alpha_composite(picture, overlay).convert("RGB"), dtype=np.uint8)


__all__ = ["snapshot", "strip", "png_bytes", "write_png", "read_png", "font", "label"]
