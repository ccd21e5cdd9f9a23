r"""Whole-body solver: weighted, damped pseudo-inverse with null-space criteria (paper eq. 4–5).

Per control tick, with the stacked task Jacobian J (m × n_c, the controlled columns only),
the requested task motion Δx (m,) and the criteria's gradient ∂H/∂q::

    Δq = J# Δx − α Δt N W⁻¹ (∂H/∂q)ᵀ,   J# = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹,   N = E − J#J     (paper eq. 4–5)

computed as Δq = z + J#(Δx − J z) with z = −α Δt W⁻¹ (∂H/∂q)ᵀ (the same thing, without
forming N). Δq is a displacement for this tick [rad or m]; Δx is typically the task's
feedback error Δe toward the target of the next tick (times a gain ≤ 1), and α [1/s] the
rate at which the criteria are descended.

Beyond the paper, what a real controller needs:

- **Metric W** (diagonal). The paper chooses "elements proportional to the range of the
  joint"; here a joint with a larger range takes a larger share of the motion:
  W⁻¹_ii = r_i / r̄ (W_ii = r̄ / r_i), r_i = q_max,i − q_min,i (``UNBOUNDED_RANGE`` = 2π
  for joints without a finite range, as the criteria count them) and r̄ the mean range of
  the bounded, non-virtual controlled joints, so W is dimensionless with W⁻¹ averaging 1
  over the real joints. The floating base gets
  W = ``base_weights`` (translation [per m], rotation [per rad]; default 1, i.e. a metre
  of base motion costs like a radian of an average joint); its rotation has no limits and,
  in the controller, its three columns are the body-frame angular velocity (see
  :class:`~actionframes.model.kinematics.Kinematics`). Any entry can be overridden by
  joint name or glob pattern (``joint_weights={"base_*": 5.0, "r_elbow": 0.5}``).
- **Task weights and activation.** Each row r has a weight w_r > 0 and an activation
  a_r ∈ [0, 1]. With J̃ = diag(√w) J, A = J̃W⁻¹J̃ᵀ, S = diag(√a)::

      M  = S A S + diag((1 − a) ⊙ diag(A)) + λ² E
      J# = W⁻¹ J̃ᵀ S M⁻¹ S diag(√w)

  At a = 1 and λ = 0 this is the paper's J#; a row with a = 0 drops out exactly (its
  row and column of M decouple); in between the solution is continuous in a, and an
  isolated row achieves the fraction a·A_rr/(A_rr + λ²) of its request. Weights matter
  where tasks conflict or damping acts: the larger w_r, the less that row gives way.
- **Damping** (damped least squares): λ² E in M keeps Δq finite and bounded
  (|J#| ≤ 1/(2λ) per row for a singular J) when tasks are singular or conflicting.
  ``damping="adaptive"`` uses λ² = λ_max² (1 − (σ_min/ε)²) when the smallest singular
  value σ_min of the scaled Jacobian S J̃ W^{−½} drops below ε, and ``damping_min``²
  otherwise (one symmetric eigenvalue problem per tick, which about doubles the cost of a
  solve). M is factorised by Cholesky in a compiled kernel (a singular M, possible only
  with λ = 0, gets the smallest ridge that makes it factorisable); no pseudo-inverse by
  SVD. The optional N uses ``scipy.linalg.cho_factor``.
- **Joint position limits, approached smoothly.** A joint that is simply stopped at its
  limit (moved onto it and locked) makes its q̇ jump from v to 0 in one tick, and the
  joints that take over its share jump too: accelerations of v/Δt, ~1000 rad/s² at 1 kHz,
  far beyond what the actuators can produce. Instead, with d_i the distance of joint i
  to the limit it moves toward, less the margin m = ``limit_margin`` [rad or m]:

  1. *Weighting near the limits* (weighted least norm, after Chan & Dubey 1995). Inside a
     zone of width b = ``limit_zone`` [rad or m] before a limit, the metric of a joint
     moving toward it grows continuously, W_ii = W⁰_ii (1 + ((b − d_i)/d_i)²): nominal
     at the zone's edge (with zero slope), unbounded at d_i = 0, so the other joints take
     over its share progressively as it approaches. Moving away from the limit, the joint
     keeps the nominal W⁰_ii. The direction is that of the step itself (see 3), so the
     weighting holds no state.
  2. *Braking bound* (a velocity damper): the step toward a limit is at most a fixed
     fraction of the distance left, Δq_i ≤ min(1, kΔt)·max(q_max,i − m − q_i, 0) and
     Δq_i ≥ −min(1, kΔt)·max(q_i − q_min,i − m, 0), k = ``limit_rate`` [1/s]. A joint
     held on it decelerates exponentially (time constant 1/k, deceleration k·|q̇|)
     toward q_max − m instead of hitting it: its distance shrinks by the factor
     (1 − kΔt) per tick, so it never reaches the limit, let alone crosses it.
  3. *The step is the constrained minimiser*: Δq minimises the solver's objective,
     ½ ΔqᵀWΔq + αΔt (∂H/∂q)Δq plus the damped, activation-weighted squared task residual
     (whose unconstrained minimiser is the formula above), with the direction-dependent
     metric of 1 (a strictly convex, continuously differentiable piecewise quadratic),
     subject to the bounds of 2. A primal active-set method finds it: from Δq = 0 (or, with
     ``warm_start``, from the joints held at the end of the previous step held on their
     bounds: a guess, verified at the end against the optimality conditions and solved
     again from Δq = 0 when it does not meet them, so the step never depends on what was
     solved before; the final step is formed afresh from the final working set), step
     toward the minimiser of the current working set until a joint meets its bound (it
     is held there, W⁻¹_ii = 0, and the rest solved again: the lock of the plain scheme)
     or crosses 0 onto its other metric; once there, release a held joint that would move
     back inside. The minimiser is unique and continuous in q, J and Δx, so a joint
     meeting its bound changes no q̇ abruptly, whatever the order in which joints meet
     theirs. One solve when no joint is near a limit, one more per event (a joint
     changing metric, locked or released), at most ``MAX_ITERATIONS`` (then the feasible
     point reached so far is taken). The result is finally clipped against rounding:
     limits are never exceeded.

  ``limit_rate=None, limit_zone=0`` give the plain lock at the limit.
- **Joint speed limits**: the step is scaled uniformly (direction kept) so that
  |Δq_i| ≤ v_max,i Δt · ``speed_fraction``.
- **Acceleration bound** (``acceleration_limit`` a_max, optional): the bounds of item 3
  also hold each joint's step within a_max Δt² of the last one (q̇Δt, ``qd``) and within
  the speed limit, so however infeasible or conflicting the request, the commanded
  acceleration is at most a_max (the position bounds win where the two do not meet: a
  joint that must brake for its limit). The active set then starts from the point of
  the bounds nearest 0.
- **Strict priorities** (``levels``: the rows per level, highest first; Siciliano &
  Slotine 1991 with the metric W). Level k moves only in the null space of the levels
  above it: with P_k = N_k W⁻¹ (P_{−1} = W⁻¹) and J̃_k its scaled rows::

      Δq_k = P_{k−1} J̃_kᵀ (J̃_k P_{k−1} J̃_kᵀ + λ_k² E)⁻¹ (Δx̃_k − J̃_k Δq_{<k})
      N_k  = N_{k−1} − P_{k−1} J̃_kᵀ (J̃_k P_{k−1} J̃_kᵀ + λ_N² E)⁻¹ J̃_k N_{k−1},   N_{−1} = E

  (activation blending as above, within each level; weights act within a level). One
  level is eq. 4–5: Δq = J#Δx + N z. Each level has its own damping λ_k (the same
  number, or adaptive from its own projected J̃_k P_{k−1} J̃_kᵀ), so a singular or
  conflicting higher level cannot blow up a lower one; the projectors take the much
  smaller ``nullspace_damping`` λ_N, only near a singularity of the level: while its
  smallest singular value σ_min is at least ``NULLSPACE_ZONE`` λ_N they are exact, below
  it λ_N rises smoothly to its full value as σ_min → 0 (as the adaptive damping does), so
  a lower level leaks into a higher one only there, by the factor λ_N²/(σ² + λ_N²) along
  a singular value σ of the higher one (a damped projector, bounded for any J; the
  higher level's feedback takes the leak back the next tick). The criteria descend in
  the null space of all levels: N_last z.
  Joint limits: the top level is solved with the active set above (the criteria left
  out); the levels below and then the criteria step from its result by saturation
  (after Flacco, De Luca & Khatib's SNS): each goes as far as the first joint meeting
  its bound, that joint is kept still (projected out of N) for this and the lower
  levels, and the rest of the level's request solved again, at most ``MAX_ITERATIONS``
  saturations. The lower levels use the metric W⁻¹₀ min(f↑, f↓) of the limit weighting
  (whichever way they move) and never move the joints the top level holds. Speed
  limits scale the lower levels' part first and the top level's only when it alone
  exceeds them. Every step of a lower level lies in the null space of the levels above,
  so it changes their motion only by the leak.

The :class:`SolveResult` reports requested against achieved task motion (J·Δq), the
joints held on a bound, the speed scale, the damping used and, on request, N.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from numba import njit
from numpy.typing import ArrayLike, NDArray

from actionframes._jit.borrowed import borrowed
from actionframes.errors import ParameterError
from actionframes.model.robot import UNBOUNDED_RANGE
from actionframes.parameters import number, read_only, read_only_view

if TYPE_CHECKING:  # pragma: no cover
    from actionframes.model.robot import Robot


@dataclass(frozen=True, slots=True)
class SolveResult:
    """The outcome of one solver call.

    Attributes:
        dq: joint displacement of this tick (dof,) [rad or m]; zero on uncontrolled dofs.
        requested: the requested task motion Δx (m,) (before activation).
        achieved: the task motion the step produces to first order, J·dq (m,).
        activation: the activation of each row (m,).
        task_motion: the part J#Δx of dq (dof,) (before speed scaling), of the final
            solve (the joints held on a bound contribute their step to nullspace_motion).
        nullspace_motion: the rest of dq (dof,): N z and the held joints' steps.
        speed_scale: factor ≤ 1 applied to meet the joint speed limits (1: none needed).
        damping: the λ used [task units].
        locked: names of the joints held on a bound this tick: the braking bound before a
            position limit, or the limit itself (see the module docstring).
        iterations: number of solves (1, and one per joint that changed metric, was
            locked or was released) of the active set that gave the step (a warm start
            given up for a cold one is not counted).
        N: the null-space projector (dof, dof) of the final solve when asked for, else None.
        capped: the active set (or, below the top priority level, the saturation) was cut
            short at ``MAX_ITERATIONS``: the step is feasible but not the minimiser.
    """

    dq: NDArray[np.float64]
    requested: NDArray[np.float64]
    achieved: NDArray[np.float64]
    activation: NDArray[np.float64]
    task_motion: NDArray[np.float64]
    nullspace_motion: NDArray[np.float64]
    speed_scale: float
    damping: float
    locked: tuple[str, ...]
    iterations: int
    N: NDArray[np.float64] | None = None
    capped: bool = False

    @property
    def residual(self) -> NDArray[np.float64]:
        """achieved − requested·activation (m,): what the step misses of the (blended) request."""
        return self.achieved - self.requested * self.activation

    @property
    def tracking_ratio(self) -> float:
        """|achieved| / |requested·activation| (1 when everything requested is achieved;
        1.0 when nothing was requested)."""
        r = float(np.linalg.norm(self.requested * self.activation))
        return 1.0 if r == 0.0 else float(np.linalg.norm(self.achieved)) / r


class Solver:
    """Weighted, damped pseudo-inverse solver over the controlled dofs (see module docstring).

    Args:
        robot: the robot (its limits, speed limits and ``controlled`` mask are used).
        joint_weights: overrides of the metric W (diagonal, > 0) by joint name or glob
            pattern (``"base_*"``); larger means the joint moves less. Default
            W_ii = r̄ / r_i (range-proportional mobility).
        base_weights: (translation, rotation) W of floating-base dofs, [per m], [per rad].
        damping: λ ≥ 0 [task units] of damped least squares, or ``"adaptive"``.
        damping_max: λ_max for adaptive damping.
        damping_min: λ for adaptive damping away from singularities.
        singular_threshold: ε of adaptive damping (smallest singular value where damping starts).
        speed_fraction: fraction (0, 1] of the URDF speed limits that a step may use; None
            disables speed limiting.
        lock_limits: hold joints on their bounds and solve the rest again (True: the
            constrained minimiser) or only clip the step to the bounds (False).
        limit_rate: k > 0 [1/s] of the braking bound before the position limits: a step
            toward a limit covers at most the fraction min(1, kΔt) of the distance left,
            so a joint held on it decelerates with time constant 1/k. None: no braking,
            a joint runs into its limit and stops there in one tick. Default 10 (0.1 s;
            a joint braking from 1 rad/s decelerates at 10 rad/s²).
        limit_margin: m ≥ 0 [rad or m] kept free before each limit: joints brake toward
            q_max − m and q_min + m, and the weighting counts distances from there.
        limit_zone: b ≥ 0 [rad or m], the width of the zone before each limit in which
            a joint moving toward the limit gets a growing weight; 0: no weighting.
            Default 0.2 (≈ 11°).
        nullspace_damping: λ_N ≥ 0 [task units] of the null-space projectors between
            priority levels, near a level's singularities only (its smallest singular
            value below ``NULLSPACE_ZONE`` λ_N; exact projectors elsewhere): much smaller
            than the damping of the steps, so that a lower level leaks into a higher one
            only there, by the factor λ_N²/(σ² + λ_N²) along a singular value σ of the
            higher one. Default 1e-3.
        acceleration_limit: a_max > 0 [rad/s² or m/s²]: a step differs from the last one
            (``qd`` of :meth:`solve`) by at most a_max Δt² per joint, and the speed limits
            become bounds of the same active set (no uniform scaling needed), so the
            commanded acceleration stays bounded however infeasible the tasks are; only
            a joint braking for its position limit may exceed it. None (default): no bound.
        warm_start: start the active set of a step from the joints held at the end of the
            previous one (the same minimiser, found in fewer solves when the same joints
            stay on their bounds from tick to tick). It is only a guess: the end is checked
            against the optimality conditions (each held joint's multiplier of the right
            sign, each free joint within its bounds) and, failing them, or not converged
            within ``WARM_ITERATIONS`` solves, the step is solved again with none held; so
            a step is the same whatever the solver solved before. False: every step
            starts with none held. :meth:`reset` forgets it. With ``damping="adaptive"``
            every step starts cold whatever this says: the damping is computed from the
            working set, so a warm and a cold start could each end in a set that is optimal
            for its own damping.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        joint_weights: Mapping[str, float] | None = None,
        base_weights: tuple[float, float] = (1.0, 1.0),
        damping: float | str = 1e-2,
        damping_max: float = 0.1,
        damping_min: float = 1e-3,
        singular_threshold: float = 0.05,
        speed_fraction: float | None = 1.0,
        lock_limits: bool = True,
        limit_rate: float | None = 10.0,
        limit_margin: float = 0.0,
        limit_zone: float = 0.2,
        nullspace_damping: float = 1e-3,
        warm_start: bool = True,
        acceleration_limit: float | None = None,
    ):
        self.robot = robot
        if not np.any(robot.controlled):
            raise ParameterError(f"Solver: robot {robot.name!r} has no controlled dof")
        if isinstance(damping, str):
            if damping != "adaptive":
                raise ParameterError(f"Solver: damping must be a number >= 0 or 'adaptive', got {damping!r}")
            self.adaptive = True
            self.damping = float(damping_min)
        else:
            self.adaptive = False
            self.damping = number(damping, "damping", "Solver", low=0.0)
        self.damping_max = number(damping_max, "damping_max", "Solver", low=0.0)
        self.damping_min = number(damping_min, "damping_min", "Solver", low=0.0)
        self.singular_threshold = number(singular_threshold, "singular_threshold", "Solver", low=0.0)
        if speed_fraction is not None:
            speed_fraction = float(speed_fraction)
            if not 0 < speed_fraction <= 1:
                raise ParameterError(f"Solver: speed_fraction must be in (0, 1] or None, got {speed_fraction!r}")
        self.speed_fraction = speed_fraction
        self.lock_limits = bool(lock_limits)
        if limit_rate is not None:
            limit_rate = number(limit_rate, "limit_rate", "Solver", low=0.0)
            if limit_rate == 0:
                raise ParameterError("Solver: limit_rate must be > 0 [1/s] (or None for no braking), got 0")
        self.limit_rate = limit_rate
        self.limit_margin = number(limit_margin, "limit_margin", "Solver", low=0.0)
        self.limit_zone = number(limit_zone, "limit_zone", "Solver", low=0.0)
        self.nullspace_damping = number(nullspace_damping, "nullspace_damping", "Solver", low=0.0)
        if acceleration_limit is not None:
            acceleration_limit = number(
                acceleration_limit, "acceleration_limit", "Solver", low=0.0, open_low=True, unit="rad/s² or m/s²"
            )
        self.acceleration_limit = acceleration_limit
        bw = tuple(base_weights)
        if len(bw) != 2 or not all(math.isfinite(float(x)) and float(x) > 0 for x in bw):
            raise ParameterError(
                f"Solver: base_weights must be two numbers > 0 (translation, rotation), got {base_weights!r}"
            )
        self._overrides = joint_weights
        self._base_weights = (float(bw[0]), float(bw[1]))
        # adaptive damping depends on the working set, so two sets can each be optimal for their
        # own damping: only a cold start makes the step a function of this step's data alone
        self.warm_start = bool(warm_start) and not self.adaptive
        self._ones_cache: dict[int, NDArray[np.float64]] = {}
        self._metric(joint_weights, self._base_weights)  # check the overrides now
        self.rebuild()

    def rebuild(self) -> None:
        """Make the arrays that depend on the robot's dofs again (after objects were added
        to the robot; :meth:`solve` does it itself when it sees them)."""
        robot = self.robot
        self._dof = robot.dof
        self.cols = read_only(np.flatnonzero(robot.controlled).astype(np.int64))
        self._col_names = tuple(robot.joints[i].name for i in self.cols.tolist())
        self.W = read_only(self._metric(self._overrides, self._base_weights))
        self._Winv = read_only(1.0 / self.W[self.cols])
        v = robot.velocity_limits[self.cols]
        sf = self.speed_fraction
        self._vmax = None if sf is None else np.where(np.isfinite(v) & (v > 0), v * sf, np.inf)
        self._no_vmax = read_only(np.full(self.cols.size, np.inf))
        self._zeros_n = read_only(np.zeros(robot.dof))
        self._zeros_c = read_only(np.zeros(self.cols.size))
        self._last_dt = -1.0
        self._last_vmax_dt = self._no_vmax
        self.reset()

    def _metric(self, overrides: Mapping[str, float] | None, base: tuple[float, float]) -> NDArray[np.float64]:
        robot = self.robot
        r = robot.q_max - robot.q_min
        r = np.where(np.isfinite(r) & (r > 0), r, UNBOUNDED_RANGE)  # continuous joints
        real = [j.index for j in robot.joints if j.controlled and not j.virtual and math.isfinite(j.upper - j.lower)]
        rbar = float(np.mean(r[real])) if real else 1.0
        W = rbar / r
        for j in robot.joints:
            if j.virtual:
                W[j.index] = base[0] if j.type == "prismatic" else base[1]
        if overrides is not None:
            if not isinstance(overrides, Mapping):
                raise ParameterError(
                    f"Solver: joint_weights must map joint names (or patterns) to numbers, got {overrides!r}"
                )
            names = robot.joint_names
            for pattern, value in overrides.items():
                hits = [i for i, n in enumerate(names) if fnmatch.fnmatchcase(n, str(pattern))]
                if not hits:
                    from actionframes.errors import UnknownNameError

                    raise UnknownNameError("joint", pattern, names, where="parameter 'joint_weights' of Solver")
                w = float(value)
                if not math.isfinite(w) or w <= 0:
                    raise ParameterError(f"Solver: joint_weights[{pattern!r}] must be finite and > 0, got {value!r}")
                W[hits] = w
        return W

    @property
    def joint_weights(self) -> dict[str, float]:
        """The metric W per joint name (controlled dofs)."""
        return {self.robot.joints[i].name: float(self.W[i]) for i in self.cols}

    # ------------------------------------------------------------------------------------
    def solve(
        self,
        J: ArrayLike,
        dx: ArrayLike,
        *,
        q: ArrayLike,
        dt: float,
        gradient: ArrayLike | None = None,
        alpha: float = 1.0,
        task_weights: ArrayLike | None = None,
        activation: ArrayLike | None = None,
        levels: ArrayLike | None = None,
        qd: ArrayLike | None = None,
        nullspace: bool = False,
    ) -> SolveResult:
        """One step Δq.

        Args:
            J: stacked task Jacobian (m, dof) (all columns; uncontrolled ones are ignored).
            dx: requested task motion Δx (m,) for this tick [task units].
            q: current joint vector (dof,) (inside the limits).
            dt: tick length [s] (> 0), for the speed limits and the null-space rate.
            gradient: ∂H/∂q of the criteria (dof,), already weighted; None for none.
            alpha: null-space rate α [1/s] (the step is −α Δt N W⁻¹ ∂H/∂qᵀ).
            task_weights: per-row weights w_r > 0 (m,), default 1.
            activation: per-row activation a_r ∈ [0, 1] (m,), default 1.
            levels: the number of rows of each priority level, highest first (the rows
                of J are stacked level by level; the counts sum to m); None: one level.
            qd: the joint velocities of the last step (dof,) [rad/s or m/s], for
                ``acceleration_limit`` (None: at rest).
            nullspace: also return the projector N (dof, dof) (of all levels).
        """
        if self.robot.dof != self._dof:  # objects were added to the robot
            self.rebuild()
        n = self.robot.dof
        J = np.asarray(J, dtype=float)
        if J.ndim != 2 or J.shape[1] != n:
            raise ParameterError(f"Solver.solve: J must have shape (m, {n}), got {J.shape}")
        m = J.shape[0]
        dx = np.asarray(dx, dtype=float).reshape(-1)
        if dx.shape != (m,):
            raise ParameterError(f"Solver.solve: dx must have {m} elements, got {dx.shape}")
        dt = float(dt)
        if not dt > 0:
            raise ParameterError(f"Solver.solve: dt must be > 0, got {dt!r}")
        q = np.asarray(q, dtype=float)
        if activation is None:
            a = given_a = self._ones(m)
        else:  # clipped to [0, 1]; checked as given (an infinite activation is a caller's bug)
            given_a = np.asarray(activation, dtype=float).reshape(-1)
            a = np.clip(given_a, 0.0, 1.0)
        w = self._ones(m) if task_weights is None else np.asarray(task_weights, dtype=float).reshape(-1)
        if a.shape != (m,) or w.shape != (m,):
            raise ParameterError(f"Solver.solve: activation and task_weights must have {m} elements")
        if task_weights is not None and not np.all(w > 0):
            raise ParameterError(f"Solver.solve: task_weights must be > 0, got {w.tolist()}")
        if gradient is None or alpha == 0.0:
            g = self._zeros_n
            zs = 0.0
        else:
            g = np.asarray(gradient, dtype=float)
            if g.shape != (n,):
                raise ParameterError(f"Solver.solve: gradient must have shape ({n},), got {g.shape}")
            zs = -float(alpha) * dt
        if q.shape != (n,):
            raise ParameterError(f"Solver.solve: q must have shape ({n},), got {q.shape}")
        # every array read-only: one signature per kernel (see read_only_view)
        J, dx, g, q = read_only_view(J), read_only_view(dx), read_only_view(g), read_only_view(q)
        given_a, a, w = read_only_view(given_a), read_only_view(a), read_only_view(w)
        # one compiled call, then which one; zs = −α Δt: α only counts with a gradient
        if not (_inputs_fit(J, dx, g, q, given_a, w, zs, self._Winv, self.cols) and math.isfinite(zs)):
            for name, value in (
                ("J", J),
                ("dx", dx),
                ("gradient", g),
                ("q", q),
                ("activation", given_a),
                ("task_weights", w),
                ("alpha", np.float64(zs)),
            ):
                if not np.all(np.isfinite(value)):
                    raise ParameterError(f"Solver.solve: {name} must be finite, got non-finite entries")
            self._refuse_overflow(J, dx, g, w, zs)
        ends = None if levels is None else self._level_ends(levels, m)
        v = None
        if self.acceleration_limit is not None and qd is not None:
            v = np.asarray(qd, dtype=float)
            if v.shape != (n,) or not np.all(np.isfinite(v)):
                raise ParameterError(f"Solver.solve: qd must be {n} finite numbers, got shape {v.shape}")
        return self._checked_solve(J, dx, w, a, q, dt, g, zs, ends, v, nullspace)

    def _refuse_overflow(
        self, J: NDArray[np.float64], dx: NDArray[np.float64], g: NDArray[np.float64], w: NDArray[np.float64], zs: float
    ) -> None:
        """Raise the error naming the inputs whose products leave the range of floats (see
        :func:`_inputs_fit`)."""
        c = self.cols
        big = {
            "J": _largest(J[:, c]),
            "dx": _largest(dx),
            "gradient": _largest(g[c]),
            "task_weights": _largest(w),
            "alpha": abs(zs),
        }
        winv = float(np.max(self._Winv))
        for names, size in (
            (("J", "task_weights"), _gram_size(big["J"], big["task_weights"], winv, c.size)),
            (("dx", "task_weights"), _request_size(big["dx"], big["task_weights"])),
            (
                ("alpha", "gradient", "J", "task_weights"),
                _criteria_size(big["alpha"], big["gradient"], big["J"], big["task_weights"], winv, c.size),
            ),
        ):
            if not size <= PRODUCT_LIMIT:
                said = ", ".join(f"{n} (largest {big[n]:.3g})" for n in names if big[n] > 1.0) or names[0]
                raise ParameterError(
                    f"Solver.solve: the products of {said} exceed {PRODUCT_LIMIT:g}, beyond what "
                    f"the solve can represent: give the tasks (or criteria) other units or scale"
                )
        raise ParameterError("Solver.solve: the inputs' products exceed the range of floats")  # pragma: no cover

    def solve_prepared(
        self,
        J: NDArray[np.float64],
        dx: NDArray[np.float64],
        w: NDArray[np.float64] | None,
        a: NDArray[np.float64] | None,
        q: NDArray[np.float64],
        dt: float,
        gradient: NDArray[np.float64] | None,
        levels: list[int] | None,
        qd: NDArray[np.float64] | None,
    ) -> SolveResult:
        """:meth:`solve` (α = 1) of arguments its caller has made right: the controller's
        tick (J (m, dof), dx (m,), weights and activations (m,) in [0, 1] or None, q and
        qd of the robot's current dof, level row counts summing to m)."""
        if self.robot.dof != self._dof:  # objects were added to the robot
            self.rebuild()
        m = J.shape[0]
        g, zs = (self._zeros_n, 0.0) if gradient is None else (gradient, -dt)
        ends = None if levels is None else self._level_ends(levels, m)
        return self._checked_solve(
            J, dx, self._ones(m) if w is None else w, self._ones(m) if a is None else a, q, dt, g, zs, ends, qd, False
        )

    def tick_settings(self, dt: float, qd: NDArray[np.float64] | None) -> tuple[Any, float, Any, float]:
        """The kernels' inputs that depend on the tick (read-only, in this order): the speed limits times dt (n_c,), the
        braking factor min(1, kΔt), the last step q̇Δt (n_c,) and the acceleration bound
        times dt² (inf without one); q̇ is the last tick's (dof,) or None."""
        acc_dt2 = np.inf
        vprev_dt = self._zeros_c
        if self.acceleration_limit is not None:
            acc_dt2 = self.acceleration_limit * dt * dt
            if qd is not None:
                vprev_dt = read_only(qd[self.cols] * dt)
        brake = 1.0 if self.limit_rate is None else min(1.0, self.limit_rate * dt)
        return self._vmax_dt(dt), brake, vprev_dt, acc_dt2

    def _checked_solve(self, J, dx, w, a, q, dt, g, zs, ends, qd, nullspace) -> SolveResult:
        n, cols, m = self.robot.dof, self.cols, J.shape[0]
        # one signature per kernel (see read_only_view)
        J, dx, w, a = read_only_view(J), read_only_view(dx), read_only_view(w), read_only_view(a)
        q, g, warm = read_only_view(q), read_only_view(g), read_only_view(self._warm_side)
        ends = None if ends is None else read_only_view(ends)
        vmax_dt, brake, vprev_dt, acc_dt2 = self.tick_settings(dt, qd)
        N = None
        if ends is not None and ends.size > 1:
            return self._solve_levels(J, dx, w, a, q, dt, g, zs, ends, brake, nullspace, warm, vprev_dt, acc_dt2)
        else:
            (dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam, scale) = solve_kernel(
                J,
                dx,
                w,
                a,
                cols,
                q,
                self.robot.q_min,
                self.robot.q_max,
                g,
                zs,
                self._Winv,
                vmax_dt,
                self.damping,
                self.adaptive,
                self.damping_min,
                self.damping_max,
                self.singular_threshold,
                self.lock_limits,
                brake,
                self.limit_margin,
                self.limit_zone,
                warm,
                vprev_dt,
                acc_dt2,
            )
            self._remember(locked, side)
        if nullspace:
            nc = cols.size
            N = np.zeros((n, n))
            Nc = np.eye(nc)
            if m:
                Nc -= BW.T @ _spd_solve(M, B)  # E − J#J = E − W⁻¹Bᵀ M⁻¹ B
            N[np.ix_(cols, cols)] = Nc
        names = self._names_of(locked)
        return SolveResult(
            dq=dq,
            requested=dx,
            achieved=achieved,
            activation=a,
            task_motion=tm,
            nullspace_motion=nm,
            speed_scale=float(scale),
            damping=float(lam),
            locked=names,
            iterations=int(iterations),
            N=N,
            capped=bool(iterations >= MAX_ITERATIONS),
        )

    def _solve_levels(self, J, dx, w, a, q, dt, g, zs, ends, brake, nullspace, warm, vprev_dt, acc_dt2) -> SolveResult:
        """Two or more priority levels (see the module docstring and :func:`levels_kernel`)."""
        n, cols, robot = self.robot.dof, self.cols, self.robot
        (dq, tm, nm, achieved, locked, side, iterations, lam, scale, capped, Nc) = levels_kernel(
            J,
            ends,
            dx,
            w,
            a,
            cols,
            q,
            robot.q_min,
            robot.q_max,
            g,
            zs,
            self._Winv,
            self._no_vmax,
            self._vmax_dt(dt),
            self.damping,
            self.adaptive,
            self.damping_min,
            self.damping_max,
            self.singular_threshold,
            self.lock_limits,
            brake,
            self.limit_margin,
            self.limit_zone,
            warm,
            vprev_dt,
            acc_dt2,
            self.nullspace_damping,
            bool(nullspace),
        )
        self._remember(locked, side)
        N = None
        if nullspace:
            N = np.zeros((n, n))
            N[np.ix_(cols, cols)] = Nc
        return SolveResult(
            dq=dq,
            requested=dx,
            achieved=achieved,
            activation=a,
            task_motion=tm,
            nullspace_motion=nm,
            speed_scale=float(scale),
            damping=float(lam),
            locked=self._names_of(locked),
            iterations=int(iterations),
            N=N,
            capped=bool(capped),
        )

    def _remember(self, locked: NDArray[np.bool_], side: NDArray[np.int64]) -> None:
        """Keep the joints held at the end of this step as the next step's start (warm start)."""
        if self.warm_start:
            self._warm_side = side * locked  # int64: the side of each held joint, 0 elsewhere

    def _names_of(self, locked: NDArray[np.bool_]) -> tuple[str, ...]:
        """The names of the controlled joints flagged in ``locked`` (one per column)."""
        if not locked.any():
            return ()
        names = self._col_names
        return tuple(names[i] for i in np.flatnonzero(locked).tolist())

    @property
    def dof(self) -> int:
        """The robot's dof count its arrays were made for (:meth:`rebuild` when it differs)."""
        return self._dof

    @property
    def inverse_weights(self) -> NDArray[np.float64]:
        """W⁻¹ of the controlled dofs, 1 / W[cols], (n_c,), read-only."""
        return self._Winv

    @property
    def column_names(self) -> tuple[str, ...]:
        """The names of the controlled dofs, one per column of the solve (``cols``)."""
        return self._col_names

    @property
    def warm_side(self) -> NDArray[np.int64]:
        """The warm start: the side (−1 lower, +1 upper, 0 free) of each controlled dof held
        on a bound at the end of the last step, (n_c,) int; not to be changed in place. A
        compiled tick that solves with the same settings sets it from its own step's end."""
        return self._warm_side

    @warm_side.setter
    def warm_side(self, side: NDArray[np.int64]) -> None:
        self._warm_side = side

    def reset(self) -> None:
        """Forget the warm start (the joints held at the end of the last step)."""
        self._warm_side = np.zeros(self.cols.size, dtype=np.int64)

    @staticmethod
    def _level_ends(levels: ArrayLike, m: int) -> NDArray[np.int64]:
        """The row ends of the priority levels (empty levels dropped), checked against m."""
        try:
            counts = np.asarray(levels).reshape(-1)
            ok = counts.dtype.kind in "iu" or (counts.dtype.kind == "f" and np.all(counts == np.round(counts)))
        except (TypeError, ValueError):
            ok = False
        if not ok or np.any(counts < 0) or int(counts.sum()) != m:
            raise ParameterError(
                f"Solver.solve: levels must be row counts >= 0 (highest priority first) summing to "
                f"the {m} rows of J, got {levels!r}"
            )
        counts = counts[counts > 0].astype(np.int64)
        return np.cumsum(counts).astype(np.int64)

    def _ones(self, m: int) -> NDArray[np.float64]:
        o = self._ones_cache.get(m)
        if o is None:
            o = self._ones_cache.setdefault(m, read_only(np.ones(m)))
        return o

    def _vmax_dt(self, dt: float) -> NDArray[np.float64]:
        if self._vmax is None:
            return self._no_vmax
        if dt != self._last_dt:
            self._last_vmax_dt = read_only(self._vmax * dt)
            self._last_dt = dt
        return self._last_vmax_dt

    def __repr__(self) -> str:
        d = "adaptive" if self.adaptive else f"{self.damping:g}"
        return (
            f"Solver({self.cols.size} controlled dofs, damping={d}, speed_fraction={self.speed_fraction}, "
            f"limit_rate={self.limit_rate}, limit_zone={self.limit_zone:g})"
        )


