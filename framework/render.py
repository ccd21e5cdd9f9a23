"""Headless pictures of a simulation with PyBullet's TinyRenderer, written as PNG.

The PNG writer uses the standard library only (zlib + struct): 8-bit RGB, no filtering.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .errors import ParameterError
from .outputs import write_atomic
from .physics._pybullet import pb


def snapshot(
    sim,
    *,
    width: int = 480,
    height: int = 360,
    distance: float = 2.0,
    yaw: float = 30.0,
    pitch: float = -12.0,
    target: Sequence[float] = (0.1, 0.0, 0.7),
    fov: float = 50.0,
) -> NDArray[np.uint8]:
    """A picture of the simulation's current state, (height, width, 3) uint8 RGB.

    Args:
        sim: a :class:`~actionframes.physics.Simulation`.
        width, height: [px].
        distance: camera distance from ``target`` [m]; yaw, pitch: camera angles [deg]
            (PyBullet's debug-camera convention: yaw 0 looks along +y, from the right of a robot
            facing +x; 90 from its front; pitch < 0 looks down).
        target: the point looked at [m].
        fov: vertical field of view [deg].
    """
    view = pb.computeViewMatrixFromYawPitchRoll(list(map(float, target)), float(distance), float(yaw), float(pitch),
                                                0.0, 2, physicsClientId=sim.client)
    proj = pb.computeProjectionMatrixFOV(float(fov), width / height, 0.05, 20.0, physicsClientId=sim.client)
    _, _, rgba, _, _ = pb.getCameraImage(int(width), int(height), view, proj, renderer=pb.ER_TINY_RENDERER,
                                         lightDirection=[0.4, -0.6, 1.0], shadow=0, physicsClientId=sim.client)
    image = np.asarray(rgba, dtype=np.uint8).reshape(int(height), int(width), 4)
    return np.ascontiguousarray(image[:, :, :3])


def strip(images: Sequence[NDArray[np.uint8]], gap: int = 4, color: Sequence[int] = (255, 255, 255)) -> NDArray[np.uint8]:
    """Key frames side by side, separated by ``gap`` pixels of ``color``, (h, w·k + gap·(k−1), 3)."""
    if not images:
        raise ParameterError("strip needs at least one image")
    for k, im in enumerate(images):
        if not isinstance(im, np.ndarray) or im.dtype != np.uint8 or im.ndim != 3 or im.shape[2] != 3:
            raise ParameterError(f"strip: image {k} must be a (h, w, 3) uint8 RGB array, got "
                                 f"{getattr(im, 'dtype', type(im).__name__)} {np.shape(im)}")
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


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    """An RGB (h, w, 3) or grey (h, w) uint8 image encoded as PNG."""
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] != 3):
        raise ParameterError(f"png_bytes takes a (h, w, 3) or (h, w) uint8 image, got {a.dtype} {a.shape}")
    h, w = a.shape[:2]
    if h == 0 or w == 0:
        raise ParameterError(f"png_bytes: the image is empty ({a.shape})")
    color_type = 2 if a.ndim == 3 else 0
    raw = np.concatenate([np.zeros((h, 1), dtype=np.uint8), a.reshape(h, -1)], axis=1).tobytes()  # filter 0 per row

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")


def write_png(path: str | Path, image: NDArray[np.uint8], *, option: str = "picture") -> Path:
    """Write an image as a PNG file, atomically (a reader never sees half a picture); returns the path.

    Raises:
        OutputError: the file cannot be written (``option`` names it in the message).
    """
    return write_atomic(path, png_bytes(image), option=option)


def read_png(path: str | Path) -> NDArray[np.uint8]:
    """Read back a PNG written by :func:`write_png` (8-bit RGB or grey, filter 0 only).

    Raises:
        ParameterError: the file cannot be read, is not a PNG, or is truncated.
    """
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the picture ({exc.strerror or exc})") from None
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ParameterError(f"{path}: not a PNG file")
    try:
        return _decode_png(data, path)
    except (struct.error, zlib.error, ValueError) as exc:
        raise ParameterError(f"{path}: a truncated or damaged PNG file ({exc})") from None


def _decode_png(data: bytes, path: str | Path) -> NDArray[np.uint8]:
    pos, idat, w, h = 8, b"", 0, 0
    color_type = 2
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            w, h, _, color_type = struct.unpack(">IIBB", body[:10])
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    channels = 3 if color_type == 2 else 1
    rows = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + w * channels)
    if np.any(rows[:, 0]):
        raise ParameterError(f"{path}: only unfiltered PNG rows are supported")
    pixels = rows[:, 1:]
    return pixels.reshape(h, w, 3) if channels == 3 else pixels.reshape(h, w)


__all__ = ["snapshot", "strip", "png_bytes", "write_png", "read_png"]
