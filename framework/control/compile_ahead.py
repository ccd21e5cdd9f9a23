"""Compile the control tick in a second process while the first compiles the rest.

With an empty kernel cache a run compiles, one after the other, the kernels of the Python
path (loading the robot, each task's first value: about 16 % of the compile) and then the
control tick (``tick.TICK_KERNEL``, the rest); numba compiles in one thread. The tick's arguments
are six packed arrays whose types do not depend on the robot or the scenario
(:func:`tick_signature`), so a second process can compile it (into the shared kernel
folder) from the start: :func:`start`, called when the first kernel is being compiled.

Compiles of the tick are claimed across processes (:mod:`actionframes._jit.claims`): the
first process, when it needs the tick, waits for the second one's and loads it from the cache.

``ACTIONFRAMES_COMPILE_AHEAD=0`` turns the second process off (the claims stay).
"""

from __future__ import annotations

import atexit
import os
import subprocess
import sys
from typing import Any

#: The environment variable that turns the second process off ("0").
ENV_SWITCH = "ACTIONFRAMES_COMPILE_AHEAD"


def tick_signature() -> tuple:
    """The numba argument types of ``_tick`` and ``_tick_with_potentials`` as the controller
    calls them: the plan's header (read-only records), the packed ints and floats (read-only),
    then ``dyn``, ``given`` and ``work`` (writable float64), all one-dimensional."""
    import numba
    import numpy as np

    from actionframes.control._plan import HEADER

    def read_only(a: Any) -> Any:
        a.setflags(write=False)
        return a

    arrays = (
        read_only(np.zeros(0, dtype=HEADER)),
        read_only(np.zeros(0, dtype=np.int64)),
        read_only(np.zeros(0)),
        np.zeros(0),
        np.zeros(0),
        np.zeros(0),
    )
    return tuple(numba.typeof(a) for a in arrays)


