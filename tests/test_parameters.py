"""Validation helpers for plugin parameters."""

from __future__ import annotations

import numpy as np
import pytest

from actionframes import parameters as par
from actionframes.errors import ParameterError, UnknownNameError


def test_body_index(robot):
    assert par.body_index(robot, "head", "effector", "T") == robot.body_index("head")
    assert par.body_index(robot, 3, "effector", "T") == 3
    with pytest.raises(
        UnknownNameError, match=r"unknown body 'haed' in parameter 'effector' of T \(robot 'humanoid'\)"
    ):
        par.body_index(robot, "haed", "effector", "T")
    with pytest.raises(ParameterError, match="outside"):
        par.body_index(robot, 99, "effector", "T")
    for bad in (None, True, 1.5, ["head"]):
        with pytest.raises(ParameterError, match="must be a body name"):
            par.body_index(robot, bad, "effector", "T")


def test_joint_indices(robot):
    assert par.joint_indices(robot, "l_knee", "joints", "T") == (robot.joint_index("l_knee"),)
    assert par.joint_indices(robot, ("r_knee", 0), "joints", "T") == (robot.joint_index("r_knee"), 0)
    with pytest.raises(UnknownNameError, match="'l_knee'"):
        par.joint_indices(robot, ["l_kne"], "joints", "T")
    for bad in ([], None, {"l_knee": 1}, [True], [1.5], ["l_knee", "l_knee"]):
        with pytest.raises(ParameterError):
            par.joint_indices(robot, bad, "joints", "T")


def test_components():
    assert par.components("xz", "components", "T") == ("xz", (0, 2))
    assert par.components("zyx", "components", "T") == ("zyx", (2, 1, 0))
    for bad, match in [
        ("", "non-empty"),
        ("xw", "'w' is not one of"),
        ("yy", "twice"),
        (None, "non-empty"),
        ("X", "'X' is not one of"),
    ]:
        with pytest.raises(ParameterError, match=match):
            par.components(bad, "components", "T")


def test_vector_and_axis():
    v = par.vector([1, 2, 3], 3, "point", "T")
    assert v.dtype == float and not v.flags.writeable
    for bad, match in [
        ((1, 2), "must have 3"),
        ([[1, 2, 3]], "must have 3"),
        ("abc", "must be 3 numbers"),
        ((1, np.nan, 0), "finite"),
        ((np.inf, 0, 0), "finite"),
    ]:
        with pytest.raises(ParameterError, match=match):
            par.vector(bad, 3, "point", "T")
    np.testing.assert_array_equal(par.axis("-y", "axis", "T"), [0, -1, 0])
    np.testing.assert_allclose(par.axis((0, 3, 4), "axis", "T"), [0, 0.6, 0.8])
    assert par.axis_text(par.axis("-z", "axis", "T")) == "-z"
    assert par.axis_text(par.axis((0, 3, 4), "axis", "T")) == "(0.0, 0.6, 0.8)"
    with pytest.raises(ParameterError, match="nonzero"):
        par.axis((0, 0, 1e-12), "axis", "T")
    with pytest.raises(ParameterError, match="not an axis"):
        par.axis("up", "axis", "T")
