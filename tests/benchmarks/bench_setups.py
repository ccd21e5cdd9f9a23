"""Set-ups shared by the benchmark modules: the humanoid's control tick (with 20 or more
collision pairs), the humanoid among obstacles, and serial chains of n dofs."""

from __future__ import annotations

import numpy as np

import actionframes
from actionframes import Robot
from actionframes.collision import distance as D
from actionframes.control.controller import Controller
from actionframes.control.trajectory import LinearAttractor
from actionframes.model.geometry import Box, Collision, Sphere
from actionframes.model.urdf import parse_urdf_string
from actionframes.plugins.criteria.collision import CollisionAvoidance
from actionframes.plugins.criteria.joint_limits import JointLimits
from actionframes.plugins.tasks.com import ComTask
from actionframes.plugins.tasks.pose import PoseTask
from actionframes.plugins.tasks.position import PositionTask

DT = 0.01
#: the arms against the trunk, the legs and the head: 20 pairs once adjacent ones are left out
GROUPS = [
    ["r_upper_arm", "r_forearm", "r_hand"],
    ["upper_body", "l_thigh", "r_thigh", "head", "l_upper_arm", "l_forearm", "l_hand"],
]


def add_obstacles(robot: Robot, count: int, *, seed: int = 0, around: bool = False) -> list[str]:
    """Add ``count`` world-fixed boxes and spheres; returns their names.

    ``around=False`` scatters them through the robot's space (±0.5 m, 0–1.2 m high: some
    pairs are in contact); ``around=True`` puts them on a ring 0.45–0.8 m from the robot's
    axis, so that most pairs are farther apart than the criterion's boundary, as in a
    cluttered but not colliding scene.
    """
    rng = np.random.default_rng(seed)
    names = []
    for i in range(count):
        shape = Collision(Box(tuple(rng.uniform(0.05, 0.3, 3)))) if i % 2 else Collision(Sphere(rng.uniform(0.03, 0.1)))
        if around:
            angle, radius = 2 * np.pi * i / count, rng.uniform(0.45, 0.8)
            position = (radius * np.cos(angle), radius * np.sin(angle), rng.uniform(0.1, 1.2))
        else:
            position = rng.uniform((-0.5, -0.5, 0.0), (0.5, 0.5, 1.2))
        robot.add_object(f"obstacle{i}", [shape], position=position, rpy=rng.uniform(-1, 1, 3))
        names.append(f"obstacle{i}")
    return names


def humanoid_pairs(robot: Robot, pairs: int, obstacles: list[str]) -> list[tuple[str, str]]:
    """``pairs`` body pairs: the tick's 20 (``GROUPS``), then the other pairs of the
    robot's own bodies (91 in all), then limbs against the obstacles."""
    limbs = [b for b in D.collision_bodies(robot) if b not in obstacles]
    tick = D.pairs_between(robot, GROUPS)
    own = [p for p in D.pairs_between(robot, [[b] for b in limbs]) if p not in tick and p[::-1] not in tick]
    env = D.pairs_between(robot, [limbs, obstacles]) if obstacles else []
    chosen = (tick + own + env)[:pairs]
    if len(chosen) != pairs:
        raise ValueError(f"only {len(chosen)} pairs available, asked for {pairs}")
    return chosen


