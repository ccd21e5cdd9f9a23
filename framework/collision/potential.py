"""The collision potential of paper eq. (7)–(15) over body pairs, as a criterion's form.

A criterion that is this potential says so with
:meth:`~actionframes.descriptors.criterion.Criterion.collision_potential`: the controller's compiled
tick (:mod:`actionframes.control._tick`) then computes its cost and gradient in its own call,
from the forward pass it makes there, instead of calling the criterion's ``evaluate``
with a Kinematics made in Python. :meth:`CollisionPotential.evaluate` computes the same
with the same kernels, for the criterion's own ``evaluate``::

    class Avoid(Criterion):
        def __init__(self, robot, pairs):
            super().__init__(robot)
            self.form = CollisionPotential(BodyPairs(robot, pairs), np.ones(len(pairs)))

        def evaluate(self, kin):
            return self.form.evaluate(kin)

        def collision_potential(self):
            return self.form

For a pair with signed closest distance d_p [m] and centre distance d_c [m] (see
:class:`~actionframes.plugins.criteria.collision.CollisionAvoidance` for the centres)::

    g_p = s d_B (d_B − 2 d_p)      d_p < 0;   s (d_p − d_B)²    0 ≤ d_p ≤ d_B;   0 beyond
    g_c = e^(−d_c)                 d_p < 0;   (1 − d_p/d_B) e^(−d_c)  0 ≤ d_p ≤ d_B;   0 beyond
    H = Σ_pairs w_i (g_p + κ g_c)

with ∂d_p/∂q = nᵀ(J_pb − J_pa) (n the unit normal from a to b) and ∂d_c/∂q =
uᵀ(J_Cb − J_Ca), u = (C_b − C_a)/d_c (eq. 11–14).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes._jit.packing import float_part, indices, int_part, pack
from actionframes.collision.criterion_value import CriterionValue
from actionframes.collision.distance import BodyPairs, body_pairs_kernel
from actionframes.errors import ParameterError
from actionframes.model import _kernels as K

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics


@dataclass(frozen=True, slots=True)
class CollisionValue(CriterionValue):
    """Cost and gradient of a collision potential, with the distances it saw.

    Attributes:
        cost: H(q) (weights applied).
        gradient: ∂H/∂q, (dof,).
        distances: (k,) signed closest distance of each body pair [m]; a pair whose
            bounding spheres are more than the potential's cutoff apart is not computed and
            holds the spheres' distance instead (a lower bound, above d_B: it costs nothing
            either way).
        points_a, points_b: (k, 3) the closest points [m], world.
        pairs: the (body_a, body_b) names, aligned with ``distances``.
        normals: (k, 3) the unit normals from a to b at the closest points (empty when not
            given).
    """

    distances: NDArray[np.float64]
    points_a: NDArray[np.float64]
    points_b: NDArray[np.float64]
    pairs: tuple[tuple[str, str], ...]
    normals: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def min_distance(self) -> float:
        """The smallest closest distance over all pairs [m]."""
        return float(self.distances.min())

    @property
    def closest_pair(self) -> tuple[str, str]:
        """The pair at :attr:`min_distance`."""
        return self.pairs[int(np.argmin(self.distances))]


#: the names of the arrays ``BodyPairs.kernel_arguments`` gives, in its order
KERNEL_ARGUMENTS = (
    "shape_node",
    "shape_R",
    "shape_p",
    "shape_type",
    "shape_dims",
    "hull_start",
    "hull_count",
    "hull_vertices",
    "hull_adj_start",
    "hull_adj",
    "shape_bound",
    "pair_start",
    "pair_sa",
    "pair_sb",
    "bound_node",
    "bound_sphere",
    "bound_slots",
)
#: the int parts of a potential's packed geometry (:attr:`CollisionPotential.geometry`), in their
#: order: the int arrays of the body pairs, then the body centres' nodes and slots and the pairs' bodies
GEOMETRY_INT_PARTS = (
    "shape_node",
    "shape_type",
    "hull_start",
    "hull_count",
    "hull_adj_start",
    "hull_adj",
    "pair_start",
    "pair_sa",
    "pair_sb",
    "bound_node",
    "bound_slots",
    "center_node",
    "center_slots",
    "pairs",
)
#: its float parts, in their order: the float arrays of the body pairs, then the centres and the weights
GEOMETRY_FLOAT_PARTS = (
    "shape_R",
    "shape_p",
    "shape_dims",
    "hull_vertices",
    "shape_bound",
    "bound_sphere",
    "center_local",
    "weights",
)
#: each part's index, by name (``GEOMETRY_INTS.pairs``): constants in the compiled code
GEOMETRY_INTS = indices("GeometryInts", GEOMETRY_INT_PARTS)
GEOMETRY_FLOATS = indices("GeometryFloats", GEOMETRY_FLOAT_PARTS)
_GI, _GF = GEOMETRY_INTS, GEOMETRY_FLOATS  # (short names for the kernel's lines)


@dataclass(frozen=True)
class CollisionPotential:
    """The collision potential over body pairs (module docstring), a criterion's form.

    Attributes:
        pairs: the body pairs' geometry (k pairs).
        weights: (k,) w_i ≥ 0 per pair (the criterion's weight included).
        d_B: distance boundary [m] (> 0) below which a pair costs.
        s: inclination [1/m²] (> 0) of the closest-point cost.
        center_weight: κ ≥ 0, the factor on the centre-point cost (dimensionless).
        cutoff: pairs whose bounding spheres are more than this [m] (≥ d_B; default d_B)
            apart are not computed: their distances are exact up to it.
        geometry: the packed arrays of the kernels (made from the rest).
    """

    pairs: BodyPairs
    weights: NDArray[np.float64]
    d_B: float = 0.1
    s: float = 100.0
    center_weight: float = 0.1
    cutoff: float | None = None
    geometry: tuple[NDArray[np.int64], NDArray[np.float64]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Checked fields, or a ParameterError naming the field."""
        if not isinstance(self.pairs, BodyPairs):
            raise ParameterError(f"CollisionPotential: pairs must be a BodyPairs, got {type(self.pairs).__name__}")
        k = len(self.pairs)
        w = _array(self.weights, "weights")
        if w.shape != (k,) or not np.all(w >= 0):
            raise ParameterError(
                f"CollisionPotential: weights must be {k} numbers >= 0 (one per pair), got shape {w.shape}"
            )
        d_B, s, kappa = (
            _scalar(v, name) for v, name in ((self.d_B, "d_B"), (self.s, "s"), (self.center_weight, "center_weight"))
        )
        if d_B <= 0 or s <= 0 or kappa < 0:
            raise ParameterError(
                f"CollisionPotential: d_B and s must be > 0 and center_weight >= 0, got "
                f"d_B={d_B!r}, s={s!r}, center_weight={kappa!r}"
            )
        cutoff = d_B if self.cutoff is None else _scalar(self.cutoff, "cutoff")
        if not cutoff >= d_B:
            raise ParameterError(f"CollisionPotential: cutoff must be >= d_B = {d_B:g} m, got {cutoff!r}")
        w.flags.writeable = False
        P = self.pairs
        parts = dict(zip(KERNEL_ARGUMENTS, P.kernel_arguments(), strict=True))
        parts.update(
            center_node=P.center_nodes,
            center_slots=P.center_slots,
            pairs=P.pairs,
            center_local=P.centers_local,
            weights=w,
        )
        geometry = pack([parts[k] for k in GEOMETRY_INT_PARTS], [parts[k] for k in GEOMETRY_FLOAT_PARTS])
        for name, v in (
            ("weights", w),
            ("d_B", d_B),
            ("s", s),
            ("center_weight", kappa),
            ("cutoff", cutoff),
            ("geometry", geometry),
        ):
            object.__setattr__(self, name, v)

    @property
    def parameters(self) -> NDArray[np.float64]:
        """(d_B, s, κ, cutoff), as the kernels take them."""
        return np.array([self.d_B, self.s, self.center_weight, self.cutoff])

    def evaluate(self, kin: Kinematics) -> CollisionValue:
        """H and ∂H/∂q (dof,) at ``kin``, with the pair distances, points and normals:
        what the compiled tick computes (to rounding: there, ∂H/∂q is summed in the call)."""
        k, n = len(self.pairs), kin.q.shape[0]  # dofs now: objects may have been added
        dist, xa, xb, nrm = np.empty(k), np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
        points, forces, bodies = np.empty((4 * k, 3)), np.empty((4 * k, 3)), np.empty(4 * k, dtype=np.int64)
        cost, m = potential_points_kernel(
            kin.node_rotations,
            kin.node_positions,
            *self.geometry,
            dist,
            xa,
            xb,
            nrm,
            self.d_B,
            self.s,
            self.center_weight,
            points,
            bodies,
            forces,
            self.cutoff,
        )
        if m:  # the points' Jacobians (m, 3, dof) in one call; the kernel's own output needs no checks
            robot = self.pairs.robot
            Jp = np.zeros((m, 3, n))
            tree = robot.tree
            K.points_jacobians(
                tree.parent,
                tree.joint_type,
                tree.node_dof,
                kin.joint_axes,
                kin.joint_anchors,
                tree.body_node[bodies[:m]],
                points[:m],
                Jp,
            )
            g = forces[:m].reshape(-1) @ Jp.reshape(3 * m, n)
        else:
            g = np.zeros(n)
        return CollisionValue(float(cost), g, dist, xa, xb, self.pairs.names, nrm)


def _array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"CollisionPotential: {name} must be numbers, got {value!r}") from None
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"CollisionPotential: {name} must be finite")
    return a


