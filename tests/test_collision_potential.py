"""The collision potential as a criterion's form (actionframes.collision.potential): a
third-party criterion on it is computed inside the compiled tick, and the compiled
tick's records, read from its packed outputs, behave as the plain records."""

from __future__ import annotations

import copy
import dataclasses
import os

import numpy as np
import pybullet_data
import pytest

import actionframes
from actionframes import registry
from actionframes.collision.distance import BodyPairs
from actionframes.collision.potential import CollisionPotential, CollisionValue
from actionframes.control.controller import Controller, StepResult
from actionframes.control.solver import Solver, SolveResult
from actionframes.descriptors.criterion import Criterion
from actionframes.errors import ConfigurationError, ParameterError
from actionframes.model.geometry import Collision, Sphere
from actionframes.model.robot import Robot
from actionframes.testing import ConformanceError, ReferenceSolver, check_criterion_gradient

PAIRS = [("r_hand", "l_thigh"), ("r_forearm", "upper_body"), ("r_hand", "ball")]


class Avoid(Criterion):
    """A third-party criterion on the form, as the module docstring writes it."""

    def __init__(self, robot, pairs, d_B=0.15):
        super().__init__(robot)
        self.form = CollisionPotential(BodyPairs(robot, pairs), np.ones(len(pairs)), d_B=d_B)

    def evaluate(self, kin):
        return self.form.evaluate(kin)

    def collision_potential(self):
        return self.form


def _robot():
    robot = actionframes.load_robot("humanoid")
    robot.add_object("ball", [Collision(Sphere(0.04))], position=(0.35, -0.25, 0.75))
    return robot


def _controller(robot, compiled: bool) -> Controller:
    c = Controller(robot, solver=(Solver if compiled else ReferenceSolver)(robot))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    c.add_task("com", load("com")(robot, components="xy", reference="support"), target=(0.0, 0.0))
    hand = load("position")(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=(0.35, -0.25, 0.75), trajectory="attractor")  # into the ball
    c.add_criterion(registry.load_criterion("joint_limits")(robot))
    c.add_criterion(Avoid(robot, PAIRS), alpha=2.0, name="avoid")
    return c


def test_a_third_party_collision_potential_is_computed_in_the_compiled_tick_as_task_by_task():
    fast, slow = _controller(_robot(), True), _controller(_robot(), False)
    assert fast.compiled and not slow.compiled
    near = False
    for _ in range(80):
        a, b = fast.step(0.01), slow.step(0.01)
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        va, vb = a.criteria["avoid"], b.criteria["avoid"]
        assert isinstance(va, CollisionValue) and va.pairs == vb.pairs
        assert va.cost == pytest.approx(vb.cost, rel=1e-12, abs=1e-15)
        for field in ("gradient", "distances", "points_a", "points_b", "normals"):
            np.testing.assert_allclose(getattr(va, field), getattr(vb, field), rtol=0, atol=1e-12, err_msg=field)
        near |= va.cost > 0.0
    assert near  # the hand came within d_B of the ball: the comparison covered a potential that pushes


def test_the_form_checks_its_fields():
    robot = _robot()
    pairs = BodyPairs(robot, PAIRS)
    with pytest.raises(ParameterError, match="pairs must be a BodyPairs"):
        CollisionPotential(PAIRS, np.ones(3))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="weights must be 3 numbers >= 0"):
        CollisionPotential(pairs, np.ones(2))
    with pytest.raises(ParameterError, match="weights must be 3 numbers >= 0"):
        CollisionPotential(pairs, [1.0, -1.0, 1.0])
    with pytest.raises(ParameterError, match="weights must be numbers"):
        CollisionPotential(pairs, ["a", "b", "c"])
    with pytest.raises(ParameterError, match="d_B and s must be > 0"):
        CollisionPotential(pairs, np.ones(3), d_B=0.0)
    with pytest.raises(ParameterError, match="s must be one number"):
        CollisionPotential(pairs, np.ones(3), s=(1.0, 2.0))
    with pytest.raises(ParameterError, match="cutoff must be >= d_B"):
        CollisionPotential(pairs, np.ones(3), d_B=0.1, cutoff=0.05)


class Wrong(Avoid):
    def collision_potential(self):
        return "pairs"


class Elsewhere(Avoid):
    def collision_potential(self):
        return CollisionPotential(BodyPairs(_robot(), PAIRS), np.ones(3))


@pytest.mark.parametrize(
    "cls, match",
    [
        (Wrong, "collision_potential returned str, expected a CollisionPotential"),
        (Elsewhere, "collision_potential's pairs were made for another robot than the criterion's \\('humanoid'\\)"),
    ],
)
def test_a_bad_collision_potential_names_the_criterion(cls, match):
    robot = _robot()
    c = _controller(robot, True)
    c.add_criterion(cls(robot, PAIRS), name="mine")
    with pytest.raises(ConfigurationError, match=f"criterion 'mine' \\({cls.__name__}\\): {match}"):
        c.step(0.01)