@njit(cache=True, nogil=True)
def level_ends(act, priority, row):
    """The row ends of the priority levels among the active rows, highest first: a level
    per run of active tasks (act (tasks,) > 0) of one priority (priority (tasks,), the
    tasks sorted by it), task k having the rows row[k]:row[k + 1]. The compiled tick's and
    the Python code's one copy (``controller.level_sizes``)."""
    ends = np.empty(act.shape[0], dtype=np.int64)
    count = 0
    m = 0
    last = -1
    for k in range(act.shape[0]):
        if act[k] > 0.0:
            if count and priority[k] == last:
                count -= 1
            m += row[k + 1] - row[k]
            ends[count] = m
            count += 1
            last = priority[k]
    return ends[:count]


@njit(cache=True, nogil=True)
def squares_finite(J, dx, g):
    """Whether ΣJ² + Σdx² + Σg² of the rows J (m, dof), requests dx (m,) and gradient g
    (dof,) is finite: no NaN or inf anywhere and no entry beyond about 1e154 (its square
    would overflow). The tick's check of what it hands the solve, in one pass."""
    s = 0.0
    for i in range(J.shape[0]):
        s += dx[i] * dx[i]
        for j in range(J.shape[1]):
            s += J[i, j] * J[i, j]
    for j in range(g.shape[0]):
        s += g[j] * g[j]
    return math.isfinite(s)


