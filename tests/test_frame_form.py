"""Derived frames given by their form (actionframes.descriptors.frame_form): their blocks against
the Kinematics' own poses and Jacobians, the compiled tick computing them in its call,
and bad forms refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

import actionframes
from actionframes import parameters as par
from actionframes import registry
from actionframes.control.controller import Controller
from actionframes.control.solver import Solver
from actionframes.descriptors.frame import DerivedFrame, FrameForm
from actionframes.errors import ConfigurationError, ParameterError
from actionframes.testing import ConformanceError, ReferenceSolver, check_frame

POINTS = ((0.0, 0.0, 0.02), (0.01, 0.0, 0.0))
WEIGHTS = (0.3, 0.7)


class HandsFrame(DerivedFrame):
    """A third party's frame: between the hand tips (30 % left, 70 % right), with the
    world's axes or heading with the hands; only its form is written."""

    def __init__(self, robot, *, axes="world", left="l_hand_tip", right="r_hand_tip"):
        super().__init__(robot)
        self._bodies = [
            par.body_index(robot, left, "left", "HandsFrame"),
            par.body_index(robot, right, "right", "HandsFrame"),
        ]
        self.axes = axes

    def form(self):
        return FrameForm(bodies=self._bodies, points=POINTS, weights=WEIGHTS, axes=self.axes)