def _scalar(value: object, name: str) -> float:
    a = _array(value, name)  # type: ignore[arg-type]
    if a.shape != () or isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"CollisionPotential: {name} must be one number, got {value!r}")
    return float(a)


@njit(cache=True, nogil=True)
def potential_kernel(
    parent, jtype, dof, body_node, axes, anchors, node_R, node_p, ints, floats, params, dist, xa, xb, nrm, g
):
    """H of the potential packed in ``ints``, ``floats`` (:attr:`CollisionPotential.geometry`,
    ``params`` its :attr:`~CollisionPotential.parameters`) at the Kinematics arrays given
    (with the robot's tree: parents, joint types, dof indices, the bodies' nodes), with
    ∂H/∂q written to g (dof,) and the pairs' distances, closest points and normals to dist
    (k,), xa, xb, nrm (k, 3): :meth:`CollisionPotential.evaluate` in one call."""
    k = dist.shape[0]
    points = np.empty((4 * k, 3))
    forces = np.empty((4 * k, 3))
    bodies = np.empty(4 * k, dtype=np.int64)
    cost, m = potential_points_kernel(
        node_R,
        node_p,
        ints,
        floats,
        dist,
        xa,
        xb,
        nrm,
        params[0],
        params[1],
        params[2],
        points,
        bodies,
        forces,
        params[3],
    )
    n = g.shape[0]
    g[:] = 0.0
    if m:  # g = Σ_points J_pᵀ f, the points' Jacobians in one call
        Jp = np.zeros((m, 3, n))
        nodes = np.empty(m, dtype=np.int64)
        for i in range(m):
            nodes[i] = body_node[bodies[i]]
        K.points_jacobians(parent, jtype, dof, axes, anchors, nodes, points[:m], Jp)
        g[:] = forces[:m].reshape(-1) @ Jp.reshape((3 * m, n))
    return cost