def _tick_cached() -> bool:
    """Whether the kernel folder has an index for ``_tick`` (it is compiled for one signature)."""
    from actionframes.control import _tick as tick

    cache = getattr(tick.TICK_KERNEL, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return index is None or os.path.exists(index)


_STARTED: list[subprocess.Popen] = []


def start(and_python_path: bool = False) -> subprocess.Popen | None:
    """Start the second process compiling the tick (once per process), unless turned off
    (:data:`ENV_SWITCH`) or without a kernel folder of ours; ``and_python_path``: then
    :func:`compile_python_path` too (the install's compile step). Without it, none is started
    when the tick is in the cache; with it, one is (a folder that earlier runs of the same
    sources filled has the tick but not necessarily the Python path's kernels)."""
    from actionframes._jit.cache import kernel_folder

    if _STARTED or os.environ.get(ENV_SWITCH, "1") == "0" or kernel_folder() is None:
        return None
    if not and_python_path and _tick_cached():
        return None
    env = dict(os.environ, **{ENV_SWITCH: "0"})
    then = ["--and-python-path"] if and_python_path else []
    child = subprocess.Popen(
        [sys.executable, "-m", "actionframes.control.compile_ahead", *then],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _STARTED.append(child)
    atexit.register(_end, child)
    return child


def _end(child: subprocess.Popen) -> None:
    """At exit: a second process still compiling is stopped (this command is over and did not
    need its tick), a finished one is reaped."""
    if child.poll() is None:
        child.terminate()
    child.wait()


def compile_tick_with_potentials() -> None:
    """Compile ``_tick_with_potentials`` (the tick of controllers with collision potentials or
    distance tasks) for :func:`tick_signature` into the kernel cache, in this process: what the
    install's compile step does while the second process compiles ``_tick``."""
    from actionframes.control import _tick as tick

    tick.TICK_WITH_POTENTIALS_KERNEL.compile(tick_signature())


def compile_python_path() -> None:
    """Compile what the first calls from Python compile, for the argument types a user's
    calls have: each built-in task's value, Jacobian and error on the shipped humanoid, in
    the built-in frames and expressed in others; a plan of them; the solver's solve with
    weights and levels; a distance query. The tick never calls these versions (it computes
    the same inside its own call), so a first run of a script, a notebook or the tests would
    compile them (about 25 s of CPU); the install's compile step runs this in its second
    process once the tick is compiled, while the first still compiles."""
    import numpy as np

    from actionframes import load_robot, registry
    from actionframes.collision.distance import closest_points
    from actionframes.control._plan import DescriptorPlan, algebra_of
    from actionframes.control.solver import Solver
    from actionframes.descriptors.relative import RelativeKinematics
    from actionframes.model.geometry import Box, Collision, Sphere
    from actionframes.model.kinematics import Kinematics

    robot = load_robot("humanoid")
    robot.add_object("ball", [Collision(Sphere(0.04))], position=(0.4, -0.2, 1.0), free=True)
    task = registry.load_task
    tasks = [
        task("position")(robot, effector="r_hand_tip"),
        task("position")(robot, effector="l_hand", reference="head", expressed_in="support"),
        task("position")(robot, effector="ball", reference="gaze", components="yz"),
        task("euler")(robot, effector="l_hand", reference="r_hand"),
        task("euler")(robot, effector="head", reference="support"),
        task("euler")(robot, effector="l_hand", reference="r_hand", expressed_in="head"),
        task("euler")(robot, effector="l_hand", reference="r_hand", expressed_in="support"),
        task("polar")(robot, effector="head", axis="x", reference="upper_body"),
        task("polar")(robot, effector="head", axis="x", reference="support"),
        task("inclination")(robot, effector="upper_body"),
        task("inclination")(robot, effector="upper_body", reference="support"),
        task("pose")(robot, effector="l_sole"),
        task("pose")(robot, effector="r_hand_tip", reference="support"),
        task("com")(robot, reference="support", components="xy"),
        task("com")(robot, root="r_shoulder_pitch_link", reference="head"),
        task("joint")(robot, joints=["l_elbow", "head_pan"]),
        task("linear_momentum")(robot),
        task("angular_momentum")(robot, root="r_shoulder_pitch_link", components="y", expressed_in="support"),
        task("distance")(robot, effector="r_hand", reference="ball"),
    ]
    rng = np.random.default_rng(0)
    q = robot.q_home.copy()
    kin = Kinematics(robot, q, qd=rng.normal(0.0, 0.1, robot.dof))
    for t in tasks:
        x = t.value(kin)
        t.jacobian(kin)
        t.error(x, x)
    on_the_algebra = [t for t in tasks if algebra_of(t) is not None]  # (a controller's plan in Python: its bounds)
    plan = DescriptorPlan(on_the_algebra)
    plan.evaluate(kin)
    plan.evaluate_errors(kin, np.concatenate([t.value(kin) for t in on_the_algebra]))
    for reference in ("world", "support"):  # the transform flavour (the tick's relative algebra in Python)
        RelativeKinematics(robot, "l_hand_tip", reference).transform(kin)
    J = np.vstack([tasks[0].jacobian(kin), tasks[4].jacobian(kin)])
    for levels in (None, [3, 3]):
        Solver(robot).solve(
            J,
            np.full(6, 1e-3),
            q=q,
            dt=1e-3,
            gradient=np.zeros(robot.dof),
            task_weights=np.ones(6),
            activation=np.ones(6),
            levels=levels,
            nullspace=True,
        )
    closest_points(Sphere(0.1), (np.eye(3), np.zeros(3)), Box((0.1, 0.2, 0.3)), (np.eye(3), np.ones(3)))


def main(argv: list[str] | None = None) -> int:
    """Compile ``_tick`` for :func:`tick_signature` into the kernel cache (the second
    process); with ``--and-python-path``, then :func:`compile_python_path`."""
    from actionframes.control import _tick as tick

    tick.TICK_KERNEL.compile(tick_signature())
    if "--and-python-path" in (sys.argv[1:] if argv is None else argv):
        compile_python_path()
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["ENV_SWITCH", "compile_tick_with_potentials", "start", "tick_signature"]
