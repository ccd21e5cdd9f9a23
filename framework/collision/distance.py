"""Signed distance and closest points between collision shapes (compiled with numba).

Shapes and codes (``dims`` are three numbers per shape, SI units [m]):

========  ====  ==============================================================
shape     code  dims
========  ====  ==============================================================
sphere    0     (radius, 0, 0)
capsule   1     (radius, half length of the axis segment, 0), axis = local z
box       2     (half extents x, y, z)
cylinder  3     (radius, half length, 0), axis = local z
hull      4     (0, 0, 0); the vertices (shape frame) are held apart, see below
========  ====  ==============================================================

A pose is a rotation R (shape → world, (3, 3)) and the world position of the shape's
centre p (3,). The result of a pair (a, b) is the signed distance d [m] (negative in
penetration: minus the depth of the smallest translation that separates them), a point on
the surface of each shape, and the unit normal n pointing from a to b, with
``point_b = point_a + d·n`` (so n = (p_b − p_a)/d in both cases, and moving b along n
increases d). The gradient of d with respect to the shapes' motion is
∂d = nᵀ(ṗ_b − ṗ_a): paper eq. (10)–(11) with the signed d.

Method (exact closed forms or finite exact algorithms where they exist):

- A sphere is a point and a capsule a segment, inflated by their radius; the distance of
  inflated shapes is the distance of their cores minus the radii, in penetration too.
- point/point, point/segment, segment/segment: closed forms; point/box and
  point/cylinder: clamping in the shape's frame (nearest face when inside).
- segment/box: the squared distance of the segment point s(t) to the box is a convex,
  piecewise quadratic function of t with at most six breakpoints; it is minimised
  exactly piece by piece. box/box: the minimum over the 24 edge/box distances.
- Penetrating polytopes (point, segment, box): the separating axis theorem on the
  Minkowski difference, a zonotope whose face normals are the pairwise cross products of
  the shapes' edge directions (at most 15 axes), gives the exact depth and normal; the
  witness points are the closest points of the pair after translating b clear along the
  normal, translated back (the touching features stay the closest ones).
- Every other pair (a convex hull against anything; a cylinder against a capsule, box or
  cylinder) runs on the cores' support functions: GJK (Gilbert–Johnson–Keerthi, the
  simplex's closest point by Voronoi regions) for the distance and closest points, and,
  when the cores intersect, EPA (van den Bergen's expanding polytope) for the depth and
  normal. On polytopes both are exact up to rounding (GJK stops at a relative duality
  gap of 1e-9 on d², EPA when its bounds meet to 1e-9 m); on a cylinder's curved side
  they converge to that tolerance, and an EPA polytope that loses convexity numerically
  returns its best upper bound on the depth.
- Hulls (meshes: :mod:`actionframes.model.meshes`) are their extreme vertices in one flat array
  for all shapes, with offsets and counts per shape; support points are found by hill
  climbing on the hull's edge graph (:func:`hull_graph`, from qhull), warm-started from
  the previous support point; without a graph every vertex is tried.

The batched entry points (:func:`closest_points_batch`, :class:`BodyPairs`) run one
compiled loop over all pairs: no Python per pair in the hot path. :class:`BodyPairs`
gives each shape and each body a bounding sphere: a body pair whose spheres are farther
apart than a cutoff is not computed (the collision criterion passes its d_B), and a shape
pair whose spheres cannot beat the best distance so far is skipped.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError
from actionframes.model.geometry import Box, Capsule, Collision, ConvexMesh, Cylinder, Mesh, Shape, Sphere
from actionframes.parameters import read_only, read_only_view

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.kinematics import Kinematics
    from actionframes.model.robot import Robot

SPHERE, CAPSULE, BOX, CYLINDER, HULL = 0, 1, 2, 3, 4
SHAPE_NAMES = {SPHERE: "sphere", CAPSULE: "capsule", BOX: "box", CYLINDER: "cylinder", HULL: "convex hull"}
# cores
_POINT, _SEGMENT, _BOX, _CYL, _HULL = 0, 1, 2, 3, 4
# distance by which b is moved clear of a to find penetration witness points [m]
_CLEAR = 1.0
# core distances below this are treated as contact (normal from the SAT / fallback) [m]
_TOUCH = 1e-12


# ----------------------------------------------------------------------------------------
# small vector helpers on 3-tuples (kept in registers by numba)
# ----------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, inline="always")
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, inline="always")
def _axpy(a, s, b):
    """a + s·b"""
    return (a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2])


@njit(cache=True, inline="always")
def _scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


@njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, inline="always")
def _norm(a):
    return np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


# rotations are row-major 9-tuples inside the kernels (no array reference counting)
@njit(cache=True, inline="always")
def _row9(R, k):
    """R[k] of a (n, 3, 3) array as a row-major 9-tuple."""
    return (R[k, 0, 0], R[k, 0, 1], R[k, 0, 2], R[k, 1, 0], R[k, 1, 1], R[k, 1, 2], R[k, 2, 0], R[k, 2, 1], R[k, 2, 2])


@njit(cache=True, inline="always")
def _row3(p, k):
    """p[k] of a (n, 3) array as a 3-tuple."""
    return (p[k, 0], p[k, 1], p[k, 2])


@njit(cache=True, inline="always")
def _col(R, j):
    return (R[j], R[3 + j], R[6 + j])


@njit(cache=True, inline="always")
def _Rv(R, v):
    return (
        R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
        R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
        R[6] * v[0] + R[7] * v[1] + R[8] * v[2],
    )


@njit(cache=True, inline="always")
def _RTv(R, v):
    return (
        R[0] * v[0] + R[3] * v[1] + R[6] * v[2],
        R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
        R[2] * v[0] + R[5] * v[1] + R[8] * v[2],
    )


@njit(cache=True, inline="always")
def _clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@njit(cache=True)
def _perpendicular(u):
    """A unit vector perpendicular to the unit vector u."""
    ax, ay, az = abs(u[0]), abs(u[1]), abs(u[2])
    if ax <= ay and ax <= az:
        v = _cross(u, (1.0, 0.0, 0.0))
    elif ay <= az:
        v = _cross(u, (0.0, 1.0, 0.0))
    else:
        v = _cross(u, (0.0, 0.0, 1.0))
    return _scale(v, 1.0 / _norm(v))


@njit(cache=True)
def _orient(n, ca, cb):
    """Flip the fallback normal n to point from centre a toward centre b."""
    if _dot(n, _sub(cb, ca)) < 0.0:
        return _scale(n, -1.0)
    return n


# ----------------------------------------------------------------------------------------
# cores: point, segment (centre c, unit axis u, half length h), box (c, R, half extents)
# every function returns (d, xa, xb, n) with xb = xa + d·n, n from a to b
# ----------------------------------------------------------------------------------------
@njit(cache=True)
def _point_point(a, b):
    v = _sub(b, a)
    d = _norm(v)
    if d > _TOUCH:
        return d, a, b, _scale(v, 1.0 / d)
    return 0.0, a, a, (0.0, 0.0, 1.0)


@njit(cache=True)
def _point_segment(a, cb, ub, hb):
    t = _clamp(_dot(_sub(a, cb), ub), -hb, hb)
    xb = _axpy(cb, t, ub)
    v = _sub(xb, a)
    d = _norm(v)
    if d > _TOUCH:
        return d, a, xb, _scale(v, 1.0 / d)
    return 0.0, a, a, _orient(_perpendicular(ub), a, cb)


@njit(cache=True)
def _segment_segment(ca, ua, ha, cb, ub, hb):
    r = _sub(ca, cb)
    b = _dot(ua, ub)
    c = _dot(ua, r)
    f = _dot(ub, r)
    den = 1.0 - b * b
    if den > 1e-12:
        s = _clamp((b * f - c) / den, -ha, ha)
    else:  # parallel: the middle of the overlap of b's projection on a (or the nearest end)
        lo = max(-ha, -c - hb)
        hi = min(ha, -c + hb)
        s = 0.5 * (lo + hi) if lo <= hi else _clamp(-c, -ha, ha)
    t = b * s + f
    if t < -hb or t > hb:
        t = _clamp(t, -hb, hb)
        s = _clamp(b * t - c, -ha, ha)
    xa = _axpy(ca, s, ua)
    xb = _axpy(cb, t, ub)
    v = _sub(xb, xa)
    d = _norm(v)
    if d > _TOUCH:
        return d, xa, xb, _scale(v, 1.0 / d)
    n = _cross(ua, ub)
    nn = _norm(n)
    n = _scale(n, 1.0 / nn) if nn > 1e-9 else _perpendicular(ua)
    return 0.0, xa, xa, _orient(n, ca, cb)


@njit(cache=True)
def _point_box(a, cb, Rb, hb):
    """Point a and box b; inside: the nearest face."""
    y = _RTv(Rb, _sub(a, cb))
    cx = _clamp(y[0], -hb[0], hb[0])
    cy = _clamp(y[1], -hb[1], hb[1])
    cz = _clamp(y[2], -hb[2], hb[2])
    v = (cx - y[0], cy - y[1], cz - y[2])
    d = _norm(v)
    if d > _TOUCH:
        xb = _add(cb, _Rv(Rb, (cx, cy, cz)))
        return d, a, xb, _Rv(Rb, _scale(v, 1.0 / d))
    # inside (or on the surface): leave through the nearest face
    best = 0
    depth = hb[0] - abs(y[0])
    for i in range(1, 3):
        di = hb[i] - abs(y[i])
        if di < depth:
            depth, best = di, i
    sgn = 1.0 if y[best] >= 0.0 else -1.0
    if best == 0:
        surf = (sgn * hb[0], y[1], y[2])
        e = (-sgn, 0.0, 0.0)
    elif best == 1:
        surf = (y[0], sgn * hb[1], y[2])
        e = (0.0, -sgn, 0.0)
    else:
        surf = (y[0], y[1], sgn * hb[2])
        e = (0.0, 0.0, -sgn)
    xb = _add(cb, _Rv(Rb, surf))
    return -depth, a, xb, _Rv(Rb, e)


@njit(cache=True, inline="always")
def _segbox_slope(c, u, h, t):
    """f'(t)/2 of f(t) = Σ_i max(0, |c_i + t u_i| − h_i)²."""
    g = 0.0
    for i in range(3):
        x = c[i] + t * u[i]
        if x > h[i]:
            g += (x - h[i]) * u[i]
        elif x < -h[i]:
            g += (x + h[i]) * u[i]
    return g


