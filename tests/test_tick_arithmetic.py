"""The arithmetic the compiled tick and the Python code share, one copy each: the
interval blend, the sum of the criteria's gradients, the priority levels' row ends and
the finiteness check of what the solve is handed."""

from __future__ import annotations

import numpy as np
import pytest

from actionframes.control._tick import INTERVAL_BLEND, interval_error, interval_rows, weighted_gradient
from actionframes.control.controller import level_sizes
from actionframes.control.solver import level_ends, squares_finite


def test_the_interval_blend_is_the_smoothstep_inside_the_bounds():
    rng = np.random.default_rng(3)
    half = np.array([0.0, 0.1, 0.1, 0.1, 0.1, 0.5, 0.0])
    e = np.array([0.3, 0.25, -0.25, 0.1, -0.095, 0.01, -0.2])
    out, a = interval_error(e, half)
    np.testing.assert_array_equal(out, [0.3, 0.15, -0.15, 0.0, 0.0, 0.0, -0.2])  # Δe: past the nearer bound
    assert a[0] == a[6] == 1.0 and a[1] == a[2] == a[3] == 1.0  # plain, outside, at the bound
    s = 0.005 / (INTERVAL_BLEND * 0.1)  # 0.005 inside the bound of the zone 0.02 wide
    assert a[4] == pytest.approx(1.0 - s * s * (3.0 - 2.0 * s), abs=1e-15)
    assert a[5] == 0.0  # deeper inside than the zone
    for _ in range(20):  # the kernel writing into given arrays is the same arithmetic
        e, half = rng.normal(size=9), np.abs(rng.normal(size=9)) * (rng.random(9) < 0.7)
        eI, act = np.empty(9), np.empty(9)
        interval_rows(e, half, eI, act)
        out, a = interval_error(e, half)
        np.testing.assert_array_equal(eI, out)
        np.testing.assert_array_equal(act, a)
        assert np.all((0.0 <= a) & (a <= 1.0))


def test_the_gradient_sum_skips_the_criteria_at_alpha_zero_and_keeps_their_order():
    rng = np.random.default_rng(4)
    G = rng.normal(size=(4, 7))
    alpha = np.array([1.0, 0.0, 2.5, 0.3])
    g = np.full(7, np.nan)
    assert weighted_gradient(alpha, G, g)
    np.testing.assert_array_equal(g, (G[0] + 2.5 * G[2]) + 0.3 * G[3])  # in order, α = 1 not multiplied
    assert not weighted_gradient(np.zeros(4), G, g)
    np.testing.assert_array_equal(g, np.zeros(7))


def test_the_level_ends_join_runs_of_one_priority_among_the_active_tasks():
    act = np.array([1.0, 0.5, 0.0, 1.0, 1.0, 0.0])
    priority = np.array([0, 0, 1, 1, 2, 3])
    row = np.array([0, 6, 12, 15, 17, 20, 21])
    np.testing.assert_array_equal(level_ends(act, priority, row), [12, 14, 17])
    assert level_sizes([(0, 6), (0, 6), (1, 2), (2, 3)]) == [12, 2, 3]
    assert level_sizes([]) == []


@pytest.mark.parametrize("where", ["J", "dx", "g"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e160])
def test_the_finiteness_check_refuses_nan_inf_and_entries_whose_squares_overflow(where, bad):
    arrays = {"J": np.ones((3, 4)), "dx": np.ones(3), "g": np.ones(4)}
    assert squares_finite(arrays["J"], arrays["dx"], arrays["g"])
    arrays[where].reshape(-1)[1] = bad
    assert not squares_finite(arrays["J"], arrays["dx"], arrays["g"])
