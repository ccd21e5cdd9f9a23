"""The conformance helpers: they pass correct plugins and fail broken ones, saying where."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from actionframes import registry
from actionframes.descriptors.criterion import Criterion, CriterionValue
from actionframes.descriptors.frame import Frame, FrameJacobians, Pose
from actionframes.descriptors.task import Task
from actionframes.testing import (
    ConformanceError,
    ConformanceReport,
    check_conformance,
    check_criterion_gradient,
    check_frame,
    check_plugin_class,
    check_task_jacobian,
    rotation_vector,
)


# -- sample plugins -----------------------------------------------------------------------
class HandPosition(Task):
    """World position of the left hand tip [m].

    Args:
        sign: +1 for the correct Jacobian; -1 flips the column of ``flip`` (a bug).
        flip: name of the dof whose column is wrong when ``sign`` is -1.
        scale: factor of the error function (and the Jacobian when ``consistent``).
        consistent: whether the Jacobian follows the error's scale.
    """

    dim = 3
    component_names = ("x", "y", "z")

    def __init__(self, robot, *, sign=1, flip="l_elbow", scale=1.0, consistent=True, **kwargs):
        super().__init__(robot, **kwargs)
        self.sign, self.flip, self.scale, self.consistent = sign, robot.joint_index(flip), scale, consistent

    def value(self, kin):
        return kin.position("l_hand_tip").copy()

    def jacobian(self, kin):
        J = kin.jacobian("l_hand_tip")[:3] * (self.scale if self.consistent else 1.0)
        J[:, self.flip] *= self.sign
        return J

    def error(self, target, value):
        return self.scale * (np.asarray(target) - np.asarray(value))


class WrongShape(HandPosition):
    """Returns a Jacobian without the last column."""

    def jacobian(self, kin):
        return super().jacobian(kin)[:, :-1]


class Momentum(Task):
    """Linear momentum [kg m/s] (velocity level).

    Args:
        bias: added to the value (a bug when nonzero) [kg m/s].
    """

    dim = 3
    velocity_level = True

    def __init__(self, robot, *, bias=0.0, **kwargs):
        super().__init__(robot, **kwargs)
        self.bias = bias

    def value(self, kin):
        return kin.linear_momentum() + self.bias

    def jacobian(self, kin):
        return kin.linear_momentum_jacobian()


class Rest(Criterion):
    """½ Σ (q − q_home)² over the controlled dofs.

    Args:
        bug: 'none', 'gradient' (gradient off by a factor 2 on one dof), 'negative' (cost < 0),
            'shape' (gradient too short).
    """

    def __init__(self, robot, *, bug="none", weight=1.0):
        super().__init__(robot, weight=weight)
        self.bug = bug

    def evaluate(self, kin):
        d = (np.asarray(kin.q) - self.robot.q_home) * self.robot.controlled
        g = self.weight * d
        if self.bug == "gradient":
            g = g.copy()
            g[10] *= 2.0
        if self.bug == "shape":
            g = g[:-1]
        cost = 0.5 * self.weight * float(d @ d)
        return CriterionValue(-1.0 - cost if self.bug == "negative" else cost, g)


class BodyFrame(Frame):
    """The frame of a body.

    Args:
        body: the body.
        bug: 'none', 'JR' (rotational Jacobian sign flipped), 'R' (pose rotation scaled).
    """

    def __init__(self, robot, *, body="r_hand", bug="none"):
        super().__init__(robot)
        self.body, self.bug = body, bug

    def pose(self, kin):
        R = np.array(kin.rotation(self.body))
        return Pose(R * 1.01 if self.bug == "R" else R, np.array(kin.position(self.body)))

    def jacobians(self, kin):
        J = kin.jacobian(self.body)
        return FrameJacobians(J[:3], -J[3:] if self.bug == "JR" else J[3:])


# -- tasks ---------------------------------------------------------------------------------
def test_correct_task_passes(robot):
    report = check_task_jacobian(HandPosition(robot), robot, configurations=3)
    assert isinstance(report, ConformanceReport) and report.passed
    assert report.check == "task jacobian" and report.configurations == 3
    assert report.entries == 3 * 3 * int(np.sum(robot.controlled))
    assert report.max_error < 1e-6 and report.worst is not None and report.worst.ratio <= 1


def test_wrong_column_fails_naming_row_column_configuration_and_values(robot):
    task = HandPosition(robot, sign=-1, flip="l_elbow")
    with pytest.raises(ConformanceError) as info:
        check_task_jacobian(task, robot, configurations=3, seed=7)
    err = info.value
    assert isinstance(err, AssertionError)
    worst = err.report.worst
    assert worst.column == robot.joint_index("l_elbow") and worst.joint == "l_elbow"
    assert worst.analytic == pytest.approx(-worst.numeric, rel=1e-4)
    text = str(err)
    assert text.startswith(f"{task!r}: Jacobian does not match finite differences of the task's error function; ")
    assert f"worst entry J[{worst.row} ({'xyz'[worst.row]}), {worst.column} (l_elbow)]" in text
    assert re.search(r"at configuration [123] of 3 \(seed 7\): q = \[", text)
    assert f"analytic {worst.analytic:.9g}, finite difference {worst.numeric:.9g}" in text


def test_the_task_s_own_error_function_is_used(robot):
    check_task_jacobian(HandPosition(robot, scale=2.0), robot, configurations=2)
    with pytest.raises(ConformanceError, match="Jacobian does not match"):
        check_task_jacobian(HandPosition(robot, scale=2.0, consistent=False), robot, configurations=2)


def test_wrong_shape_fails(robot):
    with pytest.raises(
        ConformanceError, match=rf"jacobian has shape \(3, {robot.dof - 1}\), expected \(3, {robot.dof}\)"
    ):
        check_task_jacobian(WrongShape(robot), robot, configurations=1)


def test_explicit_configurations(robot):
    report = check_task_jacobian(HandPosition(robot), robot, configurations=[robot.q_home, robot.q_home])
    assert report.configurations == 2


def test_velocity_level_task_is_checked_for_x_equals_J_qd(robot):
    report = check_task_jacobian(Momentum(robot), robot, configurations=2)
    assert report.check == "task velocity" and report.passed
    with pytest.raises(
        ConformanceError, match=r"value is not J·q̇ for this velocity-level task; worst entry x vs J·q̇\["
    ):
        check_task_jacobian(Momentum(robot, bias=0.1), robot, configurations=2)


# -- criteria ------------------------------------------------------------------------------
def test_criterion_gradient(robot):
    report = check_criterion_gradient(Rest(robot), robot, configurations=2)
    assert report.passed and report.check == "criterion gradient"
    with pytest.raises(ConformanceError) as info:
        check_criterion_gradient(Rest(robot, bug="gradient"), robot, configurations=2)
    assert info.value.report.worst.column == 10
    assert "gradient does not match finite differences of the cost; worst entry gradient[0 (H), 10 (" in str(info.value)
    with pytest.raises(ConformanceError, match="cost must be finite and >= 0, got -1"):
        check_criterion_gradient(Rest(robot, bug="negative"), robot, configurations=1)
    with pytest.raises(ConformanceError, match=rf"gradient has shape \({robot.dof - 1},\), expected \({robot.dof},\)"):
        check_criterion_gradient(Rest(robot, bug="shape"), robot, configurations=1)


# -- frames --------------------------------------------------------------------------------
def test_frame_check(robot):
    report = check_frame(BodyFrame(robot), robot, configurations=2)
    assert report.passed and report.entries == 2 * 6 * int(np.sum(robot.controlled))
    with pytest.raises(ConformanceError) as info:
        check_frame(BodyFrame(robot, bug="JR"), robot, configurations=2)
    assert info.value.report.worst.quantity == "JR"
    assert "frame Jacobians do not match finite differences of its pose; worst entry JR[" in str(info.value)
    with pytest.raises(ConformanceError, match="pose\\(\\).R is not a rotation matrix"):
        check_frame(BodyFrame(robot, bug="R"), robot, configurations=1)


def test_rotation_vector_inverts_the_exponential():
    rng = np.random.default_rng(3)
    for v in [*rng.normal(size=(20, 3)), np.zeros(3), np.array([0, 0, np.pi - 1e-9]), np.array([1e-8, 0, 0])]:
        v = v if np.linalg.norm(v) < np.pi else v / np.linalg.norm(v) * (np.pi - 0.1)
        np.testing.assert_allclose(rotation_vector(Rotation.from_rotvec(v).as_matrix()), v, atol=1e-7)
    half_turn = rotation_vector(Rotation.from_rotvec([0, np.pi, 0]).as_matrix())
    np.testing.assert_allclose(np.abs(half_turn), [0, np.pi, 0], atol=1e-7)


def test_dispatch(robot):
    assert check_conformance(HandPosition(robot), robot, configurations=1).check == "task jacobian"
    assert check_conformance(Rest(robot), configurations=1).check == "criterion gradient"
    assert check_conformance(BodyFrame(robot), configurations=1).check == "frame"
    with pytest.raises(TypeError):
        check_conformance(object(), robot)


# -- class contract ------------------------------------------------------------------------
def test_plugin_class_contract():
    assert check_plugin_class(HandPosition, registry.TASKS).passed
    assert check_plugin_class(BodyFrame, registry.FRAMES).passed

    class Undocumented(HandPosition):
        """Adds an undocumented parameter."""

        def __init__(self, robot, *, gain=1.0, **kwargs):
            super().__init__(robot, **kwargs)

    with pytest.raises(ConformanceError, match=r"not described in the docstring's Args: section: gain$"):
        check_plugin_class(Undocumented, registry.TASKS)

    class Positional(Rest):
        """Takes a positional parameter.

        Args:
            robot: the robot.
            level: a level.
        """

        def __init__(self, robot, level, /, **kwargs):
            super().__init__(robot, **kwargs)

    with pytest.raises(ConformanceError, match="parameter 'level' is positional-only"):
        check_plugin_class(Positional, registry.CRITERIA)

    with pytest.raises(
        ConformanceError, match=r"test_testing.HandPosition is not a subclass of actionframes.descriptors.frame.Frame"
    ):
        check_plugin_class(HandPosition, registry.FRAMES)