@njit(cache=True)
def _segbox_local(c, u, hs, h):
    """min over t in [-hs, hs] of f(t) = Σ_i max(0, |c_i + t u_i| − h_i)²: (f, t).

    f is convex, C¹ and piecewise quadratic, with breakpoints where c_i + t u_i = ±h_i.
    Its slope is monotone: the minimiser lies between the last breakpoint (ends included)
    with slope ≤ 0 and the first with slope > 0, where f is a single quadratic.
    """
    lo = -hs
    hi = hs
    if _segbox_slope(c, u, h, -hs) > 0.0:
        hi = -hs
    elif _segbox_slope(c, u, h, hs) <= 0.0:
        lo = hs
    else:
        for i in range(3):
            if u[i] != 0.0:
                for k in range(2):
                    t = ((2.0 * k - 1.0) * h[i] - c[i]) / u[i]
                    if lo < t < hi:
                        if _segbox_slope(c, u, h, t) <= 0.0:
                            lo = t
                        else:
                            hi = t
    if lo >= hi:
        t = lo if lo == hs else hi
    else:
        m = 0.5 * (lo + hi)
        sab = 0.0
        sbb = 0.0
        for i in range(3):
            x = c[i] + m * u[i]
            if x > h[i]:
                sab += (c[i] - h[i]) * u[i]
                sbb += u[i] * u[i]
            elif x < -h[i]:
                sab += (c[i] + h[i]) * u[i]
                sbb += u[i] * u[i]
        t = _clamp(-sab / sbb, lo, hi) if sbb > 0.0 else m
    f = 0.0
    for i in range(3):
        e = abs(c[i] + t * u[i]) - h[i]
        if e > 0.0:
            f += e * e
    return f, t


@njit(cache=True)
def _segment_box_separated(ca, ua, ha, cb, Rb, hb):
    """(d, xa, xb, n); d = 0 when they intersect (xa = xb a common point)."""
    c = _RTv(Rb, _sub(ca, cb))
    u = _RTv(Rb, ua)
    f, t = _segbox_local(c, u, ha, hb)
    xa = _axpy(ca, t, ua)
    y = _axpy(c, t, u)
    yc = (_clamp(y[0], -hb[0], hb[0]), _clamp(y[1], -hb[1], hb[1]), _clamp(y[2], -hb[2], hb[2]))
    xb = _add(cb, _Rv(Rb, yc))
    v = _sub(xb, xa)
    d = _norm(v)
    if d > _TOUCH:
        return d, xa, xb, _scale(v, 1.0 / d)
    return 0.0, xa, xa, (0.0, 0.0, 1.0)


@njit(cache=True)
def _box_box_separated(ca, Ra, ha, cb, Rb, hb):
    """Minimum over the edges of each box against the other box; d = 0 when they intersect."""
    best_d = np.inf
    bxa = ca
    bxb = cb
    bn = (0.0, 0.0, 1.0)
    for side in range(2):
        if side == 0:
            c1, R1, h1, c2, R2, h2 = ca, Ra, ha, cb, Rb, hb
        else:
            c1, R1, h1, c2, R2, h2 = cb, Rb, hb, ca, Ra, ha
        for i in range(3):
            ax = _col(R1, i)
            j = (i + 1) % 3
            k = (i + 2) % 3
            gj = _col(R1, j)
            gk = _col(R1, k)
            for sj in (-1.0, 1.0):
                for sk in (-1.0, 1.0):
                    e = _axpy(_axpy(c1, sj * h1[j], gj), sk * h1[k], gk)
                    d, x1, x2, n = _segment_box_separated(e, ax, h1[i], c2, R2, h2)
                    if d < best_d:
                        best_d = d
                        if side == 0:
                            bxa, bxb, bn = x1, x2, n
                        else:
                            bxa, bxb, bn = x2, x1, _scale(n, -1.0)
                    if best_d == 0.0:
                        return 0.0, bxa, bxb, bn
    return best_d, bxa, bxb, bn


@njit(cache=True, inline="always")
def _generator(i, Ra, ha, Rb, hb):
    """Edge direction i of the pair (0–2: a's axes, 3–5: b's) and its half length."""
    if i < 3:
        return _col(Ra, i), ha[i]
    return _col(Rb, i - 3), hb[i - 3]


@njit(cache=True)
def _sat(ca, Ra, ha, cb, Rb, hb):
    """Penetration of two boxes with possibly zero half extents (points, segments): the
    minimal overlap over the face normals of their Minkowski difference, a zonotope whose
    face normals are the cross products of pairs of edge directions.

    Returns (depth, n), n from a to b (move b by depth·n to separate them)."""
    dc = _sub(cb, ca)
    best = np.inf
    bn = (0.0, 0.0, 1.0)
    for i in range(6):
        gi, hi = _generator(i, Ra, ha, Rb, hb)
        if hi <= 0.0:
            continue
        for j in range(i + 1, 6):
            gj, hj = _generator(j, Ra, ha, Rb, hb)
            if hj <= 0.0:
                continue
            L = _cross(gi, gj)
            ln = _norm(L)
            if ln < 1e-9:
                continue
            L = _scale(L, 1.0 / ln)
            r = 0.0
            for k in range(6):
                gk, hk = _generator(k, Ra, ha, Rb, hb)
                if hk > 0.0:
                    r += hk * abs(_dot(gk, L))
            s = _dot(dc, L)
            o = r - abs(s)
            if o < best:
                best = o
                bn = L if s >= 0.0 else _scale(L, -1.0)
    return best, bn


@njit(cache=True)
def _point_cylinder(a, cb, Rb, rb, hb):
    """Point a and solid cylinder b (radius rb, half length hb along its z)."""
    y = _RTv(Rb, _sub(a, cb))
    rho = np.sqrt(y[0] * y[0] + y[1] * y[1])
    if rho > 1e-15:
        ex, ey = y[0] / rho, y[1] / rho
    else:
        ex, ey = 1.0, 0.0
    if rho > rb or abs(y[2]) > hb:
        rr = min(rho, rb)
        zz = _clamp(y[2], -hb, hb)
        yc = (rr * ex, rr * ey, zz)
        v = _sub(yc, y)
        d = _norm(v)
        if d > _TOUCH:
            return d, a, _add(cb, _Rv(Rb, yc)), _Rv(Rb, _scale(v, 1.0 / d))
    dr = rb - rho
    dz = hb - abs(y[2])
    if dr < dz:
        yc = (rb * ex, rb * ey, y[2])
        n = (-ex, -ey, 0.0)
        depth = dr
    else:
        sgn = 1.0 if y[2] >= 0.0 else -1.0
        yc = (y[0], y[1], sgn * hb)
        n = (0.0, 0.0, -sgn)
        depth = dz
    return -depth, a, _add(cb, _Rv(Rb, yc)), _Rv(Rb, n)


# ----------------------------------------------------------------------------------------
# convex cores on support functions: GJK for distance, EPA for penetration depth
# (hulls against anything, and the cylinder pairs the closed forms do not cover)
# ----------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _sgn(x):
    return 1.0 if x >= 0.0 else -1.0