@njit(cache=True, nogil=True)
def _finite(v):
    for x in v:
        if not math.isfinite(x):
            return False
    return True


#: Largest size of the products the solve forms (of B W⁻¹ Bᵀ, of the weighted request, of
#: the criteria's step through the tasks): below the largest float (1.8e308) with room for
#: the sums and the factorisation.
PRODUCT_LIMIT = 1e300


@njit(cache=True, nogil=True)
def _largest(v):
    """max |v| over a vector or matrix (0 when empty)."""
    t = 0.0
    for x in v.ravel():
        t = max(t, abs(x))
    return t


@njit(cache=True, nogil=True)
def _gram_size(jmax, wmax, winv, nc):
    """A bound of the entries of B W⁻¹ Bᵀ."""
    return jmax * jmax * wmax * winv * nc


@njit(cache=True, nogil=True)
def _request_size(dxmax, wmax):
    """A bound of the weighted request √w Δx."""
    return dxmax * np.sqrt(wmax)


@njit(cache=True, nogil=True)
def _criteria_size(zs, gmax, jmax, wmax, winv, nc):
    """A bound of B z, z = zs W⁻¹ ∂H/∂qᵀ."""
    return zs * winv * gmax * jmax * np.sqrt(wmax) * nc


@njit(cache=True, nogil=True)
def _inputs_fit(J, dx, g, q, a, w, zs, Winv, cols):
    """Whether every entry of :meth:`Solver.solve`'s arrays is finite and the products the
    solve forms of them stay below ``PRODUCT_LIMIT``, in one call (from Python, a check per
    array cost more than the solve)."""
    jmax = 0.0
    for r in range(J.shape[0]):
        if not _finite(J[r]):
            return False
        for j in cols:
            jmax = max(jmax, abs(J[r, j]))
    if not (_finite(dx) and _finite(g) and _finite(q) and _finite(a) and _finite(w)):
        return False
    wmax = _largest(w)
    gmax = 0.0
    winv = 0.0
    for k in range(cols.shape[0]):
        gmax = max(gmax, abs(g[cols[k]]))
        winv = max(winv, Winv[k])
    nc = cols.shape[0]
    return (
        _gram_size(jmax, wmax, winv, nc) <= PRODUCT_LIMIT
        and _request_size(_largest(dx), wmax) <= PRODUCT_LIMIT
        and _criteria_size(abs(zs), gmax, jmax, wmax, winv, nc) <= PRODUCT_LIMIT
    )


