"""Standing placement: put a floating-base robot on the floor z = 0, standing on flat soles.

At given joint values, the base is turned so that the soles of the bodies it stands on are
flat (x, y kept, the heading nearly; or its whole orientation kept, when a named home pose
gives it) and its height chosen so that the lowest point of the robot's collision geometry
(every body but environment objects; meshes by their convex hulls) lies on z = 0. The
translation is exact, so the lowest point ends up at 0 to rounding (~1e-15 m).

A sole is flat when its body is turned as at the description's zero configuration with a
level base (the convention of robot descriptions: legs straight, soles on the floor), so its
"up" in body coordinates is u_b = R_b(q_zero)ᵀ e_z and its tilt at q the angle between
R_b(q) u_b and e_z. The soles are those of the bodies whose lowest point lies within
``FEET_SEARCH`` of the robot's lowest point (with the base level); point feet (a ball or a
rounded tip) have no sole to level (:func:`is_point_foot`). The base is turned by the
smallest rotation taking the soles' mean up vector to e_z (a home pose that pitches both
soles alike leaves them flat); what is left — soles tilted unlike each other — is the
residual tilt :func:`sole_tilts` reports, or that :func:`level_soles` removes by turning
the joints the user allows (the ankles).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError
from actionframes.model.base_rotation import xyz_euler_near
from actionframes.model.contact_geometry import floor_candidates
from actionframes.model.kinematics import Kinematics
from actionframes.spatial import xyz_euler_to_matrix


class StandingRobot(Protocol):
    """What the placement reads of a robot (:class:`actionframes.model.robot.Robot` is one): a
    protocol, so that the robot, which places itself standing, and its placement need not
    import each other."""

    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def floating_base(self) -> bool: ...
    @property
    def bodies(self) -> Sequence[Any]: ...  # Body records: .index, .name, .parent, .collisions
    @property
    def joint_names(self) -> Sequence[str]: ...
    @property
    def q_min(self) -> NDArray[np.float64]: ...
    @property
    def q_max(self) -> NDArray[np.float64]: ...
    def body(self, body: str | int) -> Any: ...
    def joint_index(self, joint: str | int) -> int: ...
    def check_q(self, q: ArrayLike, name: str = "q") -> NDArray[np.float64]: ...
    def kinematics(self, q: ArrayLike) -> Kinematics: ...


#: Base dofs zeroed to level the base: base_rx, base_ry (q indices of a floating base).
_ROLL_PITCH = (3, 4)
_HEIGHT = 2
_ROTATION = slice(3, 6)
#: A body whose lowest point is this close [m] to the robot's lowest point supports it.
TOUCHING = 0.003
#: The soles levelled: bodies this close [m] to the lowest point (a tilted sole's other
#: foot may stand a few mm higher).
FEET_SEARCH = 0.02
#: Mean sole tilts below this [rad] are left alone.
FLAT = 1e-9
#: A sole: the collision points within SOLE_DEPTH [m] of a foot's lowest, turned flat, span
#: at least MIN_SOLE_AREA [m²] (a 5 × 10 cm sole: 50e-4; a 2 cm ball's cap: under 1e-4).
SOLE_DEPTH = 0.0005
MIN_SOLE_AREA = 5e-4


@dataclass(frozen=True)
class LowestPoint:
    """The lowest point of a robot's collision geometry.

    Attributes:
        z: its height [m]; point: its world position [m], (3,); body: the body it belongs to.
    """

    z: float
    point: NDArray[np.float64]
    body: str


def lowest_point(robot: StandingRobot, q: ArrayLike) -> LowestPoint | None:
    """The lowest collision point of the robot's own bodies at q (None without collision shapes)."""
    kin = robot.kinematics(q)
    best: LowestPoint | None = None
    for body in robot.bodies:
        if body.is_object or not body.collisions:
            continue
        R, p = kin.rotation(body.index), kin.position(body.index)
        for collision in body.collisions:
            points = floor_candidates(collision, R, p)
            k = int(np.argmin(points[:, 2]))
            if best is None or points[k, 2] < best.z:
                best = LowestPoint(float(points[k, 2]), points[k].copy(), body.name)
    return best


@dataclass(frozen=True)
class SoleTilt:
    """How far a support body's sole is from flat.

    Attributes:
        body: the body's name.
        tilt: the angle [rad] between its sole's up vector and the vertical.
        up: the sole's up vector in the world, (3,).
    """

    body: str
    tilt: float
    up: NDArray[np.float64]