@pytest.mark.parametrize("axes", ["world", "heading"])
def test_a_form_gives_the_weighted_mean_of_its_points_and_the_mean_heading(robot, axes):
    frame = HandsFrame(robot, axes=axes)
    check_frame(frame)  # against finite differences
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = robot.q_home + rng.uniform(-0.3, 0.3, robot.dof)
        kin = robot.kinematics(q)
        pose, jac = frame.pose(kin), frame.jacobians(kin)
        bodies = ("l_hand_tip", "r_hand_tip")
        p = sum(w * kin.position(b, pt) for b, pt, w in zip(bodies, POINTS, WEIGHTS))
        JT = sum(w * kin.jacobian(b, pt)[:3] for b, pt, w in zip(bodies, POINTS, WEIGHTS))
        assert np.allclose(pose.p, p, atol=1e-14) and np.allclose(jac.JT, JT, atol=1e-14)
        if axes == "world":
            assert np.array_equal(pose.R, np.eye(3)) and not np.any(jac.JR)
            continue
        X = [kin.rotation(b)[:, 0] for b in bodies]
        yaws = [math.atan2(x[1], x[0]) for x in X]
        wrap = (yaws[0] - yaws[1] + math.pi) % (2 * math.pi) - math.pi
        yaw = yaws[1] + WEIGHTS[0] * wrap
        c, s = math.cos(yaw), math.sin(yaw)
        assert np.allclose(pose.R, [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-12)


def _controller(robot, compiled):
    c = Controller(robot, solver=(Solver if compiled else ReferenceSolver)(robot))
    load = registry.load_task
    c.add_task("l_foot", load("pose")(robot, effector="l_sole"))
    c.add_task("r_foot", load("pose")(robot, effector="r_sole"))
    c.add_task("com", load("com")(robot, components="xy", reference="support"))
    hands = HandsFrame(robot, axes="heading")
    head = load("position")(robot, effector="head", reference=hands)
    c.add_task("head", head, target=head.value(c.kinematics) + (0.05, 0.02, -0.03), trajectory="min_jerk")
    c.add_criterion(registry.load_criterion("joint_limits")(robot))
    return c


def test_tasks_in_form_frames_are_compiled_and_agree_with_the_tick_task_by_task(robot):
    compiled, by_task = _controller(robot, True), _controller(robot, False)
    assert compiled.compiled and not by_task.compiled
    for _ in range(40):
        a, b = compiled.step(0.01), by_task.step(0.01)
        assert np.allclose(a.q, b.q, rtol=0.0, atol=1e-12)
        for name in ("com", "head"):
            assert np.allclose(a.values[name], b.values[name], rtol=0.0, atol=1e-12)
    assert np.linalg.norm(b.errors["head"]) < 0.05  # the head moved in the hands' frame


def test_a_fixed_object_added_after_the_first_tick_makes_the_compiled_tick_again(robot):
    r = actionframes.load_robot("humanoid")
    c = _controller(r, True)
    c.step(0.01)
    r.add_object("table", position=(0.6, 0.0, 0.7))  # a body without dofs: the tree changes, q does not
    c.add_task(
        "table_in_hands", registry.load_task("position")(r, effector="table", reference=HandsFrame(r)), activation=0.0
    )
    c.step(0.01)
    assert c.compiled
    c2 = _controller(r, False)
    c2.set_q(c.q)
    c2.add_task(
        "table_in_hands", registry.load_task("position")(r, effector="table", reference=HandsFrame(r)), activation=0.0
    )
    assert np.allclose(c.step(0.01).values["table_in_hands"], c2.step(0.01).values["table_in_hands"], atol=1e-12)


@pytest.mark.parametrize(
    "fields, match",
    [
        (dict(bodies=[], points=np.zeros((0, 3)), weights=[]), "one or more body indices"),
        (dict(bodies=[1.5], points=[[0, 0, 0]], weights=[1.0]), "body indices"),
        (dict(bodies=[1, 2], points=[[0, 0, 0]], weights=[0.5, 0.5]), r"shape \(2, 3\)"),
        (dict(bodies=[1, 2], points=np.zeros((2, 3)), weights=[0.5, 0.6]), "summing to 1"),
        (dict(bodies=[1, 2], points=np.zeros((2, 3)), weights=[1.5, -0.5]), ">= 0"),
        (dict(bodies=[1], points=[[np.nan, 0, 0]], weights=[1.0]), "finite"),
        (dict(bodies=[1], points=[[0, 0, 0]], weights=[1.0], axes="yaw"), "one of world, heading"),
        (dict(bodies=[1], points=[[0, 0, 0]], weights=[1.0], axes="pair"), "first two bodies"),
    ],
)
def test_a_bad_form_is_refused(fields, match):
    with pytest.raises(ParameterError, match=match):
        FrameForm(**fields)


def test_a_form_beyond_the_robot_and_frames_without_a_form_are_named(robot):
    class Far(DerivedFrame):
        def form(self):
            return FrameForm(bodies=[len(self.robot.bodies)], points=[[0, 0, 0]], weights=[1.0])

    class Neither(DerivedFrame):
        pass

    class Junk(DerivedFrame):
        def form(self):
            return "support"

    kin = robot.kinematics(robot.q_home)
    with pytest.raises(
        ConfigurationError,
        match=f"Far: form names body {len(robot.bodies)}; robot 'humanoid' has {len(robot.bodies)} bodies",
    ):
        Far(robot).pose(kin)
    with pytest.raises(NotImplementedError, match="Neither: a DerivedFrame gives its form"):
        Neither(robot).pose(kin)
    with pytest.raises(ConfigurationError, match="Junk: form\\(\\) returned str"):
        Junk(robot).pose(kin)


def test_the_conformance_check_compares_a_form_with_the_frames_own_blocks(robot):
    """The compiled tick uses the form, the tick task by task ``compute_blocks``: a frame
    giving both must give the same."""

    class Both(HandsFrame):
        def __init__(self, robot, *, shift=0.0):
            super().__init__(robot)
            self.shift = shift

        def compute_blocks(self, kin):
            P, G = super().compute_blocks(kin)
            P = P.copy()
            P[3, 0] += self.shift  # a frame whose own blocks are elsewhere than its form
            return P, G

    assert check_frame(Both(robot), configurations=2).passed
    with pytest.raises(ConformanceError, match="form\\(\\) and compute_blocks disagree by up to 0.01"):
        check_frame(Both(robot, shift=0.01), configurations=2)


def test_the_support_and_com_forms_on_a_public_humanoid():
    """The Unitree G1 of example-robot-data (meshes, ``package://``, a floating base): the
    support frame between its ankles and its COM frame pass the conformance check, and the
    compiled tick with the COM over the support frame equals the tick task by task."""
    from real_robots import G1_URDF

    g1 = actionframes.load_robot(G1_URDF)
    feet = {"left": "left_ankle_roll_link", "right": "right_ankle_roll_link"}
    for frame in (registry.load_frame("support")(g1, **feet), registry.load_frame("com")(g1)):
        assert check_frame(frame, configurations=2).passed
    runs = []
    for make in (Solver, ReferenceSolver):
        c = Controller(g1, solver=make(g1))
        for side, body in feet.items():
            c.add_task(side, registry.load_task("pose")(g1, effector=body))
        com = registry.load_task("com")(g1, components="xy", reference=registry.load_frame("support")(g1, **feet))
        c.add_task("com", com, target=com.value(c.kinematics) + (0.02, -0.01))
        c.add_criterion(registry.load_criterion("joint_limits")(g1))
        assert c.compiled is (make is Solver)
        runs.append([c.step(0.01) for _ in range(30)])
    for a, b in zip(*runs):
        assert np.allclose(a.q, b.q, rtol=0.0, atol=1e-12)
    assert np.linalg.norm(runs[0][-1].errors["com"]) < 0.01  # the COM moved toward its target
