"""actionframes._jit.borrowed: an array's alias that compiled code does not reference count."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError
from numba.core.unsafe.refcount import get_refcount

from actionframes._jit.borrowed import borrowed


@njit
def _owner_count_with_ten_views(a, borrow):
    """The owner's reference count before and while a list holds ten views of it (or of
    its borrowed alias)."""
    before = get_refcount(a)
    source = borrowed(a) if borrow else a
    views = [source[k:] for k in range(10)]
    during = get_refcount(a)
    return before, during, len(views)


def test_views_of_a_borrowed_array_are_not_counted():
    a = np.arange(12.0)
    before, during, _ = _owner_count_with_ten_views(a, False)
    assert during >= before + 10  # the control: every view of the owner counts
    before, during, _ = _owner_count_with_ten_views(a, True)
    assert during == before


@njit
def _write_through(a):
    b = borrowed(a)
    b[1, 2] = -1.0
    v = b[1]
    return b.shape[0], b.shape[1], b.strides[0], v[2], b.sum()


def test_a_borrowed_array_is_the_same_data_shape_and_strides():
    a = np.arange(12.0).reshape(3, 4)
    rows, cols, stride, seen, total = _write_through(a)
    assert (rows, cols, stride) == (3, 4, a.strides[0])
    assert seen == -1.0 and a[1, 2] == -1.0  # written through to the owner
    assert total == a.sum()


@njit
def _of_a_number(x):
    return borrowed(x)


def test_only_arrays_are_borrowed():
    with pytest.raises(TypingError):
        _of_a_number(1.0)
