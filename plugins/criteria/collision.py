"""Collision avoidance, paper eq. (7)–(15)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from actionframes.parameters import number
from actionframes.plugin_api import (
    BodyPairs,
    CollisionPotential,
    CollisionValue,
    Criterion,
    MinDistanceRows,
    ParameterError,
    UnknownNameError,
    pairs_between,
)

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.plugin_api import Kinematics, Robot


def _body(robot: Robot, value: Any, param: str, owner: str) -> str:
    """The name of a body given by name (or index); unknown names list close matches."""
    try:
        return robot.body(value).name
    except UnknownNameError:
        raise UnknownNameError("body", value, robot.body_names, where=f"parameter {param!r} of {owner}") from None
    except TypeError:
        raise ParameterError(f"{owner}: parameter {param!r} holds {value!r}, not a body name") from None


def _pair_entries(robot: Robot, pairs: Any, owner: str) -> list[tuple[str, str, float]]:
    if pairs is None:
        return []
    if isinstance(pairs, (str, Mapping)) or not isinstance(pairs, Sequence):
        raise ParameterError(
            f"{owner}: parameter 'pairs' must be a list of [body_a, body_b] or "
            f"[body_a, body_b, weight] entries, got {pairs!r}"
        )
    out = []
    for entry in pairs:
        if isinstance(entry, str) or not isinstance(entry, Sequence) or len(entry) not in (2, 3):
            raise ParameterError(
                f"{owner}: each entry of parameter 'pairs' is [body_a, body_b] or "
                f"[body_a, body_b, weight], got {entry!r}"
            )
        a, b = (_body(robot, x, "pairs", owner) for x in entry[:2])
        w = number(entry[2], f"the weight of pair {list(entry[:2])!r}", owner, low=0.0) if len(entry) == 3 else 1.0
        out.append((a, b, w))
    return out


def _per_pair(
    robot: Robot, value: Any, param: str, merged: Mapping[frozenset, Any], owner: str
) -> list[tuple[tuple[str, str], Any]]:
    """The ((body_a, body_b), x) entries of a per-pair parameter: a list of [body_a, body_b, x]
    or a mapping (body_a, body_b) → x, each pair one of ``merged``'s (order-insensitive)."""
    if value is None:
        return []
    if isinstance(value, str) or not isinstance(value, (Sequence, Mapping)):
        raise ParameterError(f"{owner}: parameter {param!r} takes [body_a, body_b, x] entries, got {value!r}")
    items = (
        value.items()
        if isinstance(value, Mapping)
        else [
            ((e[0], e[1]), e[2]) if isinstance(e, Sequence) and not isinstance(e, str) and len(e) == 3 else (None, e)
            for e in value
        ]
    )
    out = []
    for key, x in items:
        if key is None or isinstance(key, str) or not isinstance(key, Sequence) or len(key) != 2:
            raise ParameterError(f"{owner}: parameter {param!r} takes [body_a, body_b, x] entries, got {x!r}")
        a, b = (_body(robot, y, param, owner) for y in key)
        if frozenset((a, b)) not in merged:
            raise ParameterError(
                f"{owner}: parameter {param!r} names pair ({a!r}, {b!r}), which is not one of the criterion's pairs"
            )
        out.append(((a, b), x))
    return out


def _min_distances(
    robot: Robot, d_min: Any, pairs: Sequence[tuple[str, str, float]], owner: str
) -> NDArray[np.float64]:
    """(k,) the hard minimum distance of each pair [m], NaN where it has none."""
    out = np.full(len(pairs), np.nan)
    if d_min is None:
        return out
    if isinstance(d_min, str):  # float("0.02") would pass: a distance is a number, not text
        raise ParameterError(
            f"{owner}: parameter 'd_min' must be a number [m] or [body_a, body_b, d] entries, got {d_min!r}"
        )
    if not isinstance(d_min, (Sequence, Mapping)):
        out[:] = number(d_min, "parameter 'd_min'", owner, low=0.0, unit="m")
        return out
    index = {frozenset((a, b)): i for i, (a, b, _) in enumerate(pairs)}
    for (a, b), x in _per_pair(robot, d_min, "d_min", index, owner):
        if isinstance(x, str):
            raise ParameterError(f"{owner}: parameter 'd_min' of pair ({a!r}, {b!r}) must be a number [m], got {x!r}")
        out[index[frozenset((a, b))]] = number(x, f"parameter 'd_min' of pair ({a!r}, {b!r})", owner, low=0.0, unit="m")
    return out


