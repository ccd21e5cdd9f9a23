"""A random long run of the whole-body controller under infeasible commands.

The humanoid keeps both feet planted and its COM over them (priority 0) while its right
hand is sent to random targets, often far out of reach, with random generators and
durations and fast re-goaling, and its gaze follows a ball that jumps to random places,
often behind the head (priority 1). The run reports what must never happen and what must
stay small:

- non-finite outputs (q or q̇) and joint-limit violations (must be 0);
- the drift of the feet [m or rad] and of the COM [m] from where they started;
- the largest commanded joint acceleration |Δq̇|/Δt [rad/s² or m/s²] (robot joints);
- the share of steps whose active set hit the iteration cap (``SolveResult.capped``);
- the farthest a commanded target got from the span of its start and goals [m].

Run (long form, 10⁵ ticks at 1 kHz, about 2 min per 10⁴ ticks on one core)::

    python examples/random_long_run.py --steps 100000 --dt 0.001
    python examples/random_long_run.py --flat --no-acceleration-limit   # one level, no bound
    python examples/random_long_run.py --acceleration-limit 500          # a tighter bound

tests/test_random_long_run.py runs a short form and asserts the figures.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import asdict, dataclass

import numpy as np

import actionframes
from actionframes import Collision, Controller, Sphere
from actionframes.control.motion_limits import default_acceleration_limit
from actionframes.control.solver import Solver
from actionframes.control.trajectory import LinearAttractor, MinimumJerk, Step
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask


@dataclass
class Report:
    steps: int
    dt: float
    non_finite: int  # ticks with a non-finite q or q̇
    limit_violations: int  # ticks with a joint outside its limits
    feet_drift: float  # [m or rad], the largest pose error of either foot from its start
    com_drift: float  # [m]
    max_qdd: float  # [rad/s² or m/s²], robot joints, from the second tick on
    cap_share: float  # share of ticks whose active set hit MAX_ITERATIONS
    target_excursion: float  # [m], the farthest the hand's commanded target left the span of its goals
    seconds_per_tick: float


def run(
    steps: int = 100_000,
    dt: float = 0.001,
    seed: int = 0,
    priorities: bool = True,
    acceleration_limit: float | None | str = "default",
) -> Report:
    """Run ``steps`` ticks of ``dt`` [s] with random, often infeasible commands; the solver
    bounds accelerations as a scenario's does (derived from the robot, 500 rad/s² for the
    humanoid) unless ``acceleration_limit`` is given (None: no bound)."""
    rng = np.random.default_rng(seed)
    robot = actionframes.load_robot("humanoid")
    robot.add_object("ball", [Collision(Sphere(0.04))], position=(0.6, 0.0, 1.2), free=True)
    if acceleration_limit == "default":  # what a scenario's controller gets
        acceleration_limit = default_acceleration_limit(robot)
    ctrl = Controller(robot, solver=Solver(robot, acceleration_limit=acceleration_limit))
    low = {"priority": 1} if priorities else {}
    feet = {n: PoseTask(robot, effector=b) for n, b in (("l_foot", "l_sole"), ("r_foot", "r_sole"))}
    for n, t in feet.items():
        ctrl.add_task(n, t)
    ctrl.add_task("com", ComTask(robot, components="xy", reference="support"))  # held where it starts
    ctrl.add_task(
        "gaze",
        PositionTask(robot, effector="ball", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory=LinearAttractor(tau=0.2),
        **low,
    )
    hand = PositionTask(robot, effector="r_hand_tip")
    ctrl.add_task("hand", hand, trajectory=MinimumJerk(), **low)
    ctrl.add_criterion(JointLimits(robot), alpha=1.0)
    start = {n: t.value(ctrl.kinematics) for n, t in feet.items()}
    com0 = ctrl.tasks["com"].value(ctrl.kinematics)
    joints = np.array([j.index for j in robot.joints if j.controlled and not j.virtual])
    span_lo = span_hi = ctrl.targets["hand"].copy()
    counts = dict(non_finite=0, limit_violations=0, capped=0)
    feet_drift = com_drift = max_qdd = excursion = 0.0
    next_event = 0
    qd_prev = None
    t0 = time.perf_counter()
    for tick in range(steps):
        if tick == next_event:
            next_event += int(rng.uniform(0.02, 0.5) / dt)
            if rng.random() < 0.7:  # a new hand goal, often out of reach, sometimes re-goaled fast
                goal = rng.uniform((-0.6, -1.2, -0.2), (1.6, 1.2, 2.2))
                u = rng.random()
                if u < 0.15:  # another generator
                    ctrl.set_target(
                        "hand", goal, trajectory=[Step(), LinearAttractor(rng.uniform(0.02, 0.5))][rng.integers(2)]
                    )
                elif u < 0.3:
                    ctrl.set_target("hand", goal, duration=rng.uniform(0.02, 1.5), trajectory=MinimumJerk())
                else:  # the running generator re-goaled, often while it moves fast
                    ctrl.set_target("hand", goal, duration=rng.uniform(0.02, 1.5))
                x = ctrl.targets["hand"]
                span_lo, span_hi = np.minimum(np.minimum(span_lo, x), goal), np.maximum(np.maximum(span_hi, x), goal)
            else:  # the ball jumps, often behind the head: an impossible gaze
                ctrl.set_object_pose("ball", rng.uniform((-1.0, -1.0, 0.2), (1.5, 1.0, 2.0)))
        r = ctrl.step(dt)
        q, qd = r.q, r.qd
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            counts["non_finite"] += 1
            continue
        if np.any(q < robot.q_min - 1e-9) or np.any(q > robot.q_max + 1e-9):
            counts["limit_violations"] += 1
        counts["capped"] += bool(r.solver.capped)
        for n, x0 in start.items():
            feet_drift = max(feet_drift, float(np.abs(feet[n].error(x0, r.values[n])).max()))
        com_drift = max(com_drift, float(np.abs(r.values["com"] - com0).max()))
        if qd_prev is not None:
            max_qdd = max(max_qdd, float(np.abs(qd[joints] - qd_prev[joints]).max() / dt))
        qd_prev = qd
        x = r.targets["hand"]
        excursion = max(excursion, float(np.max(np.maximum(span_lo - x, 0.0) + np.maximum(x - span_hi, 0.0))))
    seconds = (time.perf_counter() - t0) / steps
    return Report(
        steps,
        dt,
        counts["non_finite"],
        counts["limit_violations"],
        feet_drift,
        com_drift,
        max_qdd,
        counts["capped"] / steps,
        excursion,
        seconds,
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--dt", type=float, default=0.001)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--flat", action="store_true", help="every task at priority 0 (no hierarchy)")
    p.add_argument("--no-acceleration-limit", action="store_true", help="the solver without an acceleration bound")
    p.add_argument(
        "--acceleration-limit",
        type=float,
        default=None,
        help="this bound [rad/s²] instead of the controller's default (2000 rad/s² for the humanoid)",
    )
    a = p.parse_args()
    rep = run(
        a.steps,
        a.dt,
        a.seed,
        priorities=not a.flat,
        acceleration_limit=None if a.no_acceleration_limit else a.acceleration_limit or "default",
    )
    for k, v in asdict(rep).items():
        print(f"{k:18s} {v:.6g}" if isinstance(v, float) and not math.isnan(v) else f"{k:18s} {v}")


if __name__ == "__main__":
    main()