@njit(cache=True, inline="always")
def _support(k, c, R, h, V, N0, N, vs, vc, d, start):
    """World point of core k (centre c, rotation R, half extents h; hull vertices
    V[vs:vs+vc] in the shape frame) farthest along direction d (any length).

    A hull's edge graph is N[N0[i]:N0[i+1]] (neighbours of vertex i, global indices);
    without edges (N0[vs] == N0[vs+vc]) every vertex is tried. The climb starts at vertex
    ``start`` (a global index in the hull; the last support point is a good guess).

    Returns (point, index of the hull vertex; ``start`` for the other cores)."""
    if k == _POINT:
        return c, start
    if k == _SEGMENT:
        u = _col(R, 2)
        return _axpy(c, _sgn(_dot(u, d)) * h[2], u), start
    if k == _BOX:
        y = _RTv(R, d)
        return _add(c, _Rv(R, (_sgn(y[0]) * h[0], _sgn(y[1]) * h[1], _sgn(y[2]) * h[2]))), start
    y = _RTv(R, d)
    if k == _CYL:
        rho = np.sqrt(y[0] * y[0] + y[1] * y[1])
        if rho > 1e-300:
            loc = (h[0] * y[0] / rho, h[0] * y[1] / rho, _sgn(y[2]) * h[2])
        else:
            loc = (h[0], 0.0, _sgn(y[2]) * h[2])
        return _add(c, _Rv(R, loc)), start
    bi = start
    best = V[bi, 0] * y[0] + V[bi, 1] * y[1] + V[bi, 2] * y[2]
    if N0[vs + vc] == N0[vs]:  # no edge graph: every vertex
        for i in range(vs, vs + vc):
            s = V[i, 0] * y[0] + V[i, 1] * y[1] + V[i, 2] * y[2]
            if s > best:
                best = s
                bi = i
    else:  # hill climbing on the hull's edges: a linear function's local maximum is global
        at = -1
        while at != bi:
            at = bi
            for e in range(N0[at], N0[at + 1]):
                j = N[e]
                s = V[j, 0] * y[0] + V[j, 1] * y[1] + V[j, 2] * y[2]
                if s > best:
                    best = s
                    bi = j
    return _add(c, _Rv(R, (V[bi, 0], V[bi, 1], V[bi, 2]))), bi


@njit(cache=True, inline="always")
def _get(S, i):
    return (S[i, 0], S[i, 1], S[i, 2])


@njit(cache=True, inline="always")
def _put(S, i, v):
    S[i, 0] = v[0]
    S[i, 1] = v[1]
    S[i, 2] = v[2]


@njit(cache=True)
def _keep(W, A, B, lam, n, mask):
    """Compact the simplex rows 0..n-1 to those in ``mask`` (bits), with their weights."""
    m = 0
    for i in range(n):
        if mask & (1 << i):
            if m != i:
                for r in range(3):
                    W[m, r] = W[i, r]
                    A[m, r] = A[i, r]
                    B[m, r] = B[i, r]
            lam[m] = lam[i]
            m += 1
    return m


@njit(cache=True)
def _triangle_origin(a, b, c):
    """Closest point of triangle abc to the origin (Ericson, Real-Time Collision Detection
    5.1.5): barycentric weights (la, lb, lc) and the mask of the vertices in use."""
    ab = _sub(b, a)
    ac = _sub(c, a)
    ap = _scale(a, -1.0)
    d1 = _dot(ab, ap)
    d2 = _dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return 1.0, 0.0, 0.0, 1
    bp = _scale(b, -1.0)
    d3 = _dot(ab, bp)
    d4 = _dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return 0.0, 1.0, 0.0, 2
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        return 1.0 - t, t, 0.0, 3
    cp = _scale(c, -1.0)
    d5 = _dot(ab, cp)
    d6 = _dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return 0.0, 0.0, 1.0, 4
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return 1.0 - t, 0.0, t, 5
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return 0.0, 1.0 - t, t, 6
    den = va + vb + vc
    if den == 0.0:  # degenerate triangle: its longest edge
        return 1.0, 0.0, 0.0, 1
    v = vb / den
    w = vc / den
    return 1.0 - v - w, v, w, 7


@njit(cache=True, inline="always")
def _weight(i, f, la, lb, lc):
    """The weight of simplex vertex i given a face f's three corner weights."""
    if f[0] == i:
        return la
    if f[1] == i:
        return lb
    if f[2] == i:
        return lc
    return 0.0


@njit(cache=True)
def _simplex_origin(W, A, B, lam, n):
    """Reduce the simplex W (rows 0..n-1) to the smallest sub-simplex holding its point
    closest to the origin, with the barycentric weights in ``lam``. Returns the new size
    (4: the origin is inside the tetrahedron)."""
    if n == 1:
        lam[0] = 1.0
        return 1
    if n == 2:
        a = _get(W, 0)
        e = _sub(_get(W, 1), a)
        ee = _dot(e, e)
        t = -_dot(a, e) / ee if ee > 0.0 else 0.0
        if t <= 0.0:
            lam[0] = 1.0
            return _keep(W, A, B, lam, 2, 1)
        if t >= 1.0:
            lam[1] = 1.0
            return _keep(W, A, B, lam, 2, 2)
        lam[0] = 1.0 - t
        lam[1] = t
        return 2
    if n == 3:
        la, lb, lc, mask = _triangle_origin(_get(W, 0), _get(W, 1), _get(W, 2))
        lam[0], lam[1], lam[2] = la, lb, lc
        return _keep(W, A, B, lam, 3, mask)
    # tetrahedron: the origin is inside unless it lies beyond one of the faces
    best = np.inf
    bmask = 15
    bl = (0.0, 0.0, 0.0, 0.0)
    faces = ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 3, 1), (1, 2, 3, 0))
    for f in faces:
        p0, p1, p2, p3 = _get(W, f[0]), _get(W, f[1]), _get(W, f[2]), _get(W, f[3])
        nrm = _cross(_sub(p1, p0), _sub(p2, p0))
        s_origin = -_dot(nrm, p0)
        s_other = _dot(nrm, _sub(p3, p0))
        if s_other != 0.0 and s_origin * s_other >= 0.0:  # the origin is on the inner side of this face
            continue
        la, lb, lc, mask = _triangle_origin(p0, p1, p2)
        x = _axpy(_axpy(_scale(p0, la), lb, p1), lc, p2)
        dd = _dot(x, x)
        if dd < best:
            best = dd
            m = 0
            for i in range(3):
                if mask & (1 << i):
                    m |= 1 << f[i]
            bmask = m
            bl = (
                _weight(0, f, la, lb, lc),
                _weight(1, f, la, lb, lc),
                _weight(2, f, la, lb, lc),
                _weight(3, f, la, lb, lc),
            )
    if bmask == 15:
        return 4
    lam[0], lam[1], lam[2], lam[3] = bl
    return _keep(W, A, B, lam, 4, bmask)


@njit(cache=True)
def _combine(S, lam, n):
    x = (0.0, 0.0, 0.0)
    for i in range(n):
        x = _axpy(x, lam[i], _get(S, i))
    return x


_GJK_ITERATIONS = 64
_GJK_REL = 1e-9  # relative duality gap on the squared distance
_EPA_ITERATIONS = 64
_EPA_FACES = 384
_EPA_TOL = 1e-9  # [m]


@njit(cache=True)
def _gjk(ka, ca, Ra, ha, V, N0, N, vsa, vca, kb, cb, Rb, hb, vsb, vcb, S):
    """Distance of two convex cores (Gilbert–Johnson–Keerthi on B − A): (d, xa, xb, n),
    d = 0 when they intersect; then EPA gives the penetration depth. S is scratch (13, 4):
    the simplex on B − A, its points on A and on B, and its weights."""
    ia = vsa
    ib = vsb
    W = S[0:4]
    A = S[4:8]
    B = S[8:12]
    lam = S[12]
    v = _sub(cb, ca)
    if _dot(v, v) < 1e-24:
        v = (1.0, 0.0, 0.0)
    pa, ia = _support(ka, ca, Ra, ha, V, N0, N, vsa, vca, v, ia)
    pb, ib = _support(kb, cb, Rb, hb, V, N0, N, vsb, vcb, _scale(v, -1.0), ib)
    _put(A, 0, pa)
    _put(B, 0, pb)
    _put(W, 0, _sub(pb, pa))
    lam[0] = 1.0
    n = 1
    v = _get(W, 0)
    inside = False
    for _ in range(_GJK_ITERATIONS):
        vv = _dot(v, v)
        if vv < 1e-24:
            inside = True
            break
        pa, ia = _support(ka, ca, Ra, ha, V, N0, N, vsa, vca, v, ia)
        pb, ib = _support(kb, cb, Rb, hb, V, N0, N, vsb, vcb, _scale(v, -1.0), ib)
        w = _sub(pb, pa)
        if vv - _dot(v, w) <= _GJK_REL * vv:
            break
        dup = False
        for i in range(n):
            if W[i, 0] == w[0] and W[i, 1] == w[1] and W[i, 2] == w[2]:
                dup = True
        if dup:
            break
        _put(W, n, w)
        _put(A, n, pa)
        _put(B, n, pb)
        n = _simplex_origin(W, A, B, lam, n + 1)
        if n == 4:
            inside = True
            break
        v_new = _combine(W, lam, n)
        progress = _dot(v_new, v_new) < vv
        v = v_new  # the closest point of the current simplex, whose weights give xa, xb
        if not progress:  # numerical floor reached
            break
    if not inside:
        xa = _combine(A, lam, n)
        xb = _combine(B, lam, n)
        d = np.sqrt(_dot(v, v))
        return d, xa, xb, _scale(v, 1.0 / d)
    return _epa(ka, ca, Ra, ha, V, N0, N, vsa, vca, kb, cb, Rb, hb, vsb, vcb, W, A, B, n)