def support_bodies(robot: StandingRobot, q: ArrayLike, tolerance: float = TOUCHING) -> list[str]:
    """The robot's bodies whose lowest collision point lies within ``tolerance`` [m] of the
    robot's lowest point at q (the bodies it stands on, once placed), in body order."""
    kin = robot.kinematics(q)
    lows: list[tuple[str, float]] = []
    for body in robot.bodies:
        if body.is_object or not body.collisions:
            continue
        R, p = kin.rotation(body.index), kin.position(body.index)
        lows.append((body.name, min(float(floor_candidates(c, R, p)[:, 2].min()) for c in body.collisions)))
    if not lows:
        return []
    low = min(z for _, z in lows)
    return [name for name, z in lows if z <= low + tolerance]


def _area(xy: NDArray[np.float64]) -> float:
    """Area [m²] of the convex hull of 2-d points (monotone chain and the shoelace formula)."""
    pts = sorted(set(map(tuple, np.round(xy, 12).tolist())))
    if len(pts) < 3:
        return 0.0

    def half(seq: list) -> list:
        out: list = []
        for p in seq:
            while (
                len(out) >= 2
                and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]))
                <= 0.0
            ):
                out.pop()
            out.append(p)
        return out[:-1]

    hull = np.array(half(pts) + half(pts[::-1]))
    x, y = hull[:, 0], hull[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def is_point_foot(robot: StandingRobot, body: str) -> bool:
    """True for a body that touches the floor in a point, not on a sole: turned as at the zero
    configuration, its collision points within ``SOLE_DEPTH`` of its lowest one span less
    than ``MIN_SOLE_AREA`` (a ball, a sphere or a rounded tip; four small spheres under a foot
    span the sole)."""
    b = robot.body(body)
    if not b.collisions:
        return True
    R = robot.kinematics(np.zeros(robot.dof)).rotation(b.index)
    pts = np.concatenate([floor_candidates(c, R, np.zeros(3)) for c in b.collisions])
    low = pts[pts[:, 2] <= pts[:, 2].min() + SOLE_DEPTH]
    return _area(low[:, :2]) < MIN_SOLE_AREA


def _up_in_body(robot: StandingRobot) -> dict[int, NDArray[np.float64]]:
    """Every body's sole up vector u_b in its own coordinates: R_b(q_zero)ᵀ e_z."""
    q_zero = np.zeros(robot.dof)
    kin = robot.kinematics(q_zero)
    return {b.index: kin.rotation(b.index)[2].copy() for b in robot.bodies}


def _outermost(robot: StandingRobot, names: list[str]) -> list[str]:
    """``names`` without the bodies that carry another of them (a shank above its foot)."""
    index = {robot.body(n).index for n in names}
    carriers = set()
    for i in index:
        j = robot.bodies[i].parent
        while j >= 0:
            carriers.add(j)
            j = robot.bodies[j].parent
    return [n for n in names if robot.body(n).index not in carriers]


def sole_tilts(robot: StandingRobot, q: ArrayLike, feet: list[str] | None = None) -> tuple[SoleTilt, ...]:
    """The tilt of each sole at q: of ``feet``, or of the bodies whose lowest point lies within
    ``FEET_SEARCH`` of the robot's lowest, that carry no other such body (a shank above its
    foot) and that are not point feet (see the module doc)."""
    q = robot.check_q(q)
    if feet is None:
        near = support_bodies(robot, q, FEET_SEARCH)
        names = [f for f in _outermost(robot, near) if not is_point_foot(robot, f)]
    else:
        names = list(feet)
    up = _up_in_body(robot)
    kin = robot.kinematics(q)
    out = []
    for name in names:
        i = robot.body(name).index
        u = kin.rotation(i) @ up[i]
        out.append(SoleTilt(name, float(np.arctan2(np.hypot(u[0], u[1]), u[2])), u))  # exact near 0, unlike arccos
    return tuple(out)


def _turn_onto_soles(robot: StandingRobot, q: NDArray[np.float64], passes: int = 4) -> None:
    """Turn the base (in place, q's rotation dofs) by the smallest rotation that makes the
    soles' mean up vector vertical; again while the soles found change with the turn (a
    body near the floor before it that is not near it after)."""
    for _ in range(passes):
        tilts = sole_tilts(robot, q)
        if not tilts:
            return
        m = np.sum([t.up for t in tilts], axis=0)
        m /= np.linalg.norm(m)
        axis = np.cross(m, (0.0, 0.0, 1.0))
        s, c = float(np.linalg.norm(axis)), float(m[2])
        if s < FLAT:
            return
        k = axis / s
        K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        turn = np.eye(3) + s * K + (1.0 - c) * (K @ K)  # Rodrigues: m onto e_z
        q[_ROTATION] = xyz_euler_near(turn @ xyz_euler_to_matrix(q[_ROTATION]), q[_ROTATION])


def level_soles(
    robot: StandingRobot, q: ArrayLike, joints: list[str], feet: list[str] | None = None, iterations: int = 20
) -> NDArray[np.float64]:
    """q with the given joints (the ankles the user allows) turned so that the soles are flat.

    Gauss–Newton on the horizontal components of the soles' up vectors (2 rows per sole,
    finite-difference Jacobian, steps clipped to the joints' ranges); the base and the other
    joints stay. The robot is not re-placed: call :func:`standing_configuration` with
    ``level=False`` afterwards.

    Args:
        robot: the robot.
        q: joint values, (dof,).
        joints: names of the joints that may turn (e.g. both ankles' pitch and roll).
        feet: the soles (default: those :func:`sole_tilts` finds at q).

    Raises:
        ParameterError: an unknown joint, or none given.
    """
    out = robot.check_q(q)
    if isinstance(joints, str) or not joints:
        raise ParameterError(f"level_soles: joints must be a non-empty list of joint names, got {joints!r}")
    unknown = [j for j in joints if j not in robot.joint_names]
    if unknown:
        raise ParameterError(f"level_soles: unknown joint {unknown[0]!r} of robot {robot.name!r}")
    idx = [robot.joint_index(j) for j in joints]
    soles = [t.body for t in sole_tilts(robot, out)] if feet is None else list(feet)
    if not soles:
        return out

    def residual(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate([t.up[:2] for t in sole_tilts(robot, x, soles)])

    lo, hi = np.asarray(robot.q_min)[idx], np.asarray(robot.q_max)[idx]
    h = 1e-7
    for _ in range(iterations):
        r = residual(out)
        if np.max(np.abs(r)) < 1e-13:
            break
        J = np.empty((r.size, len(idx)))
        for k, i in enumerate(idx):
            x = out.copy()
            x[i] += h
            J[:, k] = (residual(x) - r) / h
        step = np.linalg.lstsq(J, -r, rcond=1e-9)[0]
        out[idx] = np.clip(out[idx] + step, lo, hi)
    return out


def standing_configuration(robot: StandingRobot, q: ArrayLike, *, level: bool | str = True) -> NDArray[np.float64]:
    """q with the floating base turned onto flat soles and lowered (or raised) onto the floor z = 0.

    Args:
        robot: a robot with a floating base (its first six dofs).
        q: joint values, (dof,); the base's x and y are kept.
        level: True: turn the base so that the soles it stands on are flat (from a level
            base: its roll and pitch zeroed, then turned by the soles' mean tilt; a level base
            when it stands on point feet only); "soles": turn it from its orientation in q by
            the soles' mean tilt when that orientation is level (an SRDF pose's heading kept;
            a tilted one is kept whole; unchanged on point feet);
            False: keep its orientation as in q.

    Returns:
        A new q, (dof,). A robot without collision geometry keeps its base height.

    Raises:
        ParameterError: the robot has no floating base, or level is not a bool.
    """
    if not robot.floating_base:
        raise ParameterError(f"robot {robot.name!r} has a fixed base: standing placement needs a floating base")
    if not isinstance(level, (bool, np.bool_)) and level != "soles":  # "no" would level the base
        raise ParameterError(f"standing placement: level must be True, False or 'soles', got {level!r}")
    out = robot.check_q(q)
    if isinstance(level, str):  # "soles": from a level orientation in q (a tilted one is meant)
        if xyz_euler_to_matrix(out[_ROTATION])[2, 2] >= 1.0 - 1e-12:
            _turn_onto_soles(robot, out)
    elif level:
        out[list(_ROLL_PITCH)] = 0.0
        _turn_onto_soles(robot, out)
    lowest = lowest_point(robot, out)
    if lowest is not None:
        out[_HEIGHT] -= lowest.z
    return out


__all__ = [
    "LowestPoint",
    "SoleTilt",
    "lowest_point",
    "standing_configuration",
    "level_soles",
    "support_bodies",
    "sole_tilts",
    "is_point_foot",
    "TOUCHING",
    "SOLE_DEPTH",
    "MIN_SOLE_AREA",
]
