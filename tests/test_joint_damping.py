"""Joint damping beyond what PyBullet's explicit step integrates is capped at inertia / step."""

import numpy as np
import pytest

from actionframes.physics.joint_damping import damping_caps


def test_only_damping_above_inertia_over_step_is_capped_to_it():
    M = np.diag([2e-5, 1e-2])  # a finger joint and a heavy one
    caps = damping_caps(["finger", "hip"], [3.0, 3.0], M, 1e-3)
    assert [c.joint for c in caps] == ["finger"]
    assert caps[0].capped == pytest.approx(2e-5 / 1e-3) and caps[0].inertia == pytest.approx(2e-5)
    assert "finger" in str(caps[0]) and "lowered to 0.02" in str(caps[0])


def test_the_inertia_is_the_smallest_the_joint_sees_and_base_rows_are_dropped():
    # coupled joints: with the other free, a joint moves 1/(M^-1)_ii < M_ii
    J = np.array([[1.0, 0.9], [0.9, 1.0]]) * 1e-4
    M = np.block([[np.eye(6), np.zeros((6, 2))], [np.zeros((2, 6)), J]])
    caps = damping_caps(["a", "b"], [1.0, 0.0], M, 1e-3)
    assert len(caps) == 1 and caps[0].inertia == pytest.approx(1.0 / np.linalg.inv(J)[0, 0])


def test_no_damping_no_caps():
    assert damping_caps(["a"], [0.0], np.eye(1), 1e-3) == []