@njit(cache=True)
def _epa_face(PW, F, FN, FD, f, i, j, k):
    F[f, 0], F[f, 1], F[f, 2] = i, j, k
    p0 = _get(PW, i)
    nrm = _cross(_sub(_get(PW, j), p0), _sub(_get(PW, k), p0))
    ln = _norm(nrm)
    if ln < 1e-30:
        FN[f, 0], FN[f, 1], FN[f, 2] = 0.0, 0.0, 1.0
        FD[f] = np.inf  # degenerate sliver: never the closest face
        return
    nrm = _scale(nrm, 1.0 / ln)
    FN[f, 0], FN[f, 1], FN[f, 2] = nrm
    FD[f] = _dot(nrm, p0)


@njit(cache=True)
def _epa(ka, ca, Ra, ha, V, N0, N, vsa, vca, kb, cb, Rb, hb, vsb, vcb, W, A, B, n):
    """Expanding polytope (van den Bergen): the face of B − A nearest to the origin, which
    the simplex of an intersecting GJK run encloses. Returns (−depth, xa, xb, n)."""
    ia = vsa
    ib = vsb
    nv = _EPA_ITERATIONS + 4
    PW = np.empty((nv, 3))
    PA = np.empty((nv, 3))
    PB = np.empty((nv, 3))
    for i in range(n):
        for r in range(3):
            PW[i, r] = W[i, r]
            PA[i, r] = A[i, r]
            PB[i, r] = B[i, r]
    # grow a lower-dimensional simplex into a tetrahedron with support points
    dirs = ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0))
    while n < 4:
        best = -1.0
        bw = (0.0, 0.0, 0.0)
        bpa = bw
        bpb = bw
        for t in range(8):
            if n == 1:
                d = dirs[t % 6]
            elif n == 2:
                e = _sub(_get(PW, 1), _get(PW, 0))
                e = _scale(e, 1.0 / max(_norm(e), 1e-300))
                p = _perpendicular(e)
                q = _cross(e, p)
                ang = t * np.pi / 4.0
                d = _axpy(_scale(p, np.cos(ang)), np.sin(ang), q)
            else:
                d = _cross(_sub(_get(PW, 1), _get(PW, 0)), _sub(_get(PW, 2), _get(PW, 0)))
                if t % 2 == 1:
                    d = _scale(d, -1.0)
            pa, ia = _support(ka, ca, Ra, ha, V, N0, N, vsa, vca, _scale(d, -1.0), ia)
            pb, ib = _support(kb, cb, Rb, hb, V, N0, N, vsb, vcb, d, ib)
            w = _sub(pb, pa)
            # how far w lies from the current simplex's affine hull
            if n == 1:
                g = _norm(_sub(w, _get(PW, 0)))
            elif n == 2:
                e = _sub(_get(PW, 1), _get(PW, 0))
                g = _norm(_cross(_sub(w, _get(PW, 0)), e)) / max(_norm(e), 1e-300)
            else:
                nn = _cross(_sub(_get(PW, 1), _get(PW, 0)), _sub(_get(PW, 2), _get(PW, 0)))
                g = abs(_dot(_sub(w, _get(PW, 0)), nn)) / max(_norm(nn), 1e-300)
            if g > best:
                best, bw, bpa, bpb = g, w, pa, pb
            if n == 3 and t == 1:
                break
        if best <= 1e-12:  # a flat Minkowski difference: touching, depth 0
            xa = _get(PA, 0)
            return 0.0, xa, xa, _orient((0.0, 0.0, 1.0), ca, cb)
        _put(PW, n, bw)
        _put(PA, n, bpa)
        _put(PB, n, bpb)
        n += 1
    F = np.empty((_EPA_FACES, 3), dtype=np.int64)
    FN = np.empty((_EPA_FACES, 3))
    FD = np.empty(_EPA_FACES)
    alive = np.zeros(_EPA_FACES, dtype=np.bool_)
    # tetrahedron faces, outward
    quads = ((0, 1, 2, 3), (0, 3, 1, 2), (0, 2, 3, 1), (1, 3, 2, 0))
    for f in range(4):
        i, j, k, o = quads[f]
        s = _dot(_cross(_sub(_get(PW, j), _get(PW, i)), _sub(_get(PW, k), _get(PW, i))), _sub(_get(PW, o), _get(PW, i)))
        if s > 0.0:
            j, k = k, j
        _epa_face(PW, F, FN, FD, f, i, j, k)
        alive[f] = True
    nf = 4
    edges = np.empty((3 * _EPA_FACES, 2), dtype=np.int64)
    best_f = 0
    # the smallest support value h(m) seen: an upper bound on the depth, with its direction
    # and support point on a (what is returned if the polytope degenerates numerically, as
    # it can on curved cores, before the bounds meet)
    upper = np.inf
    um = (0.0, 0.0, 1.0)
    ua = ca
    converged = False
    for _ in range(_EPA_ITERATIONS):
        best_f = -1
        bd = np.inf
        for f in range(nf):
            if alive[f] and FD[f] < bd:
                bd = FD[f]
                best_f = f
        if best_f < 0 or bd < -_EPA_TOL:  # lost convexity
            break
        m = _get(FN, best_f)
        pa, ia = _support(ka, ca, Ra, ha, V, N0, N, vsa, vca, _scale(m, -1.0), ia)
        pb, ib = _support(kb, cb, Rb, hb, V, N0, N, vsb, vcb, m, ib)
        w = _sub(pb, pa)
        hw = _dot(w, m)
        if hw < upper:
            upper, um, ua = hw, m, pa
        if hw - bd <= _EPA_TOL:
            converged = True
            break
        if n >= nv:
            break
        _put(PW, n, w)
        _put(PA, n, pa)
        _put(PB, n, pb)
        # remove the faces w sees; their unshared edges form the horizon
        ne = 0
        for f in range(nf):
            if alive[f] and _dot(_get(FN, f), _sub(w, _get(PW, F[f, 0]))) > _EPA_TOL * 1e-3:
                alive[f] = False
                for e in range(3):
                    a0 = F[f, e]
                    a1 = F[f, (e + 1) % 3]
                    shared = -1
                    for g in range(ne):
                        if edges[g, 0] == a1 and edges[g, 1] == a0:
                            shared = g
                            break
                    if shared >= 0:
                        ne -= 1
                        edges[shared, 0] = edges[ne, 0]
                        edges[shared, 1] = edges[ne, 1]
                    else:
                        edges[ne, 0] = a0
                        edges[ne, 1] = a1
                        ne += 1
        if nf + ne > _EPA_FACES:
            break
        for g in range(ne):
            _epa_face(PW, F, FN, FD, nf, edges[g, 0], edges[g, 1], n)
            alive[nf] = True
            nf += 1
        n += 1
    if not converged:
        return -upper, ua, _axpy(ua, upper, um), _scale(um, -1.0)
    # the origin's projection on the nearest face, in barycentric weights of its corners
    i, j, k = F[best_f, 0], F[best_f, 1], F[best_f, 2]
    m = _get(FN, best_f)
    depth = FD[best_f]
    p0, p1, p2 = _get(PW, i), _get(PW, j), _get(PW, k)
    x = _scale(m, depth)
    v0 = _sub(p1, p0)
    v1 = _sub(p2, p0)
    v2 = _sub(x, p0)
    d00, d01, d11 = _dot(v0, v0), _dot(v0, v1), _dot(v1, v1)
    d20, d21 = _dot(v2, v0), _dot(v2, v1)
    den = d00 * d11 - d01 * d01
    if den > 0.0:
        lb = (d11 * d20 - d01 * d21) / den
        lc = (d00 * d21 - d01 * d20) / den
    else:
        lb = lc = 0.0
    la = 1.0 - lb - lc
    xa = _axpy(_axpy(_scale(_get(PA, i), la), lb, _get(PA, j)), lc, _get(PA, k))
    xb = _axpy(xa, depth, m)
    return -depth, xa, xb, _scale(m, -1.0)


@njit(cache=True)
def _core(t, dims):
    """(core kind, half extents (3-tuple), inflation radius) of a shape (dims: 3 numbers)."""
    if t == SPHERE:
        return _POINT, (0.0, 0.0, 0.0), dims[0]
    if t == CAPSULE:
        return _SEGMENT, (0.0, 0.0, dims[1]), dims[0]
    if t == BOX:
        return _BOX, (dims[0], dims[1], dims[2]), 0.0
    if t == HULL:
        return _HULL, (0.0, 0.0, 0.0), 0.0
    return _CYL, (dims[0], dims[0], dims[1]), 0.0


