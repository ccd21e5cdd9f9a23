"""Compiled forms of tasks that are not on the relative-kinematics algebra: :class:`TaskForm`.

A task declares one with :meth:`~actionframes.descriptors.task.Task.compiled_form`; the controller's
compiled tick (:mod:`actionframes.control._tick`) then computes its x and J itself, as it computes
the tasks on the algebra, instead of calling its ``value`` and ``jacobian`` in Python.
The forms are those of the built-in descriptors off the algebra:

- ``"joint"``: x = q[dofs], J selects them (the ``joint`` task without a floating body's
  angles);
- ``"linear_momentum"``: J = (M J_c)[rows] over ``bodies``, x = J q̇ (world axes);
- ``"angular_momentum"``: J = (Σ_b m_b (c̃_b − c̃) J_T(c_b) + I_b J_R,b)[rows] about the COM
  c of ``bodies``, x = J q̇ (world axes);
- ``"distance"``: x = d, the signed closest distance of the body pair ``bodies`` (a, b)
  over their collision shapes, J = nᵀ(J_pb − J_pa) at the closest points, n the unit
  normal from a to b; ``geometry`` is the pair's packed geometry, as a collision
  potential's (:attr:`~actionframes.collision.potential.CollisionPotential.geometry`).

Their error is the plain difference (a task whose ``error`` differs is evaluated in
Python). :func:`task_forms_kernel` computes the joint and momentum forms, each into its
rows; :func:`distance_forms_kernel` the distances (apart: the distance code is compiled
only into the ticks that have some).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import NDArray

from actionframes.collision.potential import potential_points_kernel
from actionframes.errors import ConfigurationError
from actionframes.model import _kernels as K

#: the kinds of form and their codes in the compiled call
FORM_CODES = {"joint": 0, "linear_momentum": 1, "angular_momentum": 2, "distance": 3}
JOINT, LINEAR_MOMENTUM, ANGULAR_MOMENTUM, DISTANCE = 0, 1, 2, 3


@dataclass(frozen=True)
class TaskForm:
    """What the compiled tick computes a task's x and J from.

    Args:
        kind: ``"joint"``, ``"linear_momentum"``, ``"angular_momentum"`` or ``"distance"``.
        dofs: for ``"joint"``, the dofs whose values are x (one per row).
        bodies: for the momenta, the bodies that count (indices); for ``"distance"``, the
            pair (a, b).
        rows: for the momenta, the selected components (0, 1, 2 for x, y, z), one per row.
        geometry: for ``"distance"``, the pair's packed geometry (ints, floats), as
            :attr:`~actionframes.collision.potential.CollisionPotential.geometry` packs it
            for that one pair.
    """

    kind: str
    dofs: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    bodies: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    rows: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    geometry: tuple[NDArray[np.int64], NDArray[np.float64]] | None = None

    def dim(self) -> int:
        """The number of rows."""
        if self.kind == "distance":
            return 1
        return int(self.dofs.size if self.kind == "joint" else self.rows.size)

    def ints(self) -> NDArray[np.int64]:
        """The form packed for :func:`task_forms_kernel`: the dofs (joint), or the number
        of rows, the rows, then the bodies (momenta)."""
        if self.kind == "joint":
            return np.asarray(self.dofs, dtype=np.int64)
        return np.concatenate([[self.rows.size], self.rows, self.bodies]).astype(np.int64)


def checked_form(form: object, name: str, task: object, dof: int, nbodies: int) -> TaskForm:
    """A task's :meth:`~actionframes.descriptors.task.Task.compiled_form`, checked against its robot and
    its dim, or a ConfigurationError naming the task."""
    where = f"Controller: task {name!r} ({type(task).__name__}): compiled_form"
    if not isinstance(form, TaskForm):
        raise ConfigurationError(f"{where} returned {type(form).__name__}, expected a TaskForm or None")
    if form.kind not in FORM_CODES:
        raise ConfigurationError(f"{where}: kind {form.kind!r} is not one of {', '.join(FORM_CODES)}")
    if form.kind == "distance" and (form.geometry is None or np.asarray(form.bodies).size != 2):
        raise ConfigurationError(f"{where}: a distance form needs its pair's two bodies and geometry")
    dim = getattr(task, "dim", None)
    if form.dim() != dim:
        raise ConfigurationError(f"{where} has {form.dim()} row(s); the task has {dim}")
    for what, values, bound in (("dofs", form.dofs, dof), ("bodies", form.bodies, nbodies), ("rows", form.rows, 3)):
        v = np.asarray(values)
        if v.size and (v.min() < 0 or v.max() >= bound):
            raise ConfigurationError(f"{where}: {what} must lie in [0, {bound}), got {v.tolist()}")
    return form


@njit(cache=True, nogil=True)
def task_forms_kernel(
    code, ints, off, row0, parent, jtype, dof, body_node, mass, inertia_local, axes, anchors, Rn, com_w, q, qd, x, J, W
):
    """Form k (``code[k]``, its ints ``ints[off[k]:off[k+1]]``, see :meth:`TaskForm.ints`)
    into x and J from row ``row0[k]``; W (3, n) is scratch; com_w (bodies, 3) the bodies'
    world COMs (needed by the momenta)."""
    n = q.shape[0]
    for k in range(code.shape[0]):
        f = ints[off[k] : off[k + 1]]
        r0 = row0[k]
        c = code[k]
        if c == JOINT:
            for i in range(f.shape[0]):
                d = f[i]
                x[r0 + i] = q[d]
                J[r0 + i] = 0.0
                J[r0 + i, d] = 1.0
            continue
        nr = f[0]
        rows, bodies = f[1 : 1 + nr], f[1 + nr :]
        W[:] = 0.0
        if c == LINEAR_MOMENTUM:
            K.com_jacobian(parent, jtype, dof, axes, anchors, body_node, mass, com_w, bodies, W)
            total = 0.0
            for kb in range(bodies.shape[0]):
                total += mass[bodies[kb]]
            for i in range(3):  # as Kinematics.linear_momentum_jacobian: J_c (÷ M), then × M
                for j in range(n):
                    W[i, j] = W[i, j] / total * total
        else:
            inertia_w = np.empty((body_node.shape[0], 3, 3))
            for kb in range(bodies.shape[0]):
                b = bodies[kb]
                Rb, Ib = Rn[body_node[b]], inertia_local[b]
                for r in range(3):  # R I Rᵀ
                    for t in range(3):
                        v = 0.0
                        for a in range(3):
                            for e in range(3):
                                v += Rb[r, a] * Ib[a, e] * Rb[t, e]
                        inertia_w[b, r, t] = v
            cm = K.mass_center(mass, com_w, bodies)
            K.angular_momentum_jacobian(
                parent, jtype, dof, axes, anchors, body_node, mass, com_w, inertia_w, bodies, cm, W
            )
        for i in range(nr):
            s = 0.0
            for j in range(n):
                J[r0 + i, j] = W[rows[i], j]
                s += W[rows[i], j] * qd[j]
            x[r0 + i] = s


@njit(cache=True, nogil=True)
def distance_forms_kernel(parent, jtype, dof, body_node, axes, anchors, Rn, pn, pairs, ints, ioff, floats, foff, x, J):
    """Distance form k (its pair's bodies ``pairs[k]`` (a, b), its geometry
    ``ints[ioff[k]:ioff[k + 1]]``, ``floats[foff[k]:foff[k + 1]]``) into x[k] and J[k]
    (k, n): as :class:`~actionframes.plugins.tasks.distance.DistanceTask` computes them."""
    n = axes.shape[0]
    dist, xa, xb, nrm = np.empty(1), np.empty((1, 3)), np.empty((1, 3)), np.empty((1, 3))
    points, forces, bodies = np.empty((4, 3)), np.empty((4, 3)), np.empty(4, dtype=np.int64)
    nodes, at, Jp = np.empty(2, dtype=np.int64), np.empty((2, 3)), np.empty((2, 3, n))
    for k in range(pairs.shape[0]):
        # the potential's distances with no pair costing (d_B = -inf), none culled (cutoff inf)
        potential_points_kernel(
            Rn,
            pn,
            ints[ioff[k] : ioff[k + 1]],
            floats[foff[k] : foff[k + 1]],
            dist,
            xa,
            xb,
            nrm,
            -np.inf,
            1.0,
            0.0,
            points,
            bodies,
            forces,
            np.inf,
        )
        nodes[0], nodes[1] = body_node[pairs[k, 0]], body_node[pairs[k, 1]]
        at[0], at[1] = xa[0], xb[0]
        Jp[:] = 0.0
        K.points_jacobians(parent, jtype, dof, axes, anchors, nodes, at, Jp)
        x[k] = dist[0]
        for j in range(n):
            J[k, j] = (
                nrm[0, 0] * (Jp[1, 0, j] - Jp[0, 0, j])
                + nrm[0, 1] * (Jp[1, 1, j] - Jp[0, 1, j])
                + nrm[0, 2] * (Jp[1, 2, j] - Jp[0, 2, j])
            )


__all__ = ["TaskForm", "FORM_CODES", "checked_form", "task_forms_kernel", "distance_forms_kernel"]
