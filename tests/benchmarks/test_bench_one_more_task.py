"""What one more task costs the humanoid's tick, by kind: the tick of
``bench_setups.humanoid_controller`` (its 20 collision pairs) with one task added, as a
ratio to the same tick without it (the table's ratio column).

The kinds: a built-in ``position`` (on the algebra) and ``joint`` task, a ``distance`` and
an ``angular_momentum`` task recorded only (activation 0; both computed in the compiled
call, by forms of their own), and a third party's task whose ``value`` and ``jacobian``
are numpy (of one row, recorded only and active, and of six rows, active; and the same six
rows with their Kinematics calls replaced by dictionary lookups, the floor for any
Kinematics). The timing is interleaved as in ``test_bench_peers.py``: every timed round of
one controller follows one untimed step of each other, so that all run with the caches as
cold as the others leave them, under the same load. The aims: a built-in ≤ 1.10×, the
third party's task ≤ 1.30× (its numpy included).

Run: python -m pytest tests/benchmarks/test_bench_one_more_task.py --benchmark-enable -p no:randomly -n 0
(``-n 0``: the benchmarks do not run under pytest-xdist's workers)
"""

from __future__ import annotations

import numpy as np
import pytest
from bench_setups import DT, humanoid_controller

from actionframes import registry
from actionframes.descriptors.task import Task


class NumpyHeight(Task):
    """A plugin author's first task: the z of a body's origin [m], in numpy (1 row)."""

    dim = 1

    def __init__(self, robot, body: str, **kwargs):
        self.body = body
        super().__init__(robot, **kwargs)

    def value(self, kin):
        return kin.position(self.body)[2:]

    def jacobian(self, kin):
        return kin.translational_jacobian(self.body)[2:]


class NumpyLeftArm(Task):
    """The left elbow's and hand's positions relative to the head [m], in numpy (6 rows): a
    task of the arm the humanoid set-up leaves free."""

    dim = 6

    def value(self, kin):
        head = kin.position("head")
        return np.concatenate([kin.position("l_forearm") - head, kin.position("l_hand") - head])

    def jacobian(self, kin):
        h = kin.translational_jacobian("head")
        return np.concatenate([kin.translational_jacobian("l_forearm") - h, kin.translational_jacobian("l_hand") - h])


class _LookedUp:
    """Stands in for the Kinematics of :class:`NumpyLeftArmLookedUp`: the three positions and
    Jacobians it is asked for, made once and handed out (a dictionary lookup each)."""

    def __init__(self, kin):
        bodies = ("head", "l_forearm", "l_hand")
        self.positions = {b: kin.position(b).copy() for b in bodies}
        self.jacobians = {b: kin.translational_jacobian(b) for b in bodies}

    def position(self, body):
        return self.positions[body]

    def translational_jacobian(self, body):
        return self.jacobians[body]


class NumpyLeftArmLookedUp(NumpyLeftArm):
    """:class:`NumpyLeftArm` whose six Kinematics calls are dictionary lookups of arrays made
    once (its rows are those of the first tick: a fixed target, the same solve): what the
    six-row task would cost with Kinematics calls that cost nothing, the floor for any
    Kinematics."""

    def __init__(self, robot, **kwargs):
        self._kin: _LookedUp | None = None
        super().__init__(robot, **kwargs)

    def value(self, kin):
        if self._kin is None:
            self._kin = _LookedUp(kin)
        return super().value(self._kin)

    def jacobian(self, kin):
        return super().jacobian(self._kin)


def _add(kind: str, c) -> None:
    robot, load = c.robot, registry.load_task
    if kind == "position":
        c.add_task("more", load("position")(robot, effector="l_hand_tip"), activation=0.0)
    elif kind == "joint":
        c.add_task("more", load("joint")(robot, joints=["l_elbow"]))  # holds it
    elif kind == "distance":
        c.add_task("more", load("distance")(robot, effector="r_hand", reference="gaze_target"), activation=0.0)
    elif kind == "angular_momentum":
        c.add_task("more", load("angular_momentum")(robot), activation=0.0)
    elif kind == "numpy_1_row_recorded":
        c.add_task("more", NumpyHeight(robot, "l_hand"), activation=0.0)
    elif kind == "numpy_1_row":
        c.add_task("more", NumpyHeight(robot, "l_hand"), gain=0.5)
    elif kind == "numpy_6_rows":
        c.add_task("more", NumpyLeftArm(robot), gain=0.5)
    elif kind == "numpy_6_rows_looked_up":
        c.add_task("more", NumpyLeftArmLookedUp(robot), gain=0.5)
    elif kind == "position_6_rows":  # the same six rows built in: what the solver's share of them costs
        for body in ("l_forearm", "l_hand"):
            c.add_task(
                f"more_{body}",
                load("position")(robot, effector=body, reference="head", expressed_in="world"),
                gain=0.5,
            )
    else:
        assert kind == "baseline"


KINDS = (
    "baseline",
    "position",
    "joint",
    "distance",
    "angular_momentum",
    "numpy_1_row_recorded",
    "numpy_1_row",
    "numpy_6_rows",
    "numpy_6_rows_looked_up",
    "position_6_rows",
)


@pytest.fixture(scope="module")
def controllers():
    out = {}
    for kind in KINDS:
        c = humanoid_controller()
        _add(kind, c)
        for _ in range(10):  # compile what the task needs
            c.step(DT)
        out[kind] = c
    return out


@pytest.mark.parametrize("kind", KINDS)
def test_bench_one_more_task(benchmark, controllers, kind):
    me = controllers[kind]
    others = [c for k, c in controllers.items() if k != kind]

    def interleave():
        for c in others:
            c.step(DT)

    benchmark.group = "humanoid tick, one more task"
    benchmark.extra_info["in_python"] = ",".join(me.evaluated_in_python()["tasks"]) or "-"
    if kind != "baseline":
        benchmark.extra_info["peer"] = "test_bench_one_more_task[baseline]"
    record = benchmark.pedantic(me.step, args=(DT,), setup=interleave, rounds=200, iterations=1, warmup_rounds=2)
    assert np.all(np.isfinite(record.q))