@njit(cache=True)
def _polytope_penetration(ka, ca, Ra, ha, kb, cb, Rb, hb):
    """Intersecting polytope cores (ka <= kb, kb == box): exact depth by SAT, witness points
    by moving b clear along the normal."""
    depth, n = _sat(ca, Ra, ha, cb, Rb, hb)
    shift = depth + _CLEAR
    cb2 = _axpy(cb, shift, n)
    if ka == _SEGMENT:
        d2, xa, xb2, n2 = _segment_box_separated(ca, _col(Ra, 2), ha[2], cb2, Rb, hb)
    else:
        d2, xa, xb2, n2 = _box_box_separated(ca, Ra, ha, cb2, Rb, hb)
    return -depth, xa, _axpy(xb2, -shift, n), n


@njit(cache=True)
def _cores(ka, ca, Ra, ha, kb, cb, Rb, hb):
    """Distance of two cores with ka <= kb. Returns (ok, d, xa, xb, n)."""
    if ka == _POINT:
        if kb == _POINT:
            d, xa, xb, n = _point_point(ca, cb)
        elif kb == _SEGMENT:
            d, xa, xb, n = _point_segment(ca, cb, _col(Rb, 2), hb[2])
        elif kb == _BOX:
            d, xa, xb, n = _point_box(ca, cb, Rb, hb)
        elif kb == _CYL:
            d, xa, xb, n = _point_cylinder(ca, cb, Rb, hb[0], hb[2])
        else:
            return False, np.nan, ca, cb, (0.0, 0.0, 1.0)
        return True, d, xa, xb, n
    if ka == _SEGMENT:
        if kb == _SEGMENT:
            d, xa, xb, n = _segment_segment(ca, _col(Ra, 2), ha[2], cb, _col(Rb, 2), hb[2])
            return True, d, xa, xb, n
        if kb == _BOX:
            d, xa, xb, n = _segment_box_separated(ca, _col(Ra, 2), ha[2], cb, Rb, hb)
            if d <= _TOUCH:
                d, xa, xb, n = _polytope_penetration(ka, ca, Ra, ha, kb, cb, Rb, hb)
            return True, d, xa, xb, n
        return False, np.nan, ca, cb, (0.0, 0.0, 1.0)
    if ka == _BOX and kb == _BOX:
        d, xa, xb, n = _box_box_separated(ca, Ra, ha, cb, Rb, hb)
        if d <= _TOUCH:
            d, xa, xb, n = _polytope_penetration(ka, ca, Ra, ha, kb, cb, Rb, hb)
        return True, d, xa, xb, n
    return False, np.nan, ca, cb, (0.0, 0.0, 1.0)


@njit(cache=True)
def _pair(ta, da, Ra, pa, tb, db, Rb, pb, V, N0, N, vsa, vca, vsb, vcb, S):
    """Signed distance of two shapes in world poses: (ok, d, xa, xb, n).

    Dims da, db and centres pa, pb are 3-tuples, rotations Ra, Rb row-major 9-tuples; a
    hull's vertices are V[vs:vs+vc] (shape frame). Pairs without a closed form (hulls,
    cylinders against non-spheres) go through GJK/EPA on the cores; S is their scratch
    (13, 4)."""
    ka, ha, ra = _core(ta, da)
    kb, hb, rb = _core(tb, db)
    ca = pa
    cb = pb
    if ka <= kb:
        ok, d, xa, xb, n = _cores(ka, ca, Ra, ha, kb, cb, Rb, hb)
    else:
        ok, d, xb, xa, n = _cores(kb, cb, Rb, hb, ka, ca, Ra, ha)
        n = _scale(n, -1.0)
    if not ok:
        d, xa, xb, n = _gjk(ka, ca, Ra, ha, V, N0, N, vsa, vca, kb, cb, Rb, hb, vsb, vcb, S)
        ok = True
    return ok, d - ra - rb, _axpy(xa, ra, n), _axpy(xb, -rb, n), n


@njit(cache=True, nogil=True)
def closest_points_kernel(
    ta, da, Ra, pa, tb, db, Rb, pb, V, N0, N, vs_a, vc_a, vs_b, vc_b, dist, xa_out, xb_out, n_out
):
    """k pairs: types (k,), dims (k, 3), rotations (k, 3, 3), centres (k, 3) of each side,
    hull vertices V (m, 3) with each side's start and count (k,) (0 for primitives);
    writes distances (k,), points (k, 3) on a and b and normals (k, 3). Returns the number
    of the first unsupported pair + 1 (0 when every pair was supported)."""
    bad = 0
    S = np.empty((13, 4))
    for k in range(ta.shape[0]):
        ok, d, xa, xb, n = _pair(
            ta[k],
            _row3(da, k),
            _row9(Ra, k),
            _row3(pa, k),
            tb[k],
            _row3(db, k),
            _row9(Rb, k),
            _row3(pb, k),
            V,
            N0,
            N,
            vs_a[k],
            vc_a[k],
            vs_b[k],
            vc_b[k],
            S,
        )
        if not ok and bad == 0:
            bad = k + 1
        dist[k] = d
        for r in range(3):
            xa_out[k, r] = xa[r]
            xb_out[k, r] = xb[r]
            n_out[k, r] = n[r]
    return bad


@njit(cache=True, nogil=True)
def shape_poses_kernel(node_R, node_p, shape_node, shape_R, shape_p, R_out, p_out):
    """World poses of shapes attached to tree nodes: R_out = R_node·R_s, p_out = p_node + R_node·p_s."""
    for s in range(shape_node.shape[0]):
        i = shape_node[s]
        for r in range(3):
            p_out[s, r] = (
                node_p[i, r]
                + node_R[i, r, 0] * shape_p[s, 0]
                + node_R[i, r, 1] * shape_p[s, 1]
                + node_R[i, r, 2] * shape_p[s, 2]
            )
            for c in range(3):
                R_out[s, r, c] = (
                    node_R[i, r, 0] * shape_R[s, 0, c]
                    + node_R[i, r, 1] * shape_R[s, 1, c]
                    + node_R[i, r, 2] * shape_R[s, 2, c]
                )


@njit(cache=True, inline="always")
def _place(R, p, k, x):
    """p[k] + R[k]·x for (n, 3, 3), (n, 3) arrays and a 3-tuple x."""
    return (
        p[k, 0] + R[k, 0, 0] * x[0] + R[k, 0, 1] * x[1] + R[k, 0, 2] * x[2],
        p[k, 1] + R[k, 1, 0] * x[0] + R[k, 1, 1] * x[1] + R[k, 1, 2] * x[2],
        p[k, 2] + R[k, 2, 0] * x[0] + R[k, 2, 1] * x[1] + R[k, 2, 2] * x[2],
    )


@njit(cache=True, nogil=True)
def body_pairs_kernel(
    node_R,
    node_p,
    shape_node,
    shape_R,
    shape_p,
    shape_type,
    shape_dims,
    hull_start,
    hull_count,
    hull_vertices,
    hull_adj_start,
    hull_adj,
    shape_bound,
    pair_start,
    pair_sa,
    pair_sb,
    bound_node,
    bound_sphere,
    pair_bound,
    cutoff,
    R_w,
    p_w,
    dist,
    xa_out,
    xb_out,
    n_out,
    which,
):
    """Closest distance of body pairs, each the minimum over its shape pairs.

    Shape pairs of body pair i are pair_sa/pair_sb[pair_start[i]:pair_start[i+1]]; hull
    shapes' vertices are hull_vertices[hull_start[s]:hull_start[s]+hull_count[s]].
    Bounding spheres (centre in the shape or node frame, radius: (4,) rows) cull the work:
    ``shape_bound`` per shape, ``bound_sphere`` per body on node ``bound_node``, indexed per
    pair by ``pair_bound`` (k, 2). A body pair whose spheres are farther apart than
    ``cutoff`` [m] is not computed: it reports the spheres' distance (a lower bound, so
    above the cutoff too), the points on the spheres and ``which`` = −1. A shape pair whose
    spheres are no closer than the best distance so far cannot change the minimum and is
    skipped. R_w, p_w are scratch (n_shapes, 3, 3), (n_shapes, 3); ``which`` (k,) receives
    the index of the minimising shape pair."""
    shape_poses_kernel(node_R, node_p, shape_node, shape_R, shape_p, R_w, p_w)
    S = np.empty((13, 4))
    for i in range(pair_start.shape[0] - 1):
        ba = pair_bound[i, 0]
        bb = pair_bound[i, 1]
        ca = _place(node_R, node_p, bound_node[ba], _row3(bound_sphere, ba))
        cb = _place(node_R, node_p, bound_node[bb], _row3(bound_sphere, bb))
        v = _sub(cb, ca)
        dc = _norm(v)
        lower = dc - bound_sphere[ba, 3] - bound_sphere[bb, 3]
        if lower > cutoff:
            u = _scale(v, 1.0 / dc)
            dist[i] = lower
            which[i] = -1
            pa = _axpy(ca, bound_sphere[ba, 3], u)
            pb = _axpy(cb, -bound_sphere[bb, 3], u)
            for r in range(3):
                xa_out[i, r] = pa[r]
                xb_out[i, r] = pb[r]
                n_out[i, r] = u[r]
            continue
        best = np.inf
        for j in range(pair_start[i], pair_start[i + 1]):
            a = pair_sa[j]
            b = pair_sb[j]
            if best < np.inf:
                sa = _place(R_w, p_w, a, _row3(shape_bound, a))
                sb = _place(R_w, p_w, b, _row3(shape_bound, b))
                if _norm(_sub(sb, sa)) - shape_bound[a, 3] - shape_bound[b, 3] >= best:
                    continue
            ok, d, xa, xb, n = _pair(
                shape_type[a],
                _row3(shape_dims, a),
                _row9(R_w, a),
                _row3(p_w, a),
                shape_type[b],
                _row3(shape_dims, b),
                _row9(R_w, b),
                _row3(p_w, b),
                hull_vertices,
                hull_adj_start,
                hull_adj,
                hull_start[a],
                hull_count[a],
                hull_start[b],
                hull_count[b],
                S,
            )
            if d < best:
                best = d
                which[i] = j
                dist[i] = d
                for r in range(3):
                    xa_out[i, r] = xa[r]
                    xb_out[i, r] = xb[r]
                    n_out[i, r] = n[r]