def humanoid_controller(pairs: int | None = None, d_min: float | None = None) -> Controller:
    """The full tick (docs/design.md §9 budget: ≤ 100 µs) on the humanoid: both feet held by 6d
    ``pose`` tasks, the COM's x, y over the support frame, gaze y, z on an object (a
    ``position`` task in the ``gaze`` frame), the right hand's x, y, z, joint-limit
    avoidance and collision avoidance over the 20 pairs of ``GROUPS`` — or over ``pairs``
    pairs (see :func:`humanoid_pairs`; obstacles around the robot are added when more
    than the robot's own 91 are asked for), with the collision criterion's hard minimum
    distance ``d_min`` [m] if given. Stepped 20 ticks so that everything is compiled."""
    robot = actionframes.load_robot("humanoid")
    robot.add_object("gaze_target", [Collision(Sphere(0.03))], position=(1.0, 0.2, 1.0))
    obstacles = add_obstacles(robot, 8, around=True) if pairs is not None and pairs > 91 else []
    c = Controller(robot)
    c.add_task("l_foot", PoseTask(robot, effector="l_sole"))
    c.add_task("r_foot", PoseTask(robot, effector="r_sole"))
    c.add_task("com", ComTask(robot, components="xy", reference="support"))
    c.add_task(
        "gaze",
        PositionTask(robot, effector="gaze_target", reference="gaze", components="yz"),
        target=(0.0, 0.0),
        trajectory=LinearAttractor(tau=0.3),
    )
    hand = PositionTask(robot, effector="r_hand_tip")
    c.add_task("hand", hand, target=hand.value(c.kinematics) + (0.1, 0.05, 0.15), trajectory=LinearAttractor(tau=0.3))
    c.add_criterion(JointLimits(robot), alpha=1.0)
    if pairs is None:
        col = CollisionAvoidance(robot, groups=GROUPS, d_min=d_min)
        assert len(col.pair_names) >= 20
    else:
        col = CollisionAvoidance(robot, pairs=[list(p) for p in humanoid_pairs(robot, pairs, obstacles)], d_min=d_min)
        assert len(col.pair_names) == pairs
    c.add_criterion(col, alpha=3.0, name="collision")
    for _ in range(20):  # compile and leave the first transient
        c.step(DT)
    return c


def collision_setup(pairs: int):
    """The collision criterion over ``pairs`` pairs of the humanoid among 12 scattered
    obstacles (robot–robot pairs first, then robot against obstacles), and a Kinematics."""
    robot = actionframes.load_robot("humanoid")
    obstacles = add_obstacles(robot, 12)
    limbs = [b for b in D.collision_bodies(robot) if b not in obstacles]
    own = D.pairs_between(robot, [[b] for b in limbs])
    env = D.pairs_between(robot, [limbs, obstacles])
    chosen = (own + env)[:pairs]
    assert len(chosen) == pairs
    c = CollisionAvoidance(robot, pairs=[list(p) for p in chosen], d_B=0.1)
    kin = robot.kinematics(robot.random_configuration(1))
    return c, kin


# -- serial chains ------------------------------------------------------------------------------
def chain_urdf(n: int) -> str:
    """A serial chain of n links, 0.1 m apart, axes cycling z, y, x."""
    axes = ("0 0 1", "0 1 0", "1 0 0")
    links = "".join(
        f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/></inertial></link>'
        for i in range(n + 1)
    )
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="{axes[i % 3]}"/><limit lower="-2" upper="2" velocity="10"/></joint>'
        for i in range(n)
    )
    return f'<robot name="chain{n}">{links}{joints}</robot>'


def chain_robot(n: int) -> Robot:
    return Robot.from_urdf(parse_urdf_string(chain_urdf(n), f"chain{n}"))


#: a bent, well-conditioned start of every chain [rad]
CHAIN_Q0 = 0.3


def chain_controller(robot: Robot) -> Controller:
    """The chain's tip following a position target (attractor, 0.12 m away and inside the
    workspace, so that the tick settles rather than chattering at the workspace's edge)
    with joint-limit avoidance, from every joint at ``CHAIN_Q0``; stepped 20 ticks so that
    everything is compiled."""
    c = Controller(robot, q0=np.full(robot.dof, CHAIN_Q0))
    tip = PositionTask(robot, effector=f"l{robot.dof}")
    c.add_task("tip", tip, target=tip.value(c.kinematics) + (0.05, -0.05, -0.1), trajectory=LinearAttractor(tau=0.3))
    c.add_criterion(JointLimits(robot), alpha=1.0)
    for _ in range(20):
        c.step(DT)
    return c