@njit(cache=True, nogil=True)
def _cholesky(M, L):
    """L Lᵀ = M for symmetric positive definite M (lower triangle read); False if not PD."""
    m = M.shape[0]
    for j in range(m):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, m):
            t = M[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(cache=True, nogil=True)
def _cho_solve(L, b, x):
    """Solve L Lᵀ x = b."""
    m = L.shape[0]
    for i in range(m):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(m - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, m):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]


@njit(cache=True, nogil=True)
def _cho_solve2(L, b1, b2, x1, x2):
    """:func:`_cho_solve` of two right-hand sides in one pass, each with the same
    operations in the same order: two independent chains of dependent steps take about
    the time of one."""
    m = L.shape[0]
    for i in range(m):
        t1, t2 = b1[i], b2[i]
        for k in range(i):
            t1 -= L[i, k] * x1[k]
            t2 -= L[i, k] * x2[k]
        x1[i] = t1 / L[i, i]
        x2[i] = t2 / L[i, i]
    for i in range(m - 1, -1, -1):
        t1, t2 = x1[i], x2[i]
        for k in range(i + 1, m):
            t1 -= L[k, i] * x1[k]
            t2 -= L[k, i] * x2[k]
        x1[i] = t1 / L[i, i]
        x2[i] = t2 / L[i, i]


#: Most solves of one step (the active-set iterations); a step that needs more (many joints
#: on their bounds in a badly conflicting request) ends at a feasible point short of it.
MAX_ITERATIONS = 48
#: Most solves a warm-started active set gets before it is given up for a cold start (the
#: joints held from tick to tick of a smooth motion converge in one to three).
WARM_ITERATIONS = 16
#: Condition of M beyond which a warm start's minimiser is not trusted to equal a cold
#: start's (the rounding of their different paths, magnified by it, would differ).
CONDITION_LIMIT = 1e8
#: Restarts of a cold start that stopped short of the optimality conditions, each from
#: the end of the one before.
REPAIRS = 2
#: The null-space projectors between priority levels are damped only where a level's
#: smallest singular value σ is below this many λ_N (``nullspace_damping``), rising to λ_N
#: as σ → 0; elsewhere they are exact. A damped projector lets a lower level through by
#: λ_N²/(σ² + λ_N²) of what the level above blocks, and a lower level pressing against it
#: (an unreachable reach) blocks a lot: with λ_N everywhere the feet of the humanoid held
#: at priority 0 moved by up to 4 mm under such a reach (docs/cold_start.md).
NULLSPACE_ZONE = 10.0