# ----------------------------------------------------------------------------------------
# Python API
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ClosestPoints:
    """Signed distance and closest points of one pair of shapes.

    Attributes:
        distance: signed distance d [m], negative in penetration.
        point_a: point on the surface of shape a [m], world, (3,).
        point_b: point on the surface of shape b [m], world, (3,); point_b = point_a + d·normal.
        normal: unit vector from a to b, world, (3,): moving b along it increases d.
    """

    distance: float
    point_a: NDArray[np.float64]
    point_b: NDArray[np.float64]
    normal: NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ClosestPointsBatch:
    """Signed distances and closest points of k pairs of shapes.

    Attributes:
        distances: (k,) [m], negative in penetration.
        points_a: (k, 3) [m], on the shapes a.
        points_b: (k, 3) [m], on the shapes b.
        normals: (k, 3), unit, from a to b.
    """

    distances: NDArray[np.float64]
    points_a: NDArray[np.float64]
    points_b: NDArray[np.float64]
    normals: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.distances.shape[0])

    def __getitem__(self, k: int) -> ClosestPoints:
        return ClosestPoints(float(self.distances[k]), self.points_a[k], self.points_b[k], self.normals[k])


def shape_code(shape: Shape | Collision) -> tuple[int, tuple[float, float, float]]:
    """The kernel code and dims of a primitive or a convex hull (see the module docstring).

    Raises:
        ParameterError: a mesh file (make it a hull first: :func:`actionframes.model.meshes.convex_hull`),
            an unknown shape, or non-positive dimensions.
    """
    if isinstance(shape, Collision):
        shape = shape.shape
    dims: tuple[float, ...]
    if isinstance(shape, Sphere):
        code, dims = SPHERE, (float(shape.radius), 0.0, 0.0)
        ok = dims[0] > 0
    elif isinstance(shape, Capsule):
        code, dims = CAPSULE, (float(shape.radius), 0.5 * float(shape.length), 0.0)
        ok = dims[0] > 0 and dims[1] >= 0
    elif isinstance(shape, Box):
        code, dims = BOX, tuple(0.5 * float(s) for s in shape.size)
        ok = len(dims) == 3 and min(dims) > 0
    elif isinstance(shape, Cylinder):
        code, dims = CYLINDER, (float(shape.radius), 0.5 * float(shape.length), 0.0)
        ok = dims[0] > 0 and dims[1] > 0
    elif isinstance(shape, ConvexMesh):
        code, dims = HULL, (0.0, 0.0, 0.0)
        v = np.asarray(shape.vertices)
        ok = v.ndim == 2 and v.shape[0] >= 1 and v.shape[1] == 3 and bool(np.all(np.isfinite(v)))
    else:
        raise ParameterError(
            f"distance: unsupported collision shape {shape!r}; supported: sphere, capsule, box, "
            "cylinder, convex hull (meshes through actionframes.model.meshes.convex_hull)"
        )
    if not (ok and np.all(np.isfinite(dims))):
        raise ParameterError(f"distance: shape {shape!r} must have finite, positive dimensions")
    return code, (dims[0], dims[1], dims[2])


def _bounding_sphere(code: int, dims: Sequence[float], vertices: NDArray | None) -> tuple[float, float, float, float]:
    """A sphere holding the shape, (centre in the shape frame (3), radius) [m]."""
    if code == HULL:
        vertices = cast(NDArray, vertices)  # a hull always comes with its vertices
        c = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
        cx, cy, cz = map(float, c)
        return (cx, cy, cz, float(np.linalg.norm(vertices - c, axis=1).max()))
    r = {
        SPHERE: dims[0],
        CAPSULE: dims[0] + dims[1],
        BOX: float(np.linalg.norm(dims)),
        CYLINDER: float(np.hypot(dims[0], dims[1])),
    }[code]
    return (0.0, 0.0, 0.0, float(r))


def check_supported(code_a: int, code_b: int, what: str = "distance") -> None:
    """Raise :class:`ParameterError` for a pair of shape codes without a distance routine.

    Every pair of known codes has one (closed forms for the primitive pairs that admit
    them, GJK/EPA for the others)."""
    for code in (code_a, code_b):
        if code not in SHAPE_NAMES:
            raise ParameterError(
                f"{what}: unknown shape code {code!r} (valid: {', '.join(f'{k} {v}' for k, v in SHAPE_NAMES.items())})"
            )


#: A pose: a pair (R (3, 3), p (3,) [m]) or a (4, 4) homogeneous transform.
Pose = tuple[ArrayLike, ArrayLike] | NDArray[np.float64]


