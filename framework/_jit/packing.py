"""Many arrays as two, for the arguments of a compiled call.

Every argument of a numba call is unboxed on each call: about 0.1 µs warm, and about
0.5 µs in a tick whose caches the other work of the machine evicted. A kernel called each
tick with many fixed arrays (a plan's tables, a criterion's geometry) takes them packed
instead: :func:`pack` once, when the arrays are made, and :func:`int_part` and
:func:`float_part` inside the kernel, which are views, not copies::

    ints, floats = pack([nodes, pairs], [radii, centres])      # once
    ...
    @njit
    def kernel(ints, floats, ...):
        nodes, pairs = int_part(ints, 0), int_part(ints, 1).reshape((-1, 2))  # 1-d views
        radii, centres = float_part(ints, floats, 0), float_part(ints, floats, 1)
"""

from __future__ import annotations

from collections import namedtuple
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes._jit import cache as _numba_cache

_numba_cache.configure()  # before the first @njit(cache=True)


def pack(ints: list[ArrayLike], floats: list[ArrayLike]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The int parts flattened into one int64 array and the float parts into one float64
    array, both read-only. The int array starts with the part counts and the boundaries of
    the int parts, then of the float parts; a part comes back 1-d (reshape it in the kernel)."""
    int_parts = [np.asarray(a, dtype=np.int64).reshape(-1) for a in ints]
    float_parts = [np.asarray(a, dtype=np.float64).reshape(-1) for a in floats]
    head = 2 + len(int_parts) + 1 + len(float_parts) + 1
    bounds_i, bounds_f = [head], [0]
    for a in int_parts:
        bounds_i.append(bounds_i[-1] + a.size)
    for b in float_parts:
        bounds_f.append(bounds_f[-1] + b.size)
    int_blob = np.concatenate(
        [np.array([len(int_parts), len(float_parts), *bounds_i, *bounds_f], dtype=np.int64), *int_parts]
    )
    float_blob = np.concatenate(float_parts) if float_parts else np.zeros(0)
    int_blob.flags.writeable = float_blob.flags.writeable = False
    return int_blob, float_blob


def indices(what: str, names: Sequence[str]) -> Any:
    """Each name's place in an order of parts, as an attribute: ``indices("Ints", ("row",
    "cols")).cols == 1``. A named tuple of ints: at module level, compiled code reads its
    fields as constants, so a layout is written once, in its order of names, and read by
    name (``int_part(ints, INTS.cols)``); ``len`` of it is the number of parts."""
    return namedtuple(what, names)(*range(len(names)))


@njit(cache=True, nogil=True)
def int_part(ints, k):
    """Int part k of a :func:`pack` (1-d, a view)."""
    return ints[ints[2 + k] : ints[3 + k]]


@njit(cache=True, nogil=True)
def float_part(ints, floats, k):
    """Float part k of a :func:`pack` (1-d, a view)."""
    o = 3 + ints[0] + k
    return floats[ints[o] : ints[o + 1]]


__all__ = ["pack", "indices", "int_part", "float_part"]