@njit(cache=True, nogil=True)
def _set_mobility(Mb, BW, B, Winv, j, value):
    """Winv[j] = value, with B W⁻¹ Bᵀ (Mb) and the column j of BW = B W⁻¹ updated."""
    delta = value - Winv[j]
    if delta == 0.0:
        return
    Winv[j] = value
    m = B.shape[0]
    for r in range(m):
        BW[r, j] = B[r, j] * value
        br = delta * B[r, j]
        for c in range(r + 1):
            t = br * B[c, j]
            Mb[r, c] += t
            if c != r:
                Mb[c, r] += t


@njit(cache=True, nogil=True)
def _bounds(cols, q, qmin, qmax, g, zs, Winv0, brake, margin, zone, vprev_dt, acc_dt2, vmax_dt, z0, lo, hi, fup, fdn):
    """The per-joint data of the active-set method (see the module docstring) into z0,
    lo, hi, fup, fdn (n_c each): the null-space step of the nominal metric z0, the
    braking bounds lo, hi of the step and the metric factors fup, fdn (W⁰_j/W_j) of joint
    j moving up and down.

    With a finite ``acc_dt2`` = a_max Δt², the bounds also keep the step within a_max Δt²
    of the last step ``vprev_dt`` (q̇ Δt) and within the speed limit ``vmax_dt``; where
    that box and the position bounds do not meet, the position bounds win."""
    for j in range(cols.shape[0]):
        c = cols[j]
        z0[j] = zs * Winv0[j] * g[c]  # z = z0·f on piece f
        fup[j] = fdn[j] = 1.0  # the metric factor of joint j moving up, and moving down
        dl = max(q[c] - qmin[c] - margin, 0.0)  # distances to the limits, less the margin
        du = max(qmax[c] - q[c] - margin, 0.0)
        if du < zone:
            e = zone - du
            fup[j] = du * du / (du * du + e * e)  # = 1 / (1 + ((b − d)/d)²)
        if dl < zone:
            e = zone - dl
            fdn[j] = dl * dl / (dl * dl + e * e)
        # the braking bound, never beyond the limit itself
        lo[j] = max(-brake * dl, min(qmin[c] - q[c], 0.0))
        hi[j] = min(brake * du, max(qmax[c] - q[c], 0.0))
        if acc_dt2 < np.inf:
            alo = max(vprev_dt[j] - acc_dt2, -vmax_dt[j])
            ahi = min(vprev_dt[j] + acc_dt2, vmax_dt[j])
            if alo > ahi:  # slower than the last step allows: the speed limit wins
                alo = ahi = min(max(vprev_dt[j], -vmax_dt[j]), vmax_dt[j])
            if ahi < lo[j]:  # the nearest step the position bounds allow
                hi[j] = lo[j]
            elif alo > hi[j]:
                lo[j] = hi[j]
            else:
                lo[j] = max(lo[j], alo)
                hi[j] = min(hi[j], ahi)


@njit(cache=True, nogil=True)
def _finish(x, dq, t_part, lo, hi, vmax_dt, J, cols, n):
    """The final step: x clipped to its bounds (rounding) and scaled to the speed limits,
    on all n dofs; returns (dq (n,), task part (n,), null-space part (n,), achieved J·dq
    (m,), speed scale)."""
    nc = x.shape[0]
    m = J.shape[0]
    # hard limits (rounding) and speed limits
    worst = 0.0
    for j in range(nc):
        x[j] = min(max(x[j], lo[j]), hi[j])
        r = abs(x[j]) / vmax_dt[j]
        if r > worst:
            worst = r
    scale = 1.0
    if worst > 1.0:
        scale = 1.0 / worst
    dq_full = np.zeros(n)
    tm = np.zeros(n)
    nm = np.zeros(n)
    for j in range(nc):
        c = cols[j]
        dq_full[c] = x[j] * scale
        tm[c] = t_part[j]
        nm[c] = dq[j] - t_part[j]
    achieved = np.zeros(m)
    for r in range(m):
        t = 0.0
        for j in range(nc):
            t += J[r, j] * dq_full[cols[j]]
        achieved[r] = t
    return dq_full, tm, nm, achieved, scale


@njit(cache=True, nogil=True)
def _advance(x, dq, locked, side, fcur, fup, fdn, lo, hi, z, z0, Winv0, lock, neww):
    """One step of the active-set method from the feasible x toward the minimiser dq of
    the current working set: as far as the first free joint meeting its bound (it is then
    held there) or crossing 0 onto its other metric piece (it changes piece).

    Returns False when dq was reached (x is unchanged: the caller takes dq), True when
    stopped short (x moved; ``neww[j]`` holds the new mobility W⁻¹ of each joint whose
    piece or hold changed, −1 elsewhere; ``z`` holds a held joint's fixed step)."""
    nc = x.shape[0]
    alpha = 1.0
    for j in range(nc):
        neww[j] = -1.0
        if locked[j]:
            continue
        p = dq[j] - x[j]
        if p > 0.0:
            if x[j] >= 0.0:
                if fcur[j] != fup[j]:  # on 0, with the other piece: change it first
                    alpha = 0.0
                elif lock and dq[j] > hi[j] + 1e-15:
                    alpha = min(alpha, (hi[j] - x[j]) / p)
            elif fup[j] != fdn[j] and dq[j] > 0.0:
                alpha = min(alpha, -x[j] / p)
            elif lock and dq[j] > hi[j] + 1e-15:
                alpha = min(alpha, (hi[j] - x[j]) / p)
        elif p < 0.0:
            if x[j] <= 0.0:
                if fcur[j] != fdn[j]:
                    alpha = 0.0
                elif lock and dq[j] < lo[j] - 1e-15:
                    alpha = min(alpha, (lo[j] - x[j]) / p)
            elif fup[j] != fdn[j] and dq[j] < 0.0:
                alpha = min(alpha, -x[j] / p)
            elif lock and dq[j] < lo[j] - 1e-15:
                alpha = min(alpha, (lo[j] - x[j]) / p)
    alpha = max(alpha, 0.0)
    if alpha >= 1.0:
        return False
    for j in range(nc):  # step, then put the joints that stopped it on their bound or piece
        if locked[j]:
            continue
        p = dq[j] - x[j]
        xj = x[j] + alpha * p
        tol = 1e-12 * (abs(x[j]) + abs(p))
        if p > 0.0:
            if lock and dq[j] > hi[j] and xj >= hi[j] - tol:  # onto the bound, then held
                xj = hi[j]
                locked[j] = True
                side[j] = 1
                z[j] = xj
                neww[j] = 0.0
            elif x[j] <= 0.0 and xj >= -tol and fcur[j] != fup[j]:  # on 0: the piece above
                xj = 0.0
                fcur[j] = fup[j]
                z[j] = z0[j] * fup[j]
                if fup[j] == 0.0:  # on its (margin-reduced) limit: held there
                    locked[j] = True
                    side[j] = 1
                neww[j] = Winv0[j] * fup[j]
        elif p < 0.0:
            if lock and dq[j] < lo[j] and xj <= lo[j] + tol:
                xj = lo[j]
                locked[j] = True
                side[j] = -1
                z[j] = xj
                neww[j] = 0.0
            elif x[j] >= 0.0 and xj <= tol and fcur[j] != fdn[j]:
                xj = 0.0
                fcur[j] = fdn[j]
                z[j] = z0[j] * fdn[j]
                if fdn[j] == 0.0:
                    locked[j] = True
                    side[j] = -1
                neww[j] = Winv0[j] * fdn[j]
        x[j] = min(max(xj, lo[j]), hi[j])
    return True


#: A held joint is released when its gradient points inside by more than this fraction
#: of the gradient's size (below it, rounding).
RELEASE_TOLERANCE = 1e-9


@njit(cache=True, nogil=True)
def _pull(x, j, fup, fdn, Winv0, zs, g, cols, u):
    """∂F/∂x_j of held joint j and the size of the terms it sums (for a relative test);
    ``u[j]`` is the tasks' pull on it (see :func:`_release`)."""
    t = u[j]
    G = -zs * g[cols[j]] - t  # ∂F/∂x_j
    size = abs(zs * g[cols[j]]) + abs(t)
    if x[j] != 0.0:
        f = fup[j] if x[j] > 0.0 else fdn[j]
        wd = x[j] / (Winv0[j] * f)
        G += wd
        size += abs(wd)
    return G, size


@njit(cache=True, nogil=True)
def _optimal(x, locked, side, fup, fdn, lo, hi, Winv0, zs, g, cols, u):
    """Whether x, the minimiser of its working set, satisfies the optimality conditions of
    the bounded problem: every free joint within its bounds, every held joint's gradient
    pointing outward (its multiplier of the right sign, to ``RELEASE_TOLERANCE``)."""
    for j in range(x.shape[0]):
        if locked[j]:
            G, size = _pull(x, j, fup, fdn, Winv0, zs, g, cols, u)
            if size > 0.0 and G * side[j] > RELEASE_TOLERANCE * size:
                return False
        elif not lo[j] - 1e-15 <= x[j] <= hi[j] + 1e-15:
            return False
    return True


@njit(cache=True, nogil=True)
def _release(x, locked, side, fcur, fup, fdn, z, z0, Winv0, zs, g, cols, u, frozen):
    """At the minimiser of the working set: release the held joint whose gradient points
    inside the most (relative to the gradient's size), ``u[j]`` being the tasks' pull on
    held joint j (the motion they would give it per unit of mobility); a ``frozen`` joint
    (released twice already this step: rounding makes it cycle) stays held. Returns its index
    (its piece ``fcur`` and null-space step ``z`` set; its mobility is W⁻¹₀·fcur) or −1:
    x is the minimiser."""
    nc = x.shape[0]
    best = RELEASE_TOLERANCE
    k = -1
    for j in range(nc):
        if not locked[j] or frozen[j]:
            continue
        G, size = _pull(x, j, fup, fdn, Winv0, zs, g, cols, u)
        if size > 0.0 and G * side[j] > best * size:
            best = G * side[j] / size
            k = j
    if k < 0:
        return -1
    locked[k] = False
    if x[k] == 0.0:  # held on its limit: it moves away from it
        f = fdn[k] if side[k] > 0 else fup[k]
    else:  # the piece of the side of 0 it is on (a bound may lie on either side with an acceleration limit)
        f = fup[k] if x[k] > 0.0 else fdn[k]
    fcur[k] = f
    z[k] = z0[k] * f
    return k