class CollisionAvoidance(Criterion):
    r"""Collision avoidance: closest-point and centre-point costs over pairs of bodies.

    Paper eq. (7)–(15), after Toussaint, Gienger and Goerick. For a pair with signed
    closest distance d_p [m] (negative in penetration, the minimum over the bodies'
    collision shapes: primitives, and meshes as their convex hulls) and centre distance
    d_c = |C_b − C_a| [m] (C: the mean of a body's shape centres, a point fixed to the
    body)::

        g_p = s d_B (d_B − 2 d_p)          d_p < 0        (linear)
              s (d_p − d_B)²               0 ≤ d_p ≤ d_B  (parabolic)
              0                            d_p > d_B      (zero)
        g_c = e^(−d_c)                     d_p < 0
              (1 − d_p/d_B) e^(−d_c)       0 ≤ d_p ≤ d_B
              0                            d_p > d_B
        H = Σ_pairs w_i (g_p + κ g_c)

    g_p and its slope (−2 s d_B at contact) are continuous; g_c is continuous and adds
    an approximate avoidance direction (the centres apart) that stays defined in deep
    penetration. The gradient follows eq. (11)–(14) with the signed distance:
    ∂d_p/∂q = nᵀ(J_pb − J_pa), n the unit normal from a to b (equal to (p_b − p_a)/d_p
    whenever the points differ, and still defined when they coincide at contact), and
    ∂d_c/∂q = uᵀ(J_Cb − J_Ca), u = (C_b − C_a)/d_c. A body that is fixed in the world has
    zero point Jacobians; one held by the robot (an object attached to a hand) moves
    with the hand's joints; the dofs of free objects get gradient entries too (the solver
    leaves them out). The cost and gradient are the framework's
    :class:`~actionframes.collision.potential.CollisionPotential`, which the controller's
    compiled tick computes in its own call when the criterion has no ``d_min``.

    With ``center_weight = 1`` H is the paper's eq. (9) literally; the default 0.1 keeps
    the closest-point term dominant near contact (its slope there, 2 s d_B = 20 with the
    defaults, against about κ e^(−d_c)/d_B for the centre term).

    Args:
        robot: the robot (and its objects: environment objects are bodies of the tree).
        pairs: explicit body pairs, ``[[body_a, body_b], ...]`` or with a per-pair weight
            ``[body_a, body_b, w]`` (w ≥ 0, default 1). Explicit pairs are kept even when
            the bodies are adjacent.
        groups: lists of body names; every pair of bodies from two different groups is
            added (e.g. ``[["r_forearm", "r_hand"], ["upper_body", "l_thigh"]]``), without
            adjacent ones when ``exclude_adjacent``.
        d_B: distance boundary d_B [m] (> 0) below which a pair costs.
        s: inclination s [1/m²] (> 0) of the closest-point cost.
        center_weight: κ ≥ 0, the factor on the centre-point cost g_c (dimensionless).
        pair_weights: per-pair weights for pairs however they were made: a list of
            ``[body_a, body_b, w]`` (or a mapping (body_a, body_b) → w), order-insensitive.
        exclude_adjacent: leave out group pairs of bodies joined with no collision body
            between them (parent and child, or linked only through dummy links).
        weight: factor (> 0) on H and its gradient.
        d_min: a hard minimum distance [m] (≥ 0), kept besides the potential: one number for
            every pair, or per pair like ``pair_weights`` (``[[body_a, body_b, d], ...]`` or a
            mapping; pairs not named have none). The controller keeps d + J_d Δq ≥ d_min
            for these pairs as equalities while they bind, solved with the top priority level
            (above it when there is one level only; see
            :meth:`min_distance_rows` and :mod:`actionframes.control.min_distance`). None
            (default): no hard minimum.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        pairs: Sequence[Sequence[Any]] | None = None,
        groups: Sequence[Sequence[str]] | None = None,
        d_B: float = 0.1,
        s: float = 100.0,
        center_weight: float = 0.1,
        pair_weights: Any = None,
        exclude_adjacent: bool = True,
        weight: float = 1.0,
        d_min: Any = None,
    ):
        super().__init__(robot, weight=weight)
        owner = type(self).__name__
        self.d_B = number(d_B, "parameter 'd_B'", owner, low=0.0, open_low=True, unit="m")
        self.s = number(s, "parameter 's'", owner, low=0.0, open_low=True, unit="1/m²")
        kappa = number(center_weight, "parameter 'center_weight'", owner, low=0.0)
        self.center_weight = kappa
        if not isinstance(exclude_adjacent, (bool, np.bool_)):
            raise ParameterError(
                f"{owner}: parameter 'exclude_adjacent' must be True or False, got {exclude_adjacent!r}"
            )
        entries = _pair_entries(robot, pairs, owner)
        if groups is not None:
            if (
                isinstance(groups, (str, Mapping))
                or not isinstance(groups, Sequence)
                or len(groups) < 2
                or any(isinstance(g, str) or not isinstance(g, Sequence) for g in groups)
            ):
                raise ParameterError(
                    f"{owner}: parameter 'groups' must be two or more lists of body names, got {groups!r}"
                )
            named = [[_body(robot, x, "groups", owner) for x in g] for g in groups]
            made = pairs_between(robot, named, exclude_adjacent=bool(exclude_adjacent))
            entries += [(a, b, 1.0) for a, b in made]
        if not entries:
            raise ParameterError(
                f"{owner}: give body pairs with parameter 'pairs' or 'groups' "
                f"(no pair{' left after excluding adjacent bodies' if groups else ''})"
            )
        merged: dict[frozenset, tuple[str, str, float]] = {}
        for a, b in ((e[0], e[1]) for e in entries):
            if a == b:
                raise ParameterError(f"{owner}: pair ({a!r}, {b!r}) names the same body twice")
        for a, b, w in entries:
            merged.setdefault(frozenset((a, b)), (a, b, w))
        for (a, b), w in _per_pair(robot, pair_weights, "pair_weights", merged, owner):
            k = frozenset((a, b))
            merged[k] = (merged[k][0], merged[k][1], number(w, f"the weight of pair ({a!r}, {b!r})", owner, low=0.0))
        final = list(merged.values())
        self.pairs = BodyPairs(robot, [(a, b) for a, b, _ in final], what=f"{owner} pairs")
        self.pair_weights = np.array([w for _, _, w in final]) * self.weight
        self.pair_weights.flags.writeable = False
        self.d_min = _min_distances(robot, d_min, final, owner)
        self.d_min.flags.writeable = False
        self._bounded = ~np.isnan(self.d_min)
        self._d_min_or_low = np.where(self._bounded, self.d_min, -np.inf)  # a pair without d_min is never near it
        self._near = self._d_min_or_low + self.d_B  # the distances [m] below which a pair gets a row
        self._near_max = float(self._near.max()) if len(self.d_min) else -np.inf
        cutoff = max(self.d_B, self._near_max)  # evaluate's distances serve the d_min rows too
        self._potential = CollisionPotential(self.pairs, self.pair_weights, self.d_B, self.s, kappa, cutoff)
        self._closest: tuple | None = None  # (kin, distances, points a, points b, normals) of the last evaluate

    @property
    def pair_names(self) -> tuple[tuple[str, str], ...]:
        """The (body_a, body_b) names of the pairs, in order."""
        return self.pairs.names

    def evaluate(self, kin: Kinematics) -> CollisionValue:
        """H and ∂H/∂q (dof,) at ``kin`` (weights applied), with the pair distances."""
        v = self._potential.evaluate(kin)
        self._closest = (kin, v.distances, v.points_a, v.points_b, v.normals)  # min_distance_rows reads them
        return v

    def collision_potential(self) -> CollisionPotential:
        """The criterion's form: the compiled tick computes it in its call (see
        :meth:`~actionframes.descriptors.criterion.Criterion.collision_potential`)."""
        return self._potential

    @property
    def has_min_distances(self) -> bool:
        """True when a pair has a ``d_min``."""
        return bool(self._bounded.any())

    def min_distance_rows(self, kin: Kinematics) -> MinDistanceRows:
        """The linearised hard minimum distances at ``kin``: rows J_d (r, dof) and bounds
        b (r,) [m] of the constraints J_d Δq ≥ b = d_min − d, one per pair with a d_min
        whose distance d is at most d_min + d_B (a step moves far less than d_B; farther
        pairs are culled). J_d = nᵀ(J_pb − J_pa) at the closest points, n the unit normal
        from a to b (eq. 11). No rows when the criterion has no d_min.
        """
        dof = kin.q.shape[0]
        if self._near_max == -np.inf:
            return MinDistanceRows.none(dof)
        P = self.pairs
        c = self._closest
        if c is not None and c[0] is kin:  # the controller evaluated the criterion at kin first
            dist, xa, xb, nrm = c[1:]
        else:
            found = P.compute(kin, cutoff=self._near_max)
            dist, xa, xb, nrm = found.distances, found.points_a, found.points_b, found.normals
        idx = np.flatnonzero(dist <= self._near)
        k = idx.size
        if k == 0:
            return MinDistanceRows.none(dof)
        bodies = np.concatenate([P.pairs[idx, 0], P.pairs[idx, 1]])
        Jp = kin.points_jacobians(bodies, np.concatenate([xa[idx], xb[idx]]))  # (2k, 3, dof)
        Jd = (nrm[idx, :, None] * (Jp[k:] - Jp[:k])).sum(axis=1)  # nᵀ(J_pb − J_pa) per pair
        return MinDistanceRows(Jd, self.d_min[idx] - dist[idx])

    def distances(self, kin: Kinematics) -> NDArray[np.float64]:
        """The signed closest distance of every pair at ``kin`` [m], (k,)."""
        return self.pairs.compute(kin).distances

    def __repr__(self) -> str:
        return (
            f"CollisionAvoidance({len(self.pairs)} pairs, d_B={self.d_B:g}, s={self.s:g}, "
            f"center_weight={self.center_weight:g}{f', weight={self.weight:g}' if self.weight != 1.0 else ''})"
        )


__all__ = ["CollisionAvoidance", "CollisionValue"]
