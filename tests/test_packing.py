"""actionframes._jit.packing: many arrays as two for a compiled call, read back as views."""

from __future__ import annotations

import numpy as np
from numba import njit

from actionframes._jit.packing import float_part, int_part, pack


@njit
def _unpack(ints, floats):
    return (
        int_part(ints, 0).reshape((-1, 2)),
        int_part(ints, 1),
        int_part(ints, 2),
        float_part(ints, floats, 0).reshape((-1, 3, 3)),
        float_part(ints, floats, 1),
    )


def test_the_parts_come_back_as_they_went_in_from_compiled_code():
    pairs = np.arange(10).reshape(5, 2)
    rotations = np.random.default_rng(0).normal(size=(4, 3, 3))
    ints, floats = pack([pairs, np.zeros(0, dtype=np.int64), [7, -1]], [rotations, (0.5,)])
    assert ints.dtype == np.int64 and floats.dtype == np.float64
    assert not ints.flags.writeable and not floats.flags.writeable
    p, empty, last, R, half = _unpack(ints, floats)
    np.testing.assert_array_equal(p, pairs)
    assert empty.shape == (0,)
    np.testing.assert_array_equal(last, [7, -1])
    np.testing.assert_array_equal(R, rotations)
    np.testing.assert_array_equal(half, [0.5])
    np.testing.assert_array_equal(int_part(ints, 1), empty)  # and from Python


def test_no_float_parts():
    ints, floats = pack([[1, 2, 3]], [])
    assert floats.shape == (0,)
    np.testing.assert_array_equal(int_part(ints, 0), [1, 2, 3])