@njit(cache=True, nogil=True)
def _gram(BW, B, Mb):
    """Mb = BW Bᵀ (m, m), formed afresh (exactly symmetric)."""
    m, nc = B.shape
    for r in range(m):
        for c in range(r + 1):
            t = 0.0
            for j in range(nc):
                t += BW[r, j] * B[c, j]
            Mb[r, c] = t
            Mb[c, r] = t


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract", "nsz"})
def _working_solve(Mb, M, L, B, BW, a, diagA, dxt, z, lam, adaptive, lam_min, lam_max, eps, bz, y1, y2, t_part, dq):
    """The minimiser dq (n_c,) of the current working set (held joints: mobility 0 in BW and
    Mb = B W⁻¹ Bᵀ, their step in z) and its task part t_part; returns the λ used and whether
    M was singular or nearly so (a ridge made it factorisable, or its condition, estimated
    from the factor's diagonal, exceeds ``CONDITION_LIMIT``: the minimiser is then not
    unique, or not determined beyond the rounding of the way it was reached)."""
    m, nc = B.shape
    for r in range(m):
        for c in range(m):
            M[r, c] = Mb[r, c]
        M[r, r] += (1.0 - a[r]) * diagA[r]
    if adaptive and m > 0:
        lam = _adaptive_damping(M, lam_min, lam_max, eps)
    for r in range(m):
        M[r, r] += lam * lam
    singular = False
    if m > 0:
        singular = _factorise(M, L)
        lmin, lmax = np.inf, 0.0
        for r in range(m):
            lmin = min(lmin, L[r, r])
            lmax = max(lmax, L[r, r])
        singular = singular or not lmax * lmax <= CONDITION_LIMIT * lmin * lmin
        for r in range(m):
            t = 0.0
            for j in range(nc):
                t += B[r, j] * z[j]
            bz[r] = t
        _cho_solve2(L, dxt, bz, y1, y2)
    else:
        y1[:] = 0.0
        y2[:] = 0.0
    for j in range(nc):
        t1 = 0.0
        t2 = 0.0
        for r in range(m):
            t1 += BW[r, j] * y1[r]
            t2 += BW[r, j] * y2[r]
        t_part[j] = t1
        dq[j] = t1 + z[j] - t2
    return lam, singular


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract", "nsz"})
def solve_kernel(
    Jfull,
    dx,
    w,
    a,
    cols,
    q,
    qmin,
    qmax,
    g,
    zs,
    Winv0,
    vmax_dt,
    lam,
    adaptive,
    lam_min,
    lam_max,
    eps,
    lock,
    brake,
    margin,
    zone,
    warm,
    vprev_dt,
    acc_dt2,
):
    """The solver's numerics (see the module docstring) on the controlled columns ``cols``.

    ``brake`` = min(1, kΔt) of the braking bound (1: the bound is the limit itself),
    ``margin`` and ``zone`` as ``limit_margin`` and ``limit_zone``.

    The step x minimises the strictly convex, piecewise quadratic

        F(x) = Σ_j ½ W_j(sign x_j) x_j² − zs g_j x_j + ½ (Bx − Δx̃)ᵀ D⁻¹ (Bx − Δx̃)

    (W_j(±) the metric of joint j moving up or down, B = diag(√(w a)) J, D the diagonal of
    damping and activation, see the module docstring) subject to lo ≤ x ≤ hi, by a primal
    active-set method: from x = 0 (feasible), solve for the minimiser with the joints of
    the working set held on their bounds and the others on the quadratic piece of their
    direction; step toward it until a free joint meets a bound (it joins the working set)
    or crosses 0 onto its other piece (it changes metric); once the minimiser is reached,
    release the held joint whose gradient points inside the most, if any. F falls at every
    step, so the result is the constrained minimiser, unique, and continuous in the data:
    it does not depend on the order in which joints meet their bounds.

    A warm start (``warm``: the side of each joint held at the end of the previous step, 0
    for the free ones) is only a guess: its active set gets ``WARM_ITERATIONS`` solves to
    converge and its end is verified against the optimality conditions (:func:`_optimal`)
    and for uniqueness (M not singular); when either fails, the step is solved again from
    a cold start. A cold start that stops
    short of them (a joint released and held again by rounding, or the cap) is restarted
    from its own end, up to ``REPAIRS`` times. The final step is formed afresh from the
    final working set (:func:`_active_set`), so it depends on that set alone: the same
    step whatever came before, at the cost of one verification when the guess was right.

    Returns (dq, J#Δx, N z (all (n,), of the last solve, before speed scaling), achieved
    J·dq (m,), locked (n_c,), the final M, W⁻¹-scaled B (as BW) and B (for N),
    iterations (of the solve that gave the step), λ, speed scale)."""
    warmed = False
    if lock:
        for j in range(cols.shape[0]):
            warmed = warmed or warm[j] != 0
    if warmed:
        (dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam_used, scale, verified) = _active_set(
            Jfull,
            dx,
            w,
            a,
            cols,
            q,
            qmin,
            qmax,
            g,
            zs,
            Winv0,
            vmax_dt,
            lam,
            adaptive,
            lam_min,
            lam_max,
            eps,
            lock,
            brake,
            margin,
            zone,
            warm,
            vprev_dt,
            acc_dt2,
            WARM_ITERATIONS,
        )
        if verified == 2:
            return dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam_used, scale
    (dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam_used, scale, verified) = _active_set(
        Jfull,
        dx,
        w,
        a,
        cols,
        q,
        qmin,
        qmax,
        g,
        zs,
        Winv0,
        vmax_dt,
        lam,
        adaptive,
        lam_min,
        lam_max,
        eps,
        lock,
        brake,
        margin,
        zone,
        np.zeros(cols.shape[0], dtype=np.int64),
        vprev_dt,
        acc_dt2,
        MAX_ITERATIONS,
    )
    if verified > 0 or not lock:
        return dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam_used, scale
    # the cold start stopped short (a joint released and held again by rounding, or the cap):
    # its end is a guess as good as any, and a function of this step's data alone
    start = side * locked
    for _ in range(REPAIRS):
        (dq2, tm2, nm2, achieved2, locked2, side2, M2, BW2, B2, iterations2, lam2, scale2, verified2) = _active_set(
            Jfull,
            dx,
            w,
            a,
            cols,
            q,
            qmin,
            qmax,
            g,
            zs,
            Winv0,
            vmax_dt,
            lam,
            adaptive,
            lam_min,
            lam_max,
            eps,
            lock,
            brake,
            margin,
            zone,
            start,
            vprev_dt,
            acc_dt2,
            WARM_ITERATIONS,
        )
        if verified2 > 0:
            return dq2, tm2, nm2, achieved2, locked2, side2, M2, BW2, B2, iterations2, lam2, scale2
        start = side2 * locked2
    return dq, tm, nm, achieved, locked, side, M, BW, B, iterations, lam_used, scale


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract", "nsz"})
def _active_set(
    Jfull,
    dx,
    w,
    a,
    cols,
    q,
    qmin,
    qmax,
    g,
    zs,
    Winv0,
    vmax_dt,
    lam,
    adaptive,
    lam_min,
    lam_max,
    eps,
    lock,
    brake,
    margin,
    zone,
    warm,
    vprev_dt,
    acc_dt2,
    max_iterations,
):
    """:func:`solve_kernel`'s active-set method from the working set ``warm`` (the side of
    each joint that starts held, 0: free), at most ``max_iterations`` solves. Returns what
    :func:`solve_kernel` does and what is verified of its end: 0 not optimal (not
    converged within the solves, or failing :func:`_optimal`), 1 optimal but M singular
    (the minimiser not unique), 2 the unique minimiser."""
    m = Jfull.shape[0]
    n = Jfull.shape[1]
    nc = cols.shape[0]
    # one allocation: M, BW and B (returned) are views of it; the scratch is its borrowed
    # rest (not reference counted: see actionframes._jit.borrowed), and so are the aliases the
    # loops below use
    block = np.empty(3 * m * nc + 3 * m * m + 5 * m + 13 * nc)
    M_out = block[: m * m].reshape((m, m))
    BW_out = block[m * m : m * m + m * nc].reshape((m, nc))
    B_out = block[m * m + m * nc : m * m + 2 * m * nc].reshape((m, nc))
    M, BW, B = borrowed(M_out), borrowed(BW_out), borrowed(B_out)
    rest = borrowed(block)[m * m + 2 * m * nc :]
    J, rest = rest[: m * nc].reshape((m, nc)), rest[m * nc :]
    Mb, L, rest = rest[: m * m].reshape((m, m)), rest[m * m : 2 * m * m].reshape((m, m)), rest[2 * m * m :]
    dxt, diagA, y1, y2, bz = rest[:m], rest[m : 2 * m], rest[2 * m : 3 * m], rest[3 * m : 4 * m], rest[4 * m : 5 * m]
    rest = rest[5 * m :]
    Winv, z, fcur, x, dq = (
        rest[:nc],
        rest[nc : 2 * nc],
        rest[2 * nc : 3 * nc],
        rest[3 * nc : 4 * nc],
        rest[4 * nc : 5 * nc],
    )
    t_part, neww, u = rest[5 * nc : 6 * nc], rest[6 * nc : 7 * nc], rest[7 * nc : 8 * nc]
    z0, lo, hi = rest[8 * nc : 9 * nc], rest[9 * nc : 10 * nc], rest[10 * nc : 11 * nc]
    fup, fdn = rest[11 * nc : 12 * nc], rest[12 * nc : 13 * nc]
    for r in range(m):
        for j in range(nc):
            J[r, j] = Jfull[r, cols[j]]
    Winv[:] = Winv0
    _bounds(cols, q, qmin, qmax, g, zs, Winv0, brake, margin, zone, vprev_dt, acc_dt2, vmax_dt, z0, lo, hi, fup, fdn)
    z[:] = z0
    fcur[:] = 1.0  # the piece each free joint is on
    # diagA: of the nominal metric (activation blending does not change with the weighting)
    for r in range(m):
        sw = np.sqrt(w[r])
        s = sw * np.sqrt(a[r])
        dxt[r] = s * dx[r]
        t = 0.0
        for j in range(nc):
            B[r, j] = s * J[r, j]
            t += J[r, j] * J[r, j] * Winv0[j]
        diagA[r] = w[r] * t
    # B W⁻¹ Bᵀ (Mb), kept up to date by rank-one changes as joints change metric, are held or released
    for r in range(m):
        for j in range(nc):
            BW[r, j] = B[r, j] * Winv[j]
    _gram(BW, B, Mb)
    # x: the current (feasible) step; dq: the minimiser of the current working set and
    # pieces; neww: the new mobility W⁻¹ of the joints an advance changed (−1: unchanged);
    # u: the tasks' pull on each held joint
    x[:] = 0.0
    u[:] = 0.0
    locked = np.zeros(nc, dtype=np.bool_)
    side = np.zeros(nc, dtype=np.int64)  # of a held joint: +1 on its upper bound, −1 on its lower
    releases = np.zeros(nc, dtype=np.int64)
    frozen = np.zeros(nc, dtype=np.bool_)
    updated = False  # whether Mb was changed by rank-one updates
    for j in range(nc):  # a feasible start: 0, or the nearest bound when they exclude it
        x[j] = min(max(0.0, lo[j]), hi[j])
        if x[j] != 0.0:
            fcur[j] = fup[j] if x[j] > 0.0 else fdn[j]
            z[j] = z0[j] * fcur[j]
            _set_mobility(Mb, BW, B, Winv, j, Winv0[j] * fcur[j])
            updated = True
    if lock:  # warm start: the joints held at the end of the previous step start held
        for j in range(nc):
            if warm[j] != 0:
                x[j] = hi[j] if warm[j] > 0 else lo[j]
                locked[j] = True
                side[j] = warm[j]
                fcur[j] = fup[j] if x[j] > 0.0 or (x[j] == 0.0 and warm[j] > 0) else fdn[j]
                z[j] = x[j]
                _set_mobility(Mb, BW, B, Winv, j, 0.0)
                updated = True
    iterations = 0
    verified = False
    singular = False
    lam_used = lam
    at_minimiser = False  # x is the minimiser of the final working set
    while True:
        iterations += 1
        lam_used, singular = _working_solve(
            Mb, M, L, B, BW, a, diagA, dxt, z, lam, adaptive, lam_min, lam_max, eps, bz, y1, y2, t_part, dq
        )
        if _advance(x, dq, locked, side, fcur, fup, fdn, lo, hi, z, z0, Winv0, lock, neww):
            for j in range(nc):
                if neww[j] >= 0.0:
                    _set_mobility(Mb, BW, B, Winv, j, neww[j])
                    updated = True
            if iterations >= max_iterations:
                break
            continue
        for j in range(nc):
            x[j] = dq[j]
        at_minimiser = True
        if iterations >= max_iterations:
            break
        for j in range(nc):
            if locked[j]:
                t = 0.0
                for r in range(m):
                    t += B[r, j] * (y1[r] - y2[r])
                u[j] = t
        k = _release(x, locked, side, fcur, fup, fdn, z, z0, Winv0, zs, g, cols, u, frozen)
        if k < 0:
            verified = _optimal(x, locked, side, fup, fdn, lo, hi, Winv0, zs, g, cols, u)
            break
        at_minimiser = False
        releases[k] += 1
        frozen[k] = releases[k] >= 2
        _set_mobility(Mb, BW, B, Winv, k, Winv0[k] * fcur[k])
        updated = True
    if at_minimiser and m > 0:
        # the minimiser of the final working set once more, from B W⁻¹ Bᵀ formed afresh: the
        # rank-one updates leave rounding that depends on the path (the order in which joints
        # were held and released), which a nearly singular M (no damping, joints held) would
        # turn into differences far above it; and a free joint on 0 takes the nominal metric
        # whichever piece it came from; so the step depends on the final set alone
        for j in range(nc):
            if not locked[j]:
                f = fup[j] if x[j] > 0.0 else fdn[j] if x[j] < 0.0 else 1.0
                if Winv[j] != Winv0[j] * f:
                    fcur[j] = f
                    z[j] = z0[j] * f
                    Winv[j] = Winv0[j] * f
                    for r in range(m):
                        BW[r, j] = B[r, j] * Winv[j]
                    updated = True
    if updated and at_minimiser and m > 0:
        _gram(BW, B, Mb)
        lam_used, singular = _working_solve(
            Mb, M, L, B, BW, a, diagA, dxt, z, lam, adaptive, lam_min, lam_max, eps, bz, y1, y2, t_part, dq
        )
        for j in range(nc):
            x[j] = dq[j]
    # a singular M (no damping, more task rows than free joints) has many minimisers: which
    # one the ridge picks depends on the set's path, so only a cold start's is the step
    optimal = 0 if not verified else 1 if singular else 2
    dq_full, tm, nm, achieved, scale = _finish(x, dq, t_part, lo, hi, vmax_dt, J, cols, n)
    return dq_full, tm, nm, achieved, locked, side, M_out, BW_out, B_out, iterations, lam_used, scale, optimal