def _pose(pose: Pose, which: str = "pose") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(R, p) from an (R, p) pair or a (4, 4) transform, checked: a rotation and a finite point."""
    try:
        R_in: ArrayLike
        p_in: ArrayLike
        if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
            R_in, p_in = pose[:3, :3], pose[:3, 3]
        else:
            R_in, p_in = pose
        R = np.ascontiguousarray(R_in, dtype=float).reshape(3, 3)
        p = np.ascontiguousarray(p_in, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise ParameterError(
            f"distance: {which} must be a pair (R (3, 3), p (3,)) or a (4, 4) transform, got {pose!r}"
        ) from None
    if not (np.isfinite(R).all() and np.isfinite(p).all()):
        raise ParameterError(f"distance: {which} must be finite, got R={R.tolist()}, p={p.tolist()}")
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0.0:
        raise ParameterError(f"distance: the R of {which} is not a rotation matrix (orthonormal, det +1)")
    return R, p


_NO_VERTICES = read_only(np.zeros((0, 3)))
_NO_INDEX = read_only(np.zeros(0, dtype=np.int64))
_NO_EDGES = read_only(np.zeros(1, dtype=np.int64))


_GRAPHS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # ConvexMesh -> hull_graph(vertices)


def _hull_graph_of(shape: ConvexMesh) -> tuple[NDArray[np.float64], list[list[int]]]:
    """:func:`hull_graph` of a hull record, kept while the record lives (hulls of mesh files
    are shared by every criterion and task of a robot)."""
    graph = _GRAPHS.get(shape)
    if graph is None:
        graph = _GRAPHS[shape] = hull_graph(shape.vertices)
    return graph


def hull_graph(vertices: ArrayLike) -> tuple[NDArray[np.float64], list[list[int]]]:
    """The extreme points of a point set and the edge graph of their convex hull (qhull).

    Support points are found by hill climbing on this graph. Points inside the hull or on
    its faces are dropped (they are never a support point); a flat set keeps every point
    and no graph (then every point is tried).

    Returns:
        (vertices (m, 3) [m], neighbours: for each vertex the indices of its neighbours).
    """
    from scipy.spatial import ConvexHull, QhullError

    V = np.asarray(vertices, dtype=float).reshape(-1, 3)
    try:
        hull = ConvexHull(V)
    except (QhullError, ValueError):
        return V, [[] for _ in range(len(V))]
    keep = hull.vertices
    relabel = {int(v): i for i, v in enumerate(keep)}
    neighbours: list[set[int]] = [set() for _ in keep]
    for tri in hull.simplices:
        t = [relabel[int(v)] for v in tri]
        for i in range(3):
            a, b = t[i], t[(i + 1) % 3]
            neighbours[a].add(b)
            neighbours[b].add(a)
    return V[keep], [sorted(n) for n in neighbours]


def closest_points(shape_a: Shape | Collision, pose_a: Pose, shape_b: Shape | Collision, pose_b: Pose) -> ClosestPoints:
    """Signed distance and closest points of two shapes.

    Args:
        shape_a, shape_b: primitives (:class:`~actionframes.model.geometry.Sphere`, ``Capsule``,
            ``Box``, ``Cylinder``) or convex hulls (:class:`~actionframes.model.geometry.ConvexMesh`,
            e.g. from :func:`actionframes.model.meshes.convex_hull`); a
            :class:`~actionframes.model.geometry.Collision` is taken with its offset: the pose is
            then the pose of the body it is attached to.
        pose_a, pose_b: world pose of each, a (R (3, 3), p (3,)) pair or a (4, 4) transform.

    Returns:
        The :class:`ClosestPoints` record.

    Raises:
        ParameterError: an unsupported shape, a pose that is not a finite rigid transform.
    """
    codes, dims, Rs, ps, verts = [], [], [], [], []
    for shape, pose, which in ((shape_a, pose_a, "pose_a"), (shape_b, pose_b, "pose_b")):
        R, p = _pose(pose, which)
        if isinstance(shape, Collision):
            p = p + R @ np.asarray(shape.p, dtype=float)
            R = R @ np.asarray(shape.R, dtype=float)
            shape = shape.shape
        code, dim = shape_code(shape)
        codes.append(code)
        dims.append(dim)
        Rs.append(R)
        ps.append(p)
        verts.append(np.asarray(shape.vertices, dtype=float) if isinstance(shape, ConvexMesh) else np.zeros((0, 3)))
    V = np.ascontiguousarray(np.concatenate(verts))
    count = [len(v) for v in verts]
    dist = np.empty(1)
    xa, xb, n = np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3))
    no_edges = np.zeros(len(V) + 1, dtype=np.int64)  # every vertex is tried (no hull preprocessing)
    ro = read_only  # the inputs read-only, as the compiled callers pass them: one compiled version
    closest_points_kernel(
        ro(np.array(codes[:1])),
        ro(np.array(dims[:1])),
        ro(np.array(Rs[:1])),
        ro(np.array(ps[:1])),
        ro(np.array(codes[1:])),
        ro(np.array(dims[1:])),
        ro(np.array(Rs[1:])),
        ro(np.array(ps[1:])),
        ro(V),
        ro(no_edges),
        _NO_INDEX,
        ro(np.array([0])),
        ro(np.array(count[:1])),
        ro(np.array(count[:1])),
        ro(np.array(count[1:])),
        dist,
        xa,
        xb,
        n,
    )
    return ClosestPointsBatch(dist, xa, xb, n)[0]


def closest_points_batch(
    types_a: ArrayLike,
    dims_a: ArrayLike,
    R_a: ArrayLike,
    p_a: ArrayLike,
    types_b: ArrayLike,
    dims_b: ArrayLike,
    R_b: ArrayLike,
    p_b: ArrayLike,
) -> ClosestPointsBatch:
    """Signed distances and closest points of k pairs of primitives in one compiled loop.

    Args:
        types_a, types_b: shape codes (k,) (:data:`SPHERE`, :data:`CAPSULE`, :data:`BOX`,
            :data:`CYLINDER`); hulls go through :func:`closest_points` or :class:`BodyPairs`.
        dims_a, dims_b: (k, 3) dims per the module docstring [m].
        R_a, R_b: (k, 3, 3) shape → world rotations.
        p_a, p_b: (k, 3) world centres [m].

    Raises:
        ParameterError: an unknown shape code, a hull code, or mismatched lengths.
    """
    ta = np.ascontiguousarray(types_a, dtype=np.int64).reshape(-1)
    tb = np.ascontiguousarray(types_b, dtype=np.int64).reshape(-1)
    k = ta.shape[0]
    arrays = [np.ascontiguousarray(a, dtype=float) for a in (dims_a, R_a, p_a, dims_b, R_b, p_b)]
    da, Ra, pa, db, Rb, pb = (a.reshape(k, *s) for a, s in zip(arrays, [(3,), (3, 3), (3,)] * 2))
    if tb.shape[0] != k:
        raise ParameterError(f"closest_points_batch: {k} shapes a but {tb.shape[0]} shapes b")
    for i in np.flatnonzero((ta < SPHERE) | (ta > CYLINDER) | (tb < SPHERE) | (tb > CYLINDER))[:1]:
        check_supported(int(ta[i]), int(tb[i]), f"closest_points_batch (pair {i})")
        raise ParameterError(
            f"closest_points_batch (pair {i}): convex hulls need their vertices; use closest_points or BodyPairs"
        )
    dist = np.empty(k)
    xa, xb, n = np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
    zeros = read_only(np.zeros(k, dtype=np.int64))
    ta, da, Ra, pa, tb, db, Rb, pb = (read_only_view(a) for a in (ta, da, Ra, pa, tb, db, Rb, pb))
    closest_points_kernel(
        ta, da, Ra, pa, tb, db, Rb, pb, _NO_VERTICES, _NO_EDGES, _NO_INDEX, zeros, zeros, zeros, zeros, dist, xa, xb, n
    )
    return ClosestPointsBatch(dist, xa, xb, n)


# ----------------------------------------------------------------------------------------
# body pairs of a robot
# ----------------------------------------------------------------------------------------
def collision_bodies(robot: Robot) -> list[str]:
    """Names of the bodies that carry collision geometry (primitives or meshes)."""
    return [b.name for b in robot.bodies if any(_is_collision_shape(c) for c in b.collisions)]


def _is_collision_shape(c: Collision) -> bool:
    return isinstance(c.shape, (Sphere, Capsule, Box, Cylinder, Mesh, ConvexMesh))


def adjacent(robot: Robot, body_a: str | int, body_b: str | int) -> bool:
    """True when two bodies are joined in the tree with no collision body between them:
    parent and child, or linked only through bodies without collision shapes (the dummy
    links of multi-dof joints, e.g. a hip's yaw and roll links)."""
    a, b = robot.body_index(body_a), robot.body_index(body_b)
    if a == b:
        return True
    path_a = _ancestors(robot, a)
    path_b = _ancestors(robot, b)
    common = set(path_a) & set(path_b)
    if not common:
        return False  # different roots (world-fixed objects, free objects): not linked
    lca = next(x for x in path_a if x in common)
    between = [x for x in path_a[1:] if x != lca and x not in path_b] + [
        x for x in path_b[1:] if x != lca and x not in path_a
    ]
    if lca not in (a, b):
        between.append(lca)
    return not any(any(_is_collision_shape(c) for c in robot.bodies[x].collisions) for x in between)


def _ancestors(robot: Robot, b: int) -> list[int]:
    out = [b]
    while robot.bodies[out[-1]].parent >= 0:
        out.append(robot.bodies[out[-1]].parent)
    return out


def pairs_between(
    robot: Robot, groups: Sequence[Sequence[str]], *, exclude_adjacent: bool = True
) -> list[tuple[str, str]]:
    """Every pair of bodies taken from two different groups, in order, without duplicates.

    Args:
        robot: the tree.
        groups: two or more lists of body names; a body in several groups is paired with
            the others but never with itself.
        exclude_adjacent: leave out :func:`adjacent` pairs.

    Raises:
        UnknownNameError: a body name does not exist.
        ParameterError: fewer than two groups.
    """
    if isinstance(groups, str) or len(groups) < 2:
        raise ParameterError(f"groups: give at least two lists of body names, got {groups!r}")
    names = [[robot.body(b).name for b in ([g] if isinstance(g, str) else g)] for g in groups]
    out: list[tuple[str, str]] = []
    seen: set[frozenset[str]] = set()
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            for a in names[i]:
                for b in names[j]:
                    key = frozenset((a, b))
                    if a == b or key in seen or (exclude_adjacent and adjacent(robot, a, b)):
                        continue
                    seen.add(key)
                    out.append((a, b))
    return out


@dataclass(frozen=True, slots=True)
class BodyPairDistances:
    """Closest distances of k body pairs at one configuration.

    Attributes:
        distances: (k,) signed distance [m] (minimum over the bodies' shapes); for a pair
            culled by ``cutoff`` the distance of the bodies' bounding spheres, a lower bound
            above the cutoff.
        points_a, points_b: (k, 3) closest points on body a and body b [m], world (on the
            bounding spheres for culled pairs).
        normals: (k, 3) unit, from a to b.
        shape_pairs: (k,) index of the minimising shape pair, into ``BodyPairs.shape_pairs``
            (−1 for a culled pair).
    """

    distances: NDArray[np.float64]
    points_a: NDArray[np.float64]
    points_b: NDArray[np.float64]
    normals: NDArray[np.float64]
    shape_pairs: NDArray[np.int64]


class BodyPairs:
    """Precomputed collision geometry of pairs of bodies of a robot.

    Mesh shapes become their convex hulls (:func:`actionframes.model.meshes.body_hull`), whose
    vertices are kept in one flat array; every shape and every body gets a bounding sphere
    for the cull of :meth:`compute`.

    Args:
        robot: the tree (robot bodies and objects).
        pairs: (body_a, body_b) names or indices; each body needs collision geometry.

    Attributes:
        pairs: the (a, b) body indices, (k, 2).
        names: the (a, b) body names.
        shape_pairs: (s, 2) indices into the shape table of every shape pair.
        n_shapes: number of shapes in the table.
        n_hull_vertices: number of hull vertices over all shapes.
        centers_local: centre of each involved body's collision geometry (the mean of its
            shapes' centres) in the body frame [m]; ``center_slots`` (k, 2) index it per pair,
            ``center_nodes`` gives each body's node in the Kinematics arrays (the compiled
            kernels' poses, ``actionframes.descriptors.relative.kernel_arrays``).
        bounds_local: (n_bodies, 4) bounding sphere of each involved body's geometry
            (centre in the body frame, radius) [m], indexed like ``centers_local``.
    """

    def __init__(self, robot: Robot, pairs: Iterable[Sequence[str | int]], *, what: str = "pairs"):
        from actionframes.model.meshes import body_hull

        self.robot = robot
        body_shapes: dict[int, list[int]] = {}
        codes: list[int]
        node, R_loc, p_loc, codes, dims, bounds, vstart, vcount = [], [], [], [], [], [], [], []
        vertex_blocks: list[NDArray] = []
        # id(ConvexMesh) -> (start, extreme points): a hull used twice is stored once
        hull_offset: dict[int, tuple[int, NDArray]] = {}
        adjacency: list[list[int]] = []
        n_vertices = 0
        idx_pairs: list[tuple[int, int]] = []
        for pair in pairs:
            if isinstance(pair, str) or len(pair) != 2:
                raise ParameterError(f"{what}: each pair is two body names, got {pair!r}")
            a, b = (robot.body_index(x) for x in pair)
            if a == b:
                raise ParameterError(f"{what}: pair {tuple(pair)!r} names the same body twice")
            for x in (a, b):
                if x in body_shapes:
                    continue
                shapes = [c for c in robot.bodies[x].collisions if _is_collision_shape(c)]
                if not shapes:
                    raise ParameterError(
                        f"{what}: body {robot.bodies[x].name!r} has no collision geometry "
                        f"(bodies with shapes: {', '.join(collision_bodies(robot))})"
                    )
                body_shapes[x] = []
                for c in shapes:
                    shape = body_hull(robot, robot.bodies[x].name, c.shape) if isinstance(c.shape, Mesh) else c.shape
                    code, dim = shape_code(shape)
                    V = None
                    start = count = 0
                    if code == HULL:
                        if id(shape) not in hull_offset:
                            V, neighbours = _hull_graph_of(cast(ConvexMesh, shape))  # the HULL code is a hull's
                            hull_offset[id(shape)] = (n_vertices, V)
                            vertex_blocks.append(V)
                            adjacency += [[n_vertices + j for j in nb] for nb in neighbours]
                            n_vertices += len(V)
                        start, V = hull_offset[id(shape)]
                        count = len(V)
                    body_shapes[x].append(len(codes))
                    node.append(robot.tree.body_nodes[x])
                    R_loc.append(np.asarray(c.R, dtype=float))
                    p_loc.append(np.asarray(c.p, dtype=float))
                    codes.append(code)
                    dims.append(dim)
                    bounds.append(_bounding_sphere(code, dim, V))
                    vstart.append(start)
                    vcount.append(count)
            idx_pairs.append((a, b))
        if not idx_pairs:
            raise ParameterError(f"{what}: no body pairs given")
        starts, sa, sb = [0], [], []
        for a, b in idx_pairs:
            for i in body_shapes[a]:
                for j in body_shapes[b]:
                    sa.append(i)
                    sb.append(j)
            starts.append(len(sa))
        ro = read_only
        self.pairs = ro(np.array(idx_pairs, dtype=np.int64))
        self.names = tuple((robot.bodies[a].name, robot.bodies[b].name) for a, b in idx_pairs)
        self._shape_node = ro(np.array(node, dtype=np.int64))
        self._shape_R = ro(np.array(R_loc, dtype=float).reshape(-1, 3, 3))
        self._shape_p = ro(np.array(p_loc, dtype=float).reshape(-1, 3))
        self._shape_type = ro(np.array(codes, dtype=np.int64))
        self._shape_dims = ro(np.array(dims, dtype=float).reshape(-1, 3))
        self._shape_bound = ro(np.array(bounds, dtype=float).reshape(-1, 4))
        self._hull_start = ro(np.array(vstart, dtype=np.int64))
        self._hull_count = ro(np.array(vcount, dtype=np.int64))
        self._hull_vertices = ro(
            np.ascontiguousarray(np.concatenate(vertex_blocks) if vertex_blocks else np.zeros((0, 3)))
        )
        self.n_hull_vertices = n_vertices
        self._hull_adj_start = ro(np.concatenate([[0], np.cumsum([len(a) for a in adjacency], dtype=np.int64)]))
        self._hull_adj = ro(np.array([j for a in adjacency for j in a], dtype=np.int64))
        self._start = ro(np.array(starts, dtype=np.int64))
        self._sa = ro(np.array(sa, dtype=np.int64))
        self._sb = ro(np.array(sb, dtype=np.int64))
        self.shape_pairs = ro(np.stack([self._sa, self._sb], axis=1))
        order = [x for x in range(len(robot.bodies)) if x in body_shapes]
        # centre of each body's collision geometry: mean of its shapes' centres, body frame
        self.centers_local = ro(
            np.array([np.mean([p_loc[i] for i in body_shapes[x]], axis=0) for x in order] or np.zeros((0, 3)))
        )
        self.bounds_local = ro(np.array([self._body_bound(body_shapes[x]) for x in order]).reshape(-1, 4))
        slot = {x: i for i, x in enumerate(order)}
        self.center_slots = ro(np.array([[slot[a], slot[b]] for a, b in idx_pairs], dtype=np.int64))
        self.center_nodes = ro(np.array([robot.tree.body_nodes[x] for x in order], dtype=np.int64))
        self.n_shapes = len(codes)

    def _body_bound(self, shapes: list[int]) -> NDArray[np.float64]:
        """A sphere (centre in the body frame, radius) holding the shapes' bounding spheres."""
        centres = np.array([self._shape_p[i] + self._shape_R[i] @ self._shape_bound[i, :3] for i in shapes])
        radii = self._shape_bound[shapes, 3]
        c = 0.5 * ((centres - radii[:, None]).min(axis=0) + (centres + radii[:, None]).max(axis=0))
        return np.array([*c, float(np.max(np.linalg.norm(centres - c, axis=1) + radii))])

    def __len__(self) -> int:
        return int(self.pairs.shape[0])

    def kernel_arguments(self) -> tuple:
        """The geometry arrays :func:`body_pairs_kernel` takes after the node poses, up to
        ``cutoff`` (shapes, hulls, shape pairs, bounding spheres)."""
        return (
            self._shape_node,
            self._shape_R,
            self._shape_p,
            self._shape_type,
            self._shape_dims,
            self._hull_start,
            self._hull_count,
            self._hull_vertices,
            self._hull_adj_start,
            self._hull_adj,
            self._shape_bound,
            self._start,
            self._sa,
            self._sb,
            self.center_nodes,
            self.bounds_local,
            self.center_slots,
        )

    def compute(self, kin: Kinematics, cutoff: float = np.inf) -> BodyPairDistances:
        """Closest distances of every pair at the configuration of ``kin``.

        Args:
            kin: the kinematics.
            cutoff: pairs whose bounding spheres are farther apart than this [m] are not
                computed (see :class:`BodyPairDistances`); the default computes every pair.
        """
        k = self.pairs.shape[0]
        dist = np.empty(k)
        xa, xb, n = np.empty((k, 3)), np.empty((k, 3)), np.empty((k, 3))
        which = np.zeros(k, dtype=np.int64)
        # mypy cannot map the unpacked arguments onto the numba Dispatcher's parameters
        body_pairs_kernel(
            kin.node_rotations,
            kin.node_positions,
            *self.kernel_arguments(),  # type: ignore[call-arg]
            float(cutoff),
            np.empty((self.n_shapes, 3, 3)),
            np.empty((self.n_shapes, 3)),
            dist,
            xa,
            xb,
            n,
            which,
        )
        return BodyPairDistances(dist, xa, xb, n, which)

    def __repr__(self) -> str:
        return f"BodyPairs({len(self)} pairs, {self._sa.shape[0]} shape pairs, {self.n_hull_vertices} hull vertices)"


__all__ = [
    "SPHERE",
    "CAPSULE",
    "BOX",
    "CYLINDER",
    "HULL",
    "ClosestPoints",
    "ClosestPointsBatch",
    "BodyPairDistances",
    "BodyPairs",
    "shape_code",
    "hull_graph",
    "check_supported",
    "closest_points",
    "closest_points_batch",
    "collision_bodies",
    "adjacent",
    "pairs_between",
]