class Disagrees(Avoid):
    """Its evaluate is twice its form (consistent in itself): the compiled tick would differ."""

    def evaluate(self, kin):
        v = self.form.evaluate(kin)
        return dataclasses.replace(v, cost=2.0 * v.cost, gradient=2.0 * v.gradient)


def test_the_conformance_check_compares_the_form_with_evaluate():
    robot = _robot()
    q = robot.q_home
    assert Avoid(robot, PAIRS, d_B=0.3).evaluate(robot.kinematics(q)).cost > 0.0  # the forearm near the body
    check_criterion_gradient(Avoid(robot, PAIRS, d_B=0.3), configurations=[q])
    with pytest.raises(ConformanceError, match="collision_potential disagrees with evaluate: cost"):
        check_criterion_gradient(Disagrees(robot, PAIRS, d_B=0.3), configurations=[q])


def test_a_criterion_with_minimum_distances_is_evaluated_in_python():
    robot = _robot()
    c = _controller(robot, True)
    c.add_criterion(registry.load_criterion("collision")(robot, pairs=[["r_hand", "ball"]], d_min=0.02), name="hard")
    r = c.step(0.01)
    assert c.compiled and r.criteria["hard"].normals.shape == (1, 3)
    assert "hard" in r.costs and r.criteria["hard"].distances.shape == (1,)


def test_the_compiled_ticks_records_behave_as_the_plain_records():
    c = _controller(_robot(), True)
    r = c.step(0.01)
    q1 = r.q.copy()
    assert isinstance(r, StepResult) and isinstance(r.solver, SolveResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.q = q1  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.solver.damping = 0.0  # type: ignore[misc]
    for a in (
        r.q,
        r.qd,
        r.errors["hand"],
        r.values["hand"],
        r.solver.dq,
        r.solver.achieved,
        r.criteria["avoid"].distances,
    ):
        with pytest.raises(ValueError):
            a[0] = 1.0  # read-only
    c.step(0.01)
    np.testing.assert_array_equal(r.q, q1)  # the next tick does not change this one's record
    plain = dataclasses.replace(r, t=5.0)
    assert type(plain) is StepResult and plain.t == 5.0 and plain.solver is r.solver
    np.testing.assert_array_equal(plain.q, r.q)
    assert type(dataclasses.replace(r.solver, capped=True)) is SolveResult
    other = copy.copy(r)
    assert type(other) is StepResult and type(copy.copy(r.solver)) is SolveResult
    np.testing.assert_array_equal(other.q, r.q)
    assert other.goal_errors.keys() == r.goal_errors.keys() and other.costs == dict(r.costs)
    assert "StepResult(t=0.01" in repr(r) and "SolveResult(dq=" in repr(r.solver)


def test_the_potential_on_a_public_robots_mesh_hulls_equals_the_tick_task_by_task():
    """The Panda (pybullet_data: OBJ meshes, collided as their convex hulls) reaching beside
    its base, with the collision criterion on its arm against its base: the compiled tick,
    which computes the potential in its call, against the tick task by task."""
    urdf = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")
    arm = ["panda_link5", "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"]
    runs = []
    for compiled in (True, False):
        robot = Robot.from_urdf(urdf, floating_base=False)
        c = Controller(
            robot,
            solver=(Solver if compiled else ReferenceSolver)(robot),
            q0=(0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8, 0.02, 0.02),
        )
        c.add_task(
            "hand",
            registry.load_task("position")(robot, effector="panda_hand"),
            target=(0.12, 0.10, 0.08),
            trajectory="attractor",
        )
        c.add_criterion(
            registry.load_criterion("collision")(robot, groups=[arm, ["panda_link0", "panda_link1"]], d_B=0.08),
            alpha=3.0,
            name="collision",
        )
        assert c.compiled is compiled
        runs.append([c.step(0.01) for _ in range(150)])
    active = 0
    for a, b in zip(*runs):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
        va, vb = a.criteria["collision"], b.criteria["collision"]
        assert va.cost == pytest.approx(vb.cost, rel=1e-12, abs=1e-15)
        for field in ("gradient", "distances", "points_a", "points_b", "normals"):
            np.testing.assert_allclose(getattr(va, field), getattr(vb, field), rtol=0, atol=1e-12, err_msg=field)
        active += va.cost > 0.0
    assert active > 10  # the hand came within d_B of the base: the potential pushed, on mesh hulls
