"""The Franka Panda reaches beside its own base with mesh collision avoidance.

The Panda of ``pybullet_data`` (``franka_panda/panda.urdf``): every link's collision
geometry is an OBJ mesh, which the controller collides as its convex hull (GJK/EPA in the
compiled distance code). The hand reaches from the home pose to a point 12 cm in front of
and 10 cm beside the base's axis, 8 cm above the floor; the straight way brings the wrist,
hand and fingers into the base. The collision criterion (paper eq. (7)–(15)) on the pairs
(forearm, wrist, hand, fingers) × (base, first link) works in the null space of the
position task: the hand still reaches the point, the arm folds around the base instead of
through it. The same reach without the criterion runs into the base.

Run: ``python examples/panda_mesh_self_avoidance.py [--pictures DIR]`` (prints the measured
figures; with ``--pictures`` it also writes ``panda_mesh_self_avoidance.png`` into DIR:
the final pose without the criterion, left, and with it, right).
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data

from actionframes import Controller, Robot
from actionframes.control.trajectory import LinearAttractor
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.position import PositionTask

URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")
ARM = ["panda_link5", "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"]
BASE = ["panda_link0", "panda_link1"]
HOME = (0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8, 0.02, 0.02)  # [rad, m for the fingers]
TARGET = (0.12, 0.10, 0.08)  # the hand's goal beside the base [m]
D_B = 0.08  # the criterion's distance boundary [m]
DURATION = 4.0  # [s]
DT = 0.01  # [s]


@dataclass(frozen=True)
class Run:
    """One reach.

    Attributes:
        avoid: whether the collision criterion was on.
        t: (k,) [s]; distance: (k,) the smallest arm–base distance at each tick [m];
        q: the final joint vector; hand_error: final distance of the hand from TARGET [m];
        closest: the (arm link, base link) pair at the smallest distance of the run.
    """

    avoid: bool
    t: np.ndarray
    distance: np.ndarray
    q: np.ndarray
    hand_error: float
    closest: tuple[str, str]


def make_robot() -> Robot:
    return Robot.from_urdf(URDF, floating_base=False)


def reach(robot: Robot, avoid: bool) -> Run:
    c = Controller(robot, q0=HOME)
    hand = PositionTask(robot, effector="panda_hand")
    c.add_task("hand", hand, target=TARGET, trajectory=LinearAttractor(tau=0.5))
    c.add_criterion(JointLimits(robot), alpha=1.0)
    # measured in both runs; it acts only with alpha > 0
    c.add_criterion(
        CollisionAvoidance(robot, groups=[ARM, BASE], d_B=D_B), alpha=3.0 if avoid else 0.0, name="collision"
    )
    rec = c.run(DURATION, DT)
    values = [r.criteria["collision"] for r in rec.results]
    d = np.array([v.min_distance for v in values])
    k = int(np.argmin(d))
    return Run(
        avoid, np.asarray(rec.t), d, np.array(c.q), float(rec.results[-1].goal_error("hand")), values[k].closest_pair
    )


def run() -> tuple[Run, Run]:
    """The reach without and with the criterion."""
    robot = make_robot()
    return reach(robot, avoid=False), reach(robot, avoid=True)


def summary(runs: tuple[Run, Run]) -> str:
    lines = [f"Panda: the hand to {TARGET} m beside the base, arm links vs base links (mesh hulls)", ""]
    for r in runs:
        what = "with the criterion   " if r.avoid else "without the criterion"
        lines.append(
            f"  {what}: closest arm-base distance {r.distance.min() * 1e3:7.1f} mm "
            f"({r.closest[0]}-{r.closest[1]}), hand off the target by {r.hand_error * 1e3:.2f} mm"
        )
    return "\n".join(lines)


def pictures(runs: tuple[Run, Run], folder: Path, width: int = 320, height: int = 280) -> list[Path]:
    """The final pose of each run, side by side (PyBullet's TinyRenderer)."""
    from actionframes.physics import Simulation
    from actionframes.report import render

    folder.mkdir(parents=True, exist_ok=True)
    frames = []
    with Simulation(make_robot(), floor=True) as sim:
        for r in runs:
            sim.reset(r.q)
            frames.append(
                render.snapshot(
                    sim, width=width, height=height, distance=1.0, yaw=60.0, pitch=-25.0, target=(0.1, 0.0, 0.25)
                )
            )
    return [render.write_png(folder / "panda_mesh_self_avoidance.png", render.strip(frames))]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pictures", metavar="DIR", type=Path, help="write the picture into DIR")
    args = p.parse_args(argv)
    runs = run()
    print(summary(runs))
    if args.pictures:
        for path in pictures(runs, args.pictures):
            print(f"picture: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