@njit(cache=True, nogil=True)
def _adaptive_damping(M, lam_min, lam_max, eps):
    """λ for M = B W⁻¹ Bᵀ (m ≥ 1 rows): lam_min while its smallest singular value
    σ_min = √λ_min(M) is at least eps, rising smoothly to √(lam_min² + lam_max²) as σ_min → 0."""
    if eps == 0.0:
        return lam_min
    # σ_min > eps exactly when M − eps² I is positive definite: a Cholesky factorisation
    # says so in a fraction of the eigenvalues' time, and away from singularities it does
    m = M.shape[0]
    S = M.copy()
    for r in range(m):
        S[r, r] -= eps * eps
    if _cholesky(S, np.empty((m, m))):
        return lam_min
    smin = np.sqrt(max(np.linalg.eigvalsh(M)[0], 0.0))
    if smin >= eps:
        return lam_min
    return np.sqrt(lam_min * lam_min + lam_max * lam_max * (1.0 - (smin / eps) ** 2))


@njit(cache=True, nogil=True)
def _factorise(M, L):
    """L Lᵀ = M for symmetric positive semidefinite M; a singular M gets the smallest
    ridge (in steps of 100) that makes it factorisable (M is changed accordingly).
    Returns whether it needed one."""
    if _cholesky(M, L):
        return False
    mk = M.shape[0]
    tr = 0.0
    for r in range(mk):
        tr += M[r, r]
    ridge = 1e-12 * max(tr / mk, 1e-12)
    while ridge < 1e300:  # a non-finite M never factorises: NaN out rather than loop
        for r in range(mk):
            M[r, r] += ridge
        if _cholesky(M, L):
            return True
        ridge *= 100.0
    L[:, :] = np.nan
    return True


@njit(cache=True, nogil=True)
def _speed_first(x0, x, vmax_dt):
    """The step x0 + s (x − x0) with the largest s ≤ 1 that keeps |step_j| ≤ vmax_dt[j]
    (x0 the top level's part, itself scaled down when it alone exceeds them: both steps
    lie inside the bounds, so every point between them does too). Returns (step, the
    overall factor: s, or the top level's own scale when that is smaller)."""
    nc = x.shape[0]
    top = 0.0
    for j in range(nc):
        top = max(top, abs(x0[j]) / vmax_dt[j])
    f0 = 1.0 if top <= 1.0 else 1.0 / top
    s = 1.0
    for j in range(nc):
        a = x0[j] * f0
        d = x[j] - a
        if a + d > vmax_dt[j] and d > 0.0:
            s = min(s, (vmax_dt[j] - a) / d)
        elif a + d < -vmax_dt[j] and d < 0.0:
            s = min(s, (-vmax_dt[j] - a) / d)
    s = max(s, 0.0)
    out = np.empty(nc)
    for j in range(nc):
        a = x0[j] * f0
        out[j] = a + s * (x[j] - a)
    return out, min(f0, s)


@njit(cache=True, nogil=True)
def _times(B, N, identity, out):
    """out = B N (B (m, n), N (n, n)); a copy of B while N is still the identity."""
    if identity:
        out[:, :] = B
    elif B.shape[0]:
        out[:, :] = np.dot(B, N)  # BLAS: the products with N are most of a level's cost