@njit(cache=True, nogil=True)
def potential_points_kernel(
    node_R, node_p, ints, floats, dist, xa, xb, n, d_B, s, kappa, points, bodies, forces, cutoff
):
    """Distances of all body pairs, the cost Σ w_i (g_p + κ g_c) and, for the active pairs
    (d_p ≤ d_B), the points and 'forces' f with ∂H/∂q = Σ_points J_pᵀ f. The pairs'
    geometry comes packed (:mod:`actionframes._jit.packing`, in the layouts
    :data:`GEOMETRY_INT_PARTS` and :data:`GEOMETRY_FLOAT_PARTS`).

    Pairs whose bounding spheres are more than ``cutoff`` (≥ d_B) apart are culled: they
    cost nothing whatever their exact distance, which is then only bounded from below.

    Returns (cost, number of points written)."""
    shape_node, shape_type = int_part(ints, _GI.shape_node), int_part(ints, _GI.shape_type)
    hull_start, hull_count = int_part(ints, _GI.hull_start), int_part(ints, _GI.hull_count)
    hull_adj_start, hull_adj = int_part(ints, _GI.hull_adj_start), int_part(ints, _GI.hull_adj)
    pair_start, pair_sa = int_part(ints, _GI.pair_start), int_part(ints, _GI.pair_sa)
    pair_sb = int_part(ints, _GI.pair_sb)
    bound_node, bound_slots = int_part(ints, _GI.bound_node), int_part(ints, _GI.bound_slots)
    center_node, center_slots, pairs = (
        int_part(ints, _GI.center_node),
        int_part(ints, _GI.center_slots),
        int_part(ints, _GI.pairs),
    )
    shape_R, shape_p = float_part(ints, floats, _GF.shape_R), float_part(ints, floats, _GF.shape_p)
    shape_dims, hull_vertices = float_part(ints, floats, _GF.shape_dims), float_part(ints, floats, _GF.hull_vertices)
    shape_bound, bound_sphere = float_part(ints, floats, _GF.shape_bound), float_part(ints, floats, _GF.bound_sphere)
    center_local, w = float_part(ints, floats, _GF.center_local), float_part(ints, floats, _GF.weights)
    ns = shape_node.shape[0]
    center_local = center_local.reshape((-1, 3))
    center_slot = center_slots.reshape((-1, 2))
    body_ab = pairs.reshape((-1, 2))
    body_pairs_kernel(
        node_R,
        node_p,
        shape_node,
        shape_R.reshape((ns, 3, 3)),
        shape_p.reshape((ns, 3)),
        shape_type,
        shape_dims.reshape((ns, -1)),
        hull_start,
        hull_count,
        hull_vertices.reshape((-1, 3)),
        hull_adj_start,
        hull_adj,
        shape_bound.reshape((ns, -1)),
        pair_start,
        pair_sa,
        pair_sb,
        bound_node,
        bound_sphere.reshape((bound_node.shape[0], -1)),
        bound_slots.reshape((-1, 2)),
        cutoff,
        np.empty((ns, 3, 3)),
        np.empty((ns, 3)),
        dist,
        xa,
        xb,
        n,
        np.empty(dist.shape[0], dtype=np.int64),
    )
    cost = 0.0
    m = 0
    for i in range(dist.shape[0]):
        d = dist[i]
        if d > d_B:
            continue
        # body centres (fixed points of the bodies' collision geometry)
        sa = center_slot[i, 0]
        sb = center_slot[i, 1]
        na = center_node[sa]
        nb = center_node[sb]
        ca0 = (
            node_p[na, 0]
            + node_R[na, 0, 0] * center_local[sa, 0]
            + node_R[na, 0, 1] * center_local[sa, 1]
            + node_R[na, 0, 2] * center_local[sa, 2]
        )
        ca1 = (
            node_p[na, 1]
            + node_R[na, 1, 0] * center_local[sa, 0]
            + node_R[na, 1, 1] * center_local[sa, 1]
            + node_R[na, 1, 2] * center_local[sa, 2]
        )
        ca2 = (
            node_p[na, 2]
            + node_R[na, 2, 0] * center_local[sa, 0]
            + node_R[na, 2, 1] * center_local[sa, 1]
            + node_R[na, 2, 2] * center_local[sa, 2]
        )
        cb0 = (
            node_p[nb, 0]
            + node_R[nb, 0, 0] * center_local[sb, 0]
            + node_R[nb, 0, 1] * center_local[sb, 1]
            + node_R[nb, 0, 2] * center_local[sb, 2]
        )
        cb1 = (
            node_p[nb, 1]
            + node_R[nb, 1, 0] * center_local[sb, 0]
            + node_R[nb, 1, 1] * center_local[sb, 1]
            + node_R[nb, 1, 2] * center_local[sb, 2]
        )
        cb2 = (
            node_p[nb, 2]
            + node_R[nb, 2, 0] * center_local[sb, 0]
            + node_R[nb, 2, 1] * center_local[sb, 1]
            + node_R[nb, 2, 2] * center_local[sb, 2]
        )
        v0, v1, v2 = cb0 - ca0, cb1 - ca1, cb2 - ca2
        dc = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        ex = math.exp(-dc)
        if d < 0.0:  # linear zone (penetration)
            gp = s * d_B * (d_B - 2.0 * d)
            dgp = -2.0 * s * d_B
            gc = ex
            dgc_dp = 0.0
            dgc_dc = -ex
        else:  # parabolic zone
            gp = s * (d - d_B) * (d - d_B)
            dgp = 2.0 * s * (d - d_B)
            f = 1.0 - d / d_B
            gc = f * ex
            dgc_dp = -ex / d_B
            dgc_dc = -f * ex
        wi = w[i]
        cost += wi * (gp + kappa * gc)
        cd = wi * (dgp + kappa * dgc_dp)  # ∂H/∂d_p; ∂d_p/∂q = nᵀ(J_pb − J_pa), eq. (11)
        cc = wi * kappa * dgc_dc  # ∂H/∂d_c; ∂d_c/∂q = uᵀ(J_Cb − J_Ca), u = (C_b − C_a)/d_c
        for r in range(3):
            points[m, r] = xa[i, r]
            points[m + 1, r] = xb[i, r]
            forces[m, r] = -cd * n[i, r]
            forces[m + 1, r] = cd * n[i, r]
        bodies[m] = body_ab[i, 0]
        bodies[m + 1] = body_ab[i, 1]
        m += 2
        if cc != 0.0 and dc > 1e-12:
            k = cc / dc
            points[m, 0], points[m, 1], points[m, 2] = ca0, ca1, ca2
            points[m + 1, 0], points[m + 1, 1], points[m + 1, 2] = cb0, cb1, cb2
            forces[m, 0], forces[m, 1], forces[m, 2] = -k * v0, -k * v1, -k * v2
            forces[m + 1, 0], forces[m + 1, 1], forces[m + 1, 2] = k * v0, k * v1, k * v2
            bodies[m] = body_ab[i, 0]
            bodies[m + 1] = body_ab[i, 1]
            m += 2
    return cost, m


__all__ = [
    "CollisionPotential",
    "CollisionValue",
    "potential_kernel",
    "potential_points_kernel",
    "KERNEL_ARGUMENTS",
    "GEOMETRY_INT_PARTS",
    "GEOMETRY_FLOAT_PARTS",
    "GEOMETRY_INTS",
    "GEOMETRY_FLOATS",
]
