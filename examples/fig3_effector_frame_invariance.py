"""Paper Fig. 3: one relation between a planar arm's effector and an object, described in
the object's frame and in the effector's frame.

The shipped ``planar_arm`` (three joints about z, links of 0.4, 0.3 and 0.2 m, the ``tip``
frame at the end, its x axis along the last link) and a round object in its plane.

* Object frame: the tip's position and orientation relative to the object, (x y α) =
  (A_obj (r_tip - r_obj), angle of the tip about z in the object frame). Three task rows
  for three joints: the task Jacobian has rank 3, its null space is empty. Every pose of
  the arm needs its own values.
* Effector frame: the orientation between object and effector does not matter (the object
  is round), so the task is the object's position in the tip's frame, (x y) =
  A_tip (r_obj - r_tip), with the target (0.12, 0): the object 12 cm straight ahead of the
  fingertip. Rank 2 for three joints: a one-dimensional null space, and it is the relative
  pose between effector and object - the tip can point at the object from any side.

The effector-frame target is run from several initial poses with the whole-body controller
(no null-space criterion, so each run stops at the pose nearest its start). All of them end
with the same task values, in different poses, whose object-frame values (x y α) differ.

Run: ``python examples/fig3_effector_frame_invariance.py [--pictures DIR]`` (prints the
measured figures; with ``--pictures`` it also writes ``fig3_effector_frame_invariance.png``,
and with matplotlib installed ``fig3_effector_frame_invariance_plot.png``, into DIR).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import actionframes
from actionframes import Collision, Controller, Sphere
from actionframes.plugins.tasks.euler import EulerTask
from actionframes.plugins.tasks.position import PositionTask

OBJECT = (0.45, 0.30, 0.0)  # the object's centre [m], in the arm's plane
AHEAD = (0.12, 0.0)  # the effector-frame target: the object 12 cm ahead of the tip [m]
#: initial joint vectors [rad]: the runs end with the tip pointing at the object from different sides
STARTS = {
    "home": (0.4, 0.8, 0.8),
    "swung left": (2.0, -0.8, -0.3),
    "folded": (0.1, 2.0, -1.6),
    "hooked": (-1.0, -0.1, 2.1),
}
DURATION = 3.0  # [s] per run
DT = 0.01  # [s]


@dataclass(frozen=True)
class Run:
    """One run of the effector-frame target from an initial pose.

    Attributes:
        name: the initial pose's name; q0, q: initial and final joint vectors (3,) [rad].
        t: (k,) [s]; effector: (k, 2) the effector-frame values (x y) [m];
        object: (k, 3) the object-frame values (x [m], y [m], α [rad]).
    """

    name: str
    q0: np.ndarray
    q: np.ndarray
    t: np.ndarray
    effector: np.ndarray
    object: np.ndarray


@dataclass(frozen=True)
class Result:
    """The measured figures of Fig. 3.

    Attributes:
        runs: one per initial pose.
        effector_null_dim, object_null_dim: n − rank(J) of each description at the final
            poses (the same at every pose).
        effector_spread: largest difference of the final effector-frame values between
            two runs [m]; effector_error: largest distance of a final value from the target [m].
        object_position_spread [m], object_angle_spread [rad]: largest differences of the
            final object-frame values between two runs.
        pose_spread: largest difference of the final joint vectors [rad].
    """

    runs: tuple[Run, ...]
    effector_null_dim: int
    object_null_dim: int
    effector_spread: float
    effector_error: float
    object_position_spread: float
    object_angle_spread: float
    pose_spread: float


def make_robot():
    """The planar arm with the object fixed in the world."""
    robot = actionframes.load_robot("planar_arm")
    robot.add_object("object", [Collision(Sphere(0.03))], position=OBJECT)
    return robot


class Descriptions:
    """Both task descriptions on one robot: values and Jacobians."""

    def __init__(self, robot):
        self.effector = PositionTask(robot, effector="object", reference="tip", components="xy")
        self.object_position = PositionTask(robot, effector="tip", reference="object", components="xy")
        self.object_angle = EulerTask(robot, effector="tip", reference="object")  # planar: (0, 0, α)

    def object_values(self, kin) -> np.ndarray:
        """(x, y, α) of the tip in the object frame, (3,) [m, m, rad]."""
        return np.append(self.object_position.value(kin), self.object_angle.value(kin)[2])

    def object_jacobian(self, kin) -> np.ndarray:
        """(3, dof): the position rows and the angle's row (the z row of the relative angular velocity)."""
        return np.vstack([self.object_position.jacobian(kin), self.object_angle.jacobian(kin)[2:]])


def null_dim(J: np.ndarray, tol: float = 1e-9) -> int:
    """n − rank(J), the rank from the singular values above ``tol`` times the largest."""
    s = np.linalg.svd(J, compute_uv=False)
    return J.shape[1] - int(np.sum(s > tol * max(s.max(), 1.0)))