@njit(cache=True, nogil=True)
def _project_out(N, Winv, v):
    """Keep joint v still in the motions N allows: N ← N − N e_v e_vᵀ N / N_vv, which is
    N − P e_v e_vᵀ N / (e_vᵀ P e_v) with P = N W⁻¹ (W⁻¹_v cancels). False, N unchanged,
    when N leaves the joint no freedom (N_vv ≤ 1e-6) or it has no mobility."""
    nc = N.shape[0]
    if N[v, v] <= 1e-6 or Winv[v] <= 0.0:
        return False
    row = N[v].copy()
    d = N[v, v]
    for i in range(nc):
        f = N[i, v] / d
        if f != 0.0:
            for j in range(nc):
                N[i, j] -= f * row[j]
    return True


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract", "nsz"})
def _lower_levels_kernel(
    Jfull,
    ends,
    dx,
    w,
    a,
    cols,
    x0,
    zs,
    g,
    Winv0,
    fup,
    fdn,
    lo,
    hi,
    lam0,
    adaptive,
    lam_min,
    lam_max,
    eps,
    lam_n,
    max_sat,
    want_n,
):
    """The levels below the top one, in the null space of the levels above, keeping the
    braking bounds lo ≤ x ≤ hi by saturation (after Flacco, De Luca & Khatib 2012's SNS).

    From the top level's feasible step x0 (n_c,), with the metric W⁻¹_j = W⁻¹₀_j·min(fup_j,
    fdn_j), N₀ the projector of the top level (rows 0:ends[0]) and P = N W⁻¹, level k (rows
    ends[k−1]:ends[k]) takes

        δ = P B_kᵀ (B_k P B_kᵀ + diag((1 − a) ⊙ diag A) + λ_k² E)⁻¹ (Δx̃_k − B_k x)

    (joints on a bound that δ would push further out, such as those the top level holds,
    are first kept still, all at once, and δ solved again; one it holds while
    braking toward rest may so move back inside its bounds) as far as the first joint
    meeting its bound (x += s δ, s ≤ 1); that joint is then kept
    still for this and the lower levels (N ← N with e_j projected out) and the rest of the
    level's request solved again, until δ fits (s = 1), the joint has no freedom left in N
    or ``max_sat`` saturations were spent. Then N_k = N − P B_kᵀ M_N⁻¹ B_k N (λ_N of
    ``lam_n`` where the level's smallest singular value is below ``NULLSPACE_ZONE``·λ_N,
    0 elsewhere; after the last level only for the criteria or when ``want_n``). The
    criteria's step N_last z (z = zs W⁻¹ ∂H/∂qᵀ) comes last, the same way.
    Every step is in the null space of the levels above, so they keep their solution.

    Returns (x (n_c,), task part of the lower levels (n_c,), null-space part (n_c,),
    N_last (n_c, n_c), saturations, the largest λ_k)."""
    nc = cols.shape[0]
    nl = ends.shape[0]
    Winv = np.empty(nc)
    for j in range(nc):  # a joint the top level holds may still move back inside its bounds
        Winv[j] = Winv0[j] * min(fup[j], fdn[j])
    N = np.zeros((nc, nc))
    for i in range(nc):
        N[i, i] = 1.0
    x = x0.copy()
    low_t = np.zeros(nc)
    low_z = np.zeros(nc)
    identity = True  # N is still E
    sats = 0
    lam_used = 0.0
    r0 = 0
    for k in range(nl + 1):
        last = k == nl  # the criteria's level
        r1 = ends[k] if not last else r0
        mk = r1 - r0
        B = np.empty((mk, nc))
        dxt = np.empty(mk)
        diagA = np.empty(mk)
        for r in range(mk):
            s = np.sqrt(w[r0 + r] * a[r0 + r])
            dxt[r] = s * dx[r0 + r]
            t = 0.0
            for j in range(nc):
                jj = Jfull[r0 + r, cols[j]]
                B[r, j] = s * jj
                t += jj * jj * Winv0[j]
            diagA[r] = w[r0 + r] * t
        L = np.empty((mk, mk))
        LN = np.empty((mk, mk))
        BP = np.empty((mk, nc))  # B P = (B N) W⁻¹, P = N W⁻¹
        BN = np.empty((mk, nc))
        while True:
            delta = np.zeros(nc)
            if last:
                if zs == 0.0:
                    break
                wg = np.empty(nc)
                for j in range(nc):
                    wg[j] = Winv[j] * g[cols[j]]
                delta = zs * np.dot(N, wg)
            else:
                _times(B, N, identity, BN)
                for r in range(mk):
                    for j in range(nc):
                        BP[r, j] = BN[r, j] * Winv[j]
                M = np.dot(BP, B.T) if mk else np.empty((0, 0))
                for r in range(mk):
                    for c in range(r):  # exactly symmetric, as the factorisation expects
                        M[r, c] = M[c, r]
                    M[r, r] += (1.0 - a[r0 + r]) * diagA[r]
                lam = lam0
                if adaptive and mk > 0:
                    lam = _adaptive_damping(M, lam_min, lam_max, eps)
                if k > 0:
                    lam_used = max(lam_used, lam)
                MN = M.copy()
                lam_k = _adaptive_damping(M, 0.0, lam_n, NULLSPACE_ZONE * lam_n) if mk else 0.0
                for r in range(mk):
                    M[r, r] += lam * lam
                    MN[r, r] += lam_k * lam_k
                _factorise(M, L)
                _factorise(MN, LN)
                if k == 0:  # the top level: only its projector (its step is x0)
                    break
                res = np.empty(mk)
                for r in range(mk):
                    t = 0.0
                    for j in range(nc):
                        t += B[r, j] * x[j]
                    res[r] = dxt[r] - t
                y = np.empty(mk)
                _cho_solve(L, res, y)
                for j in range(nc):
                    t = 0.0
                    for r in range(mk):
                        t += BP[r, j] * y[r]
                    delta[j] = t
            # joints on a bound that δ pushes outward are kept still, all at once, and δ solved again
            pushed = False
            for j in range(nc):
                if (delta[j] > 1e-300 and x[j] >= hi[j]) or (delta[j] < -1e-300 and x[j] <= lo[j]):
                    if _project_out(N, Winv, j):
                        pushed = True
                        identity = False
            if pushed:
                continue
            # as far as the bounds allow
            s = 1.0
            jmin = -1
            for j in range(nc):
                if delta[j] > 1e-300 and x[j] + delta[j] > hi[j]:
                    sj = max(hi[j] - x[j], 0.0) / delta[j]
                    if sj < s:
                        s, jmin = sj, j
                elif delta[j] < -1e-300 and x[j] + delta[j] < lo[j]:
                    sj = min(lo[j] - x[j], 0.0) / delta[j]
                    if sj < s:
                        s, jmin = sj, j
            for j in range(nc):
                x[j] = min(max(x[j] + s * delta[j], lo[j]), hi[j])
                if last:
                    low_z[j] += s * delta[j]
                else:
                    low_t[j] += s * delta[j]
            if jmin < 0 or sats >= max_sat:  # the whole step fitted, or no saturation left
                break
            if not _project_out(N, Winv, jmin):
                break
            identity = False
            sats += 1
        if not last and mk > 0 and (k + 1 < nl or zs != 0.0 or want_n):  # N_k = N − P B_kᵀ M_N⁻¹ B_k N
            _times(B, N, identity, BN)  # (N may have changed by saturations)
            for r in range(mk):
                for j in range(nc):
                    BP[r, j] = BN[r, j] * Winv[j]
            X = np.empty((mk, nc))
            col = np.empty(mk)
            sol = np.empty(mk)
            for j in range(nc):
                for r in range(mk):
                    col[r] = BN[r, j]
                _cho_solve(LN, col, sol)
                for r in range(mk):
                    X[r, j] = sol[r]
            N -= np.dot(BP.T, X)
            identity = False
        r0 = r1
    return x, low_t, low_z, N, sats, lam_used


def _spd_solve(M: NDArray[np.float64], rhs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Solve M y = rhs for symmetric positive (semi)definite M by Cholesky; a singular M
    (λ = 0 at a singularity) gets the smallest ridge that makes it factorisable."""
    try:
        c = scipy.linalg.cho_factor(M, lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        ridge = 1e-12 * max(float(np.trace(M)) / max(M.shape[0], 1), 1e-12)
        while True:
            if not ridge < 1e300:  # a non-finite M never factorises
                return np.full_like(np.asarray(rhs, dtype=float), np.nan)
            try:
                c = scipy.linalg.cho_factor(M + ridge * np.eye(M.shape[0]), lower=True, check_finite=False)
                break
            except np.linalg.LinAlgError:
                ridge *= 100.0
    return scipy.linalg.cho_solve(c, rhs, check_finite=False)


@njit(cache=True, nogil=True)
def levels_kernel(
    J,
    ends,
    dx,
    w,
    a,
    cols,
    q,
    qmin,
    qmax,
    g,
    zs,
    Winv0,
    no_vmax,
    vmax_dt,
    lam,
    adaptive,
    lam_min,
    lam_max,
    eps,
    lock,
    brake,
    margin,
    zone,
    warm,
    vprev_dt,
    acc_dt2,
    lam_n,
    want_n,
):
    """Two or more priority levels (rows up to ends[0], ends[1], ...; see the module
    docstring): the top level by the active-set kernel (without the criteria, without speed
    limits), the others and the criteria in its null space by saturation, then the speed
    limits, lower levels first. Returns (dq, J#Δx, N z (n,), achieved J·dq (m,), the top
    level's locked joints and their sides (n_c,), iterations, λ, speed scale, whether an
    iteration cap was hit, and N on the controlled columns (n_c, n_c) when ``want_n``)."""
    n = q.shape[0]
    e0 = ends[0]
    (dq0, tm0, _nm0, _ach0, locked, side, _M, _BW, _B, it0, lam0, _s) = solve_kernel(
        J[:e0],
        dx[:e0],
        w[:e0],
        a[:e0],
        cols,
        q,
        qmin,
        qmax,
        np.zeros(n),
        0.0,
        Winv0,
        no_vmax.copy(),
        lam,
        adaptive,
        lam_min,
        lam_max,
        eps,
        lock,
        brake,
        margin,
        zone,
        warm,
        vprev_dt,
        acc_dt2,
    )
    nc = cols.shape[0]
    _z0, lo, hi, fup, fdn = np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc)
    _bounds(cols, q, qmin, qmax, g, zs, Winv0, brake, margin, zone, vprev_dt, acc_dt2, vmax_dt, _z0, lo, hi, fup, fdn)
    blo, bhi = lo, hi
    if not lock:  # clipped at the end instead
        lo, hi = np.full_like(lo, -np.inf), np.full_like(hi, np.inf)
    x0 = dq0[cols]
    x, low_t, _low_z, Nc, sats, lam1 = _lower_levels_kernel(
        J,
        ends,
        dx,
        w,
        a,
        cols,
        x0,
        zs,
        g,
        Winv0,
        fup,
        fdn,
        lo,
        hi,
        lam,
        adaptive,
        lam_min,
        lam_max,
        eps,
        lam_n,
        MAX_ITERATIONS,
        want_n,
    )
    xs, scale = _speed_first(x0, x, vmax_dt)  # the lower levels and the criteria give way first
    if not lock:
        for j in range(xs.shape[0]):
            xs[j] = min(max(xs[j], blo[j]), bhi[j])
    dq = np.zeros(n)
    tm = np.zeros(n)
    for k in range(cols.shape[0]):
        dq[cols[k]] = xs[k]
        tm[cols[k]] = tm0[cols[k]] + low_t[k]
    nm = dq - tm
    achieved = J @ dq
    capped = it0 >= MAX_ITERATIONS or sats >= MAX_ITERATIONS
    for j in range(cols.shape[0]):  # the warm start holds the top level's joints
        if not locked[j]:
            side[j] = 0
    return dq, tm, nm, achieved, locked, side, it0 + sats, max(lam0, lam1), scale, capped, Nc


__all__ = ["Solver", "SolveResult"]