def run_from(robot, name: str, q0) -> Run:
    d = Descriptions(robot)
    c = Controller(robot, q0=q0)
    c.add_task("effector_frame", d.effector, target=AHEAD, trajectory="attractor")
    t, eff, obj = [], [], []
    for _ in range(int(round(DURATION / DT))):
        r = c.step(DT)
        t.append(r.t)
        eff.append(r.values["effector_frame"])
        obj.append(d.object_values(c.kinematics))
    return Run(name, np.array(q0, dtype=float), np.array(c.q), np.array(t), np.array(eff), np.array(obj))


def run() -> Result:
    """Run every initial pose; measure the values, the poses and the null-space dimensions."""
    robot = make_robot()
    runs = tuple(run_from(robot, name, q0) for name, q0 in STARTS.items())
    d = Descriptions(robot)
    eff_dims, obj_dims = set(), set()
    for r in runs:
        kin = robot.kinematics(r.q)
        eff_dims.add(null_dim(d.effector.jacobian(kin)))
        obj_dims.add(null_dim(d.object_jacobian(kin)))
    assert len(eff_dims) == 1 and len(obj_dims) == 1, (eff_dims, obj_dims)

    def spread(rows: np.ndarray) -> float:
        return float(max(np.linalg.norm(a - b) for a in rows for b in rows))

    eff = np.array([r.effector[-1] for r in runs])
    obj = np.array([r.object[-1] for r in runs])
    angles = obj[:, 2]
    angle_spread = float(max(abs(np.angle(np.exp(1j * (a - b)))) for a in angles for b in angles))
    return Result(
        runs=runs,
        effector_null_dim=eff_dims.pop(),
        object_null_dim=obj_dims.pop(),
        effector_spread=spread(eff),
        effector_error=float(np.linalg.norm(eff - np.array(AHEAD), axis=1).max()),
        object_position_spread=spread(obj[:, :2]),
        object_angle_spread=angle_spread,
        pose_spread=spread(np.array([r.q for r in runs])),
    )


def summary(result: Result) -> str:
    lines = ["Fig. 3: the object 12 cm ahead of the tip, (x y) in the tip frame, from four initial poses", ""]
    lines.append(
        f"  {'start':<11} {'final q [rad]':<24} {'effector frame (x y) [m]':<26} object frame (x y [m], α [rad])"
    )
    for r in result.runs:
        q = " ".join(f"{v:6.3f}" for v in r.q)
        e = " ".join(f"{v:8.5f}" for v in r.effector[-1])
        o = " ".join(f"{v:7.3f}" for v in r.object[-1])
        lines.append(f"  {r.name:<11} {q:<24} {e:<26} {o}")
    lines += [
        "",
        f"  null space: object frame (x y α) n − rank = {result.object_null_dim}, "
        f"effector frame (x y) n − rank = {result.effector_null_dim}",
        f"  effector-frame values equal across the poses to {result.effector_spread:.1e} m "
        f"(off the target by at most {result.effector_error:.1e} m)",
        f"  object-frame values differ by up to {result.object_position_spread:.3f} m and "
        f"{result.object_angle_spread:.2f} rad; the poses by up to {result.pose_spread:.2f} rad",
    ]
    return "\n".join(lines)


def pictures(result: Result, folder: Path, width: int = 240, height: int = 240) -> list[Path]:
    """A top view of each final pose (TinyRenderer) and, with matplotlib, the values over time."""
    from actionframes.physics import Simulation
    from actionframes.report import render

    robot = make_robot()
    folder.mkdir(parents=True, exist_ok=True)
    frames = []
    with Simulation(robot, floor=False) as sim:
        for r in result.runs:
            sim.reset(r.q)
            frames.append(
                render.snapshot(
                    sim, width=width, height=height, distance=1.25, yaw=0.0, pitch=-89.0, target=(0.3, 0.15, 0.0)
                )
            )
    out = [render.write_png(folder / "fig3_effector_frame_invariance.png", render.strip(frames))]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return out
    fig, (a, b) = plt.subplots(1, 2, figsize=(8.0, 2.8), dpi=80, constrained_layout=True)
    for r in result.runs:
        (line,) = a.plot(r.t, r.effector[:, 0], label=r.name)
        a.plot(r.t, r.effector[:, 1], color=line.get_color(), linestyle="--")
        b.plot(r.t, r.object[:, 0], color=line.get_color())
        b.plot(r.t, r.object[:, 1], color=line.get_color(), linestyle="--")
        b.plot(r.t, r.object[:, 2], color=line.get_color(), linestyle=":")
    a.set(title="effector frame: x (—), y (--) [m]", xlabel="t [s]")
    b.set(title="object frame: x (—), y (--) [m], α (··) [rad]", xlabel="t [s]")
    a.legend(fontsize=7)
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.title.set_fontsize(9)
    path = folder / "fig3_effector_frame_invariance_plot.png"
    fig.savefig(path)
    plt.close(fig)
    return out + [path]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pictures", metavar="DIR", type=Path, help="write the pictures into DIR")
    args = p.parse_args(argv)
    result = run()
    print(summary(result))
    if args.pictures:
        for path in pictures(result, args.pictures):
            print(f"picture: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
