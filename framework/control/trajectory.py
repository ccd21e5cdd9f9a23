r"""Target trajectories: how a task's commanded target moves toward its goal over time.

The controller keeps, per task, a *goal* (what the user asked for) and a *commanded
target* x_c(t) that a generator moves toward the goal tick by tick; each tick the
task's feedback error is Δe = error(x_c(t + Δt), x(q)). Generators interpolate in the
task's own coordinates, component by component; a goal of an angle component
(``periodic``) is first moved by 2πk next to the commanded target, so every generator
reaches it the short way.

Generators (all :class:`TargetGenerator`):

- :class:`Step`: the target jumps to the goal (the solver's gain, damping and speed
  limits shape the motion).
- :class:`LinearAttractor`: the paper's "linear attractor system on the target values"
  (§4): first-order dynamics ẋ_c = (x* − x_c)/τ, integrated exactly over each tick,
  x_c ← x* + (x_c − x*)·e^(−Δt/τ) (for Δt ≪ τ this is x_c + (x* − x_c)·Δt/τ). It never
  overshoots; after 3τ it has covered 95 % of the way.
- :class:`MinimumJerk`: the fifth-order polynomial of Flash and Hogan from the current
  state to the goal in a given duration (continuous velocity and acceleration when it
  starts from rest; a new goal while moving keeps position and velocity, and the
  target never leaves the span of its position and goal by more than ``overshoot``).
- :class:`JerkLimited`: time-optimal profiles under velocity, acceleration and jerk
  limits per component, from ``ruckig`` (one single-target profile per goal, started
  from the current position, velocity and acceleration, optionally stretched to a
  minimum duration; ruckig's intermediate waypoints need its cloud service in the free
  version, so a sequence of goals is a chain of such profiles). A new goal while moving
  keeps position, velocity and acceleration within the limits, so the target passes the
  span of its position and goal at most by its braking distance, about v²/(2 a_max) +
  v a_max/(2 j_max) per component.
- :class:`Approach`: a minimum-jerk move whose duration follows from its length and a
  peak acceleration per component (the scenario's default for a target that would jump).
- :class:`Schedule`: keyframes — (time, target) or (target, duration) — fed one after
  the other to any of the above.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.errors import ParameterError
from actionframes.parameters import number


def _vec(value: ArrayLike, name: str, dim: int | None = None) -> NDArray[np.float64]:
    try:
        a = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be numeric, got {value!r}") from exc
    if dim is not None and a.shape != (dim,):
        raise ParameterError(f"{name} must have {dim} element(s), got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be finite, got {a.tolist()}")
    return a


#: Longest duration [s] of a move (the minimum-jerk coefficients divide by T⁵, which overflows near 1e61).
MAX_DURATION = 1e6


def _seconds(value: float, param: str, owner: str) -> float:
    """A finite number of seconds in [0, MAX_DURATION]."""
    return number(value, param, owner, low=0.0, high=MAX_DURATION, unit="s")


def _duration(value: float | None, param: str, owner: str) -> float | None:
    """None, or a finite number of seconds in [0, MAX_DURATION]."""
    return None if value is None else _seconds(value, param, owner)


class TargetGenerator(ABC):
    """Moves a commanded target toward a goal. ``reset`` before the first ``step``.

    Attributes:
        value: the commanded target x_c (dim,) [task units].
        velocity: its rate (dim,) [task units/s].
        goal: the goal x* (dim,).
    """

    dim: int = 0

    def __init__(self) -> None:
        self.value = np.zeros(0)
        self.velocity = np.zeros(0)
        self.goal = np.zeros(0)
        #: components that are angles (bool (dim,), or None): a goal of such a component is
        #: taken as its equivalent (± 2πk) nearest the commanded target, so it is reached
        #: the short way. The controller sets it from the task's error function.
        self.periodic: NDArray[np.bool_] | None = None

    def reset(self, value: ArrayLike, velocity: ArrayLike | None = None) -> None:
        """Start at ``value`` (usually the task's current value), at rest unless ``velocity``
        is given; the goal is the start until :meth:`set_goal`."""
        self.value = _vec(value, f"{type(self).__name__}: start value")
        self.dim = self.value.size
        self.velocity = np.zeros(self.dim) if velocity is None else _vec(velocity, "velocity", self.dim)
        self.goal = self.value.copy()
        self._reset()

    def _reset(self) -> None:  # noqa: B027 - an optional hook, empty by default
        """Subclass hook after :meth:`reset`."""

    def set_goal(self, goal: ArrayLike, duration: float | None = None) -> None:
        """Move toward ``goal`` from the current state; ``duration`` [s] where the
        generator takes one (see each class)."""
        if not self.dim:
            raise ParameterError(f"{type(self).__name__}: reset() it before setting a goal")
        self.goal = self._nearest(_vec(goal, f"{type(self).__name__}: goal", self.dim))
        self._set_goal(_duration(duration, "duration", type(self).__name__))

    def _nearest(self, goal: NDArray[np.float64]) -> NDArray[np.float64]:
        """The goal with its angle components moved by 2πk next to the commanded target."""
        p = self.periodic
        if p is None or not np.any(p):
            return goal
        d = goal - self.value
        return np.where(p, self.value + (d + math.pi) % (2 * math.pi) - math.pi, goal)

    @abstractmethod
    def _set_goal(self, duration: float | None) -> None:
        """Start moving toward ``self.goal``."""

    @abstractmethod
    def step(self, dt: float) -> NDArray[np.float64]:
        """Advance by ``dt`` [s]; returns the new commanded target (dim,)."""

    @property
    def done(self) -> bool:
        """True when the commanded target has reached the goal (to 1e-9)."""
        return bool(np.all(np.abs(self.value - self.goal) <= 1e-9))

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class Step(TargetGenerator):
    """The commanded target is the goal at once."""

    def _set_goal(self, duration: float | None) -> None:
        pass

    def _reset(self) -> None:
        self._rest = np.zeros(self.dim)
        self._rest.flags.writeable = False

    def step(self, dt: float) -> NDArray[np.float64]:
        self.value = self.goal  # goals are fresh arrays: sharing is safe
        self.velocity = self._rest
        return self.value


class LinearAttractor(TargetGenerator):
    """First-order attractor on the target values (paper §4): ẋ_c = (x* − x_c)/τ.

    Each tick x_c ← x* + (x_c − x*)·e^(−Δt/τ), the exact solution over the tick (for
    Δt ≪ τ the Euler step x_c + (x* − x_c)·Δt/τ). Its velocity follows from the state, so
    a start velocity given to ``reset`` is ignored.

    Args:
        tau: time constant τ [s] (> 0). ``set_goal(goal, duration)`` with a duration
            sets τ = duration/3 for that goal (95 % of the way in ``duration``).
    """

    def __init__(self, tau: float = 0.3):
        t = _duration(tau, "tau", "LinearAttractor")
        if not t:
            raise ParameterError(f"LinearAttractor: tau must be > 0 [s], got {tau!r}")
        self.tau = t
        self._tau = t
        super().__init__()

    def _set_goal(self, duration: float | None) -> None:
        self._tau = self.tau if not duration else duration / 3.0

    @property
    def velocity(self) -> NDArray[np.float64]:
        """(x* − x_c)/τ: a first-order system's rate follows from its state [task units/s]."""
        return (self.goal - self.value) / self._tau

    @velocity.setter
    def velocity(self, value: ArrayLike) -> None:
        pass  # determined by the state: an initial velocity cannot be imposed

    def step(self, dt: float) -> NDArray[np.float64]:
        self.value = self.goal + (self.value - self.goal) * math.exp(-float(dt) / self._tau)
        return self.value

    def __repr__(self) -> str:
        return f"LinearAttractor(tau={self.tau:g})"


def _quintic(x0, v0, a0, x1, T):
    """Coefficients (6 arrays) of x(t) = Σ c_k t^k with x(0) = x0, ẋ(0) = v0, ẍ(0) = a0,
    x(T) = x1, ẋ(T) = ẍ(T) = 0."""
    d = x1 - x0 - v0 * T - 0.5 * a0 * T * T
    dv = -v0 - a0 * T
    da = -a0
    c3 = (10 * d - 4 * dv * T + 0.5 * da * T * T) / T**3
    c4 = (-15 * d + 7 * dv * T - da * T * T) / T**4
    c5 = (6 * d - 3 * dv * T + 0.5 * da * T * T) / T**5
    return (np.array(x0, dtype=float), np.array(v0, dtype=float), 0.5 * np.asarray(a0, dtype=float), c3, c4, c5)


def _poly(c, t):
    """Value, rate and second rate of the quintic ``c`` at t (arrays or scalars)."""
    c0, c1, c2, c3, c4, c5 = c
    x = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    v = c1 + t * (2 * c2 + t * (3 * c3 + t * (4 * c4 + t * 5 * c5)))
    a = 2 * c2 + t * (6 * c3 + t * (12 * c4 + t * 20 * c5))
    return x, v, a


class MinimumJerk(TargetGenerator):
    """Fifth-order polynomial (Flash & Hogan) to the goal at rest, in ``duration`` seconds.

    From rest it is the classic minimum-jerk move, which never leaves the segment between
    start and goal. A new goal while moving keeps the position and the velocity of the
    commanded target (the acceleration restarts from 0) and **never runs away**: the
    quintic from (x_c, ẋ_c, 0) is taken when it stays within the span of x_c and the goal
    widened by ``overshoot``; otherwise (moving away from the goal, or too fast toward a
    near goal) the component first brakes, ẋ = ẋ_c (1 − t/T_b)² for T_b = min(3b/|ẋ_c|, T/2)
    (it covers ẋ_c T_b / 3 ≤ b), then moves to the goal from rest by a minimum-jerk
    segment in the rest of the time. Either way every component stays within
    [min(x_c, x*) − b, max(x_c, x*) + b], b = ``overshoot``.

    Args:
        duration: default duration [s] (> 0) of a move; ``set_goal`` may give another.
        overshoot: b ≥ 0 [task units], how far a re-goaled target may pass the span of
            its position and its goal (the price of keeping its velocity). Default 0.01.
    """

    def __init__(self, duration: float = 1.0, overshoot: float = 0.01):
        super().__init__()
        d = _duration(duration, "duration", "MinimumJerk")
        if not d:
            raise ParameterError(f"MinimumJerk: duration must be > 0 [s], got {duration!r}")
        self.duration = d
        self.overshoot = number(overshoot, "overshoot", "MinimumJerk", low=0.0)
        self._segments: list | None = None  # per component: [(t0, t1, coefficients), ...]
        self._t = 0.0
        self._T = d
        self._acc: NDArray[np.float64] | None = None

    def _reset(self) -> None:
        self._segments = None
        self._acc = np.zeros(self.dim)

    def _set_goal(self, duration: float | None) -> None:
        T = self.duration if duration is None else duration
        x0, v0 = self.value.copy(), np.array(self.velocity, dtype=float)
        self._t = 0.0
        self._T = T
        if T <= 0:
            self._segments = None
            self.value, self.velocity, self._acc = self.goal.copy(), np.zeros(self.dim), np.zeros(self.dim)
            return
        b = self.overshoot
        probe = np.linspace(0.0, T, 65)
        segments = []
        for i in range(self.dim):
            x1 = self.goal[i]
            c = _quintic(x0[i], v0[i], 0.0, x1, T)
            path = _poly(c, probe)[0]
            lo, hi = min(x0[i], x1) - b, max(x0[i], x1) + b
            if v0[i] == 0.0 or (path.min() >= lo and path.max() <= hi):
                segments.append([(0.0, T, c)])
                continue
            Tb = min(3.0 * b / abs(v0[i]), 0.5 * T)  # brake: ẋ = v0 (1 − t/T_b)², a cubic
            xs = x0[i] + v0[i] * Tb / 3.0
            brake = (
                np.float64(x0[i]),
                np.float64(v0[i]),
                np.float64(-v0[i] / Tb),
                np.float64(v0[i] / (3 * Tb * Tb)),
                np.float64(0.0),
                np.float64(0.0),
            )
            segments.append([(0.0, Tb, brake), (Tb, T, _quintic(xs, 0.0, 0.0, x1, T - Tb))])
        self._segments = segments

    def step(self, dt: float) -> NDArray[np.float64]:
        if self._segments is None:
            self.value = self.goal.copy()
            return self.value
        self._t = min(self._t + float(dt), self._T)
        t = self._t
        x, v, a = np.empty(self.dim), np.empty(self.dim), np.empty(self.dim)
        for i, segs in enumerate(self._segments):
            t0, _t1, c = next((s for s in segs if t <= s[1]), segs[-1])
            x[i], v[i], a[i] = _poly(c, t - t0)
        self.value, self.velocity, self._acc = x, v, a
        if t >= self._T:
            self.value = self.goal.copy()
            self.velocity = np.zeros(self.dim)
            self._acc = np.zeros(self.dim)
            self._segments = None
        return self.value

    def __repr__(self) -> str:
        return f"MinimumJerk(duration={self.duration:g}, overshoot={self.overshoot:g})"


#: Peak acceleration of a minimum-jerk move of length Δ in time T, over Δ/T² (10/√3, at t = T/2 ∓ T/(2√3)).
MIN_JERK_PEAK = 10.0 / math.sqrt(3.0)
#: [m/s²] default peak acceleration of an :class:`Approach` of a length component. A COM
#: accelerating at a at height h moves the ZMP by h·a/g (16 mm at 0.2 m/s² and 0.8 m), but
#: in physics a whole robot on its soles does worse: the Unitree G1 takes a 3 cm COM move
#: in 0.8 s (0.27 m/s² peak) with its static CoP margin (54 mm) and reaches its sole's edge
#: in 0.59 s (0.5 m/s²).
APPROACH_LENGTH_ACCELERATION = 0.2
#: [rad/s²] default peak acceleration of an :class:`Approach` of an angle component.
APPROACH_ANGLE_ACCELERATION = 1.0


class Approach(MinimumJerk):
    """A target that would jump, approached instead: a minimum-jerk move whose duration
    follows from its length, so that no component accelerates beyond its bound.

    Without a ``duration``, a move of Δ_i per component takes
    T = max_i √(MIN_JERK_PEAK·|Δ_i| / a_i) (the minimum-jerk peak acceleration is
    MIN_JERK_PEAK·Δ/T²): a 3 cm COM step at 0.2 m/s² takes 0.93 s. With one, it is a
    :class:`MinimumJerk` move of that duration. Re-goaled while moving, it keeps position
    and velocity as :class:`MinimumJerk` does.

    Args:
        max_acceleration: a_i > 0 [task units/s²], a number or one per component.
            Default :data:`APPROACH_LENGTH_ACCELERATION`.
        overshoot: as :class:`MinimumJerk`'s.
    """

    def __init__(self, max_acceleration: ArrayLike = APPROACH_LENGTH_ACCELERATION, overshoot: float = 0.01):
        super().__init__(1.0, overshoot)
        a = _vec(max_acceleration, "Approach: max_acceleration")
        if a.size == 0 or np.any(a <= 0):
            raise ParameterError(f"Approach: max_acceleration must be > 0, got {max_acceleration!r}")
        self.max_acceleration = a

    def _reset(self) -> None:
        if self.max_acceleration.size not in (1, self.dim):
            raise ParameterError(
                f"Approach: max_acceleration has {self.max_acceleration.size} elements; the task "
                f"has {self.dim} components"
            )
        super()._reset()

    def time_for(self, start: ArrayLike, goal: ArrayLike) -> float:
        """[s] the duration of a move from ``start`` to ``goal`` (dim,) without a given one."""
        d = np.abs(np.asarray(goal, dtype=float) - np.asarray(start, dtype=float))
        return float(np.sqrt(MIN_JERK_PEAK * d / self.max_acceleration).max()) if d.size else 0.0

    def _set_goal(self, duration: float | None) -> None:
        super()._set_goal(self.time_for(self.value, self.goal) if duration is None else duration)

    def __repr__(self) -> str:
        a = self.max_acceleration
        return f"Approach(max_acceleration={a.tolist() if a.size > 1 else float(a[0])}, overshoot={self.overshoot:g})"


class JerkLimited(TargetGenerator):
    """Time-optimal jerk-limited profiles from ruckig, per component limits.

    Each goal starts a new single-target profile from the current position, velocity
    and acceleration, ending at rest on the goal; ``set_goal(goal, duration)`` stretches
    it to at least ``duration`` seconds (ruckig's ``minimum_duration``).

    Args:
        max_velocity: [task units/s] (> 0), a number or one per component.
        max_acceleration: [task units/s²] (> 0), a number or one per component.
        max_jerk: [task units/s³] (> 0), a number or one per component.
    """

    def __init__(self, max_velocity: ArrayLike = 0.5, max_acceleration: ArrayLike = 2.0, max_jerk: ArrayLike = 10.0):
        super().__init__()
        self.limits = {}
        for name, v in (("max_velocity", max_velocity), ("max_acceleration", max_acceleration), ("max_jerk", max_jerk)):
            a = _vec(v, f"JerkLimited: {name}")
            if a.size == 0 or np.any(a <= 0):
                raise ParameterError(f"JerkLimited: {name} must be > 0, got {v!r}")
            self.limits[name] = a
        self._traj: Any = None  # a ruckig.Trajectory once a goal is set
        self._t = 0.0
        self._acc: NDArray[np.float64] | None = None

    def _reset(self) -> None:
        import ruckig

        for name, a in self.limits.items():
            if a.size not in (1, self.dim):
                raise ParameterError(f"JerkLimited: {name} has {a.size} elements; the task has {self.dim} components")
        self._ruckig = ruckig
        self._otg = ruckig.Ruckig(self.dim)
        self._traj = None
        self._acc = np.zeros(self.dim)

    def _limit(self, name: str) -> list[float]:
        a = self.limits[name]
        return (np.full(self.dim, a[0]) if a.size == 1 else a).tolist()

    def _set_goal(self, duration: float | None) -> None:
        rk = self._ruckig
        inp = rk.InputParameter(self.dim)
        inp.current_position = self.value.tolist()
        inp.current_velocity = self.velocity.tolist()
        assert self._acc is not None  # set by _reset
        inp.current_acceleration = self._acc.tolist()
        inp.target_position = self.goal.tolist()
        inp.target_velocity = [0.0] * self.dim
        inp.target_acceleration = [0.0] * self.dim
        inp.max_velocity = self._limit("max_velocity")
        inp.max_acceleration = self._limit("max_acceleration")
        inp.max_jerk = self._limit("max_jerk")
        if duration:
            inp.minimum_duration = duration
        traj = rk.Trajectory(self.dim)
        result = self._otg.calculate(inp, traj)
        if result not in (rk.Result.Working, rk.Result.Finished):
            raise ParameterError(f"JerkLimited: ruckig could not plan to {self.goal.tolist()} ({result})")
        self._traj = traj
        self._t = 0.0

    @property
    def duration(self) -> float:
        """Duration of the current profile [s] (0 when none)."""
        return 0.0 if self._traj is None else float(self._traj.duration)

    def step(self, dt: float) -> NDArray[np.float64]:
        if self._traj is None:
            return self.value
        self._t += float(dt)
        if self._t >= self._traj.duration:
            self.value = self.goal.copy()
            self.velocity = np.zeros(self.dim)
            self._acc = np.zeros(self.dim)
            self._traj = None
            return self.value
        p, v, a = self._traj.at_time(self._t)
        self.value = np.array(p)
        self.velocity = np.array(v)
        self._acc = np.array(a)
        return self.value

    def __repr__(self) -> str:
        lim = ", ".join(f"{k}={v.tolist() if v.size > 1 else float(v[0])}" for k, v in self.limits.items())
        return f"JerkLimited({lim})"


class Schedule(TargetGenerator):
    """A sequence of goals over time, each handed to an inner generator.

    Args:
        keyframes: ``[(time, target), ...]`` with times [s] from the start of the
            schedule, increasing (each target is to be reached at its time); or, with
            ``durations=True``, ``[(target, duration), ...]`` (each reached ``duration``
            seconds after the previous one).
        generator: the inner generator (default :class:`MinimumJerk`); it is given each
            target with the segment's duration at the segment's start.
        durations: read the keyframes as (target, duration) pairs.
    """

    def __init__(
        self, keyframes: Sequence[tuple[Any, Any]], generator: TargetGenerator | None = None, durations: bool = False
    ):
        super().__init__()
        frames = list(keyframes)
        if not frames:
            raise ParameterError("Schedule: keyframes must not be empty")
        times, targets = [], []
        t = 0.0
        for k, frame in enumerate(frames):
            if not isinstance(frame, Sequence) or isinstance(frame, str) or len(frame) != 2:
                raise ParameterError(f"Schedule: keyframe {k} must be a pair, got {frame!r}")
            if durations:
                target, d = frame
                t += _seconds(d, f"duration of keyframe {k}", "Schedule")
            else:
                tk, target = frame
                tk = _seconds(tk, f"time of keyframe {k}", "Schedule")
                if tk < t:
                    raise ParameterError(
                        f"Schedule: keyframe times must not decrease (keyframe {k} at {tk} s after {t} s)"
                    )
                t = tk
            times.append(t)
            targets.append(_vec(target, f"Schedule: target of keyframe {k}"))
        sizes = {x.size for x in targets}
        if len(sizes) != 1:
            raise ParameterError(f"Schedule: keyframe targets have different sizes {sorted(sizes)}")
        self.times = np.array(times)
        self.targets = np.array(targets)
        self.inner = MinimumJerk() if generator is None else generator
        if not isinstance(self.inner, TargetGenerator) or isinstance(self.inner, Schedule):
            raise ParameterError(f"Schedule: generator must be a TargetGenerator (not a Schedule), got {generator!r}")
        self._t = 0.0
        self._next = 0

    def _reset(self) -> None:
        if self.targets.shape[1] != self.dim:
            raise ParameterError(
                f"Schedule: keyframe targets have {self.targets.shape[1]} elements; the task has {self.dim}"
            )
        self.inner.periodic = self.periodic
        self.inner.reset(self.value, self.velocity)
        self._t = 0.0
        self._next = 0
        self.goal = self.targets[-1].copy()

    def set_goal(self, goal: ArrayLike, duration: float | None = None) -> None:
        """Replace the rest of the schedule by one goal."""
        super().set_goal(goal, duration)

    def _set_goal(self, duration: float | None) -> None:
        self._next = len(self.times)
        self.inner.set_goal(self.goal, duration)

    def step(self, dt: float) -> NDArray[np.float64]:
        # start every segment whose start time has come (a segment starts when the
        # previous keyframe's time is reached)
        while self._next < len(self.times):
            start = 0.0 if self._next == 0 else self.times[self._next - 1]
            if self._t + 1e-12 < start:
                break
            self.inner.set_goal(self.targets[self._next], self.times[self._next] - start)
            self._next += 1
        self._t += float(dt)
        self.value = self.inner.step(dt)
        self.velocity = self.inner.velocity
        return self.value

    @property
    def done(self) -> bool:
        return self._next >= len(self.times) and self.inner.done

    def __repr__(self) -> str:
        return f"Schedule({len(self.times)} keyframes over {self.times[-1]:g} s, {self.inner!r})"


#: Generator kinds by name, for ``trajectory="attractor"`` etc.
KINDS = {
    "step": Step,
    "attractor": LinearAttractor,
    "min_jerk": MinimumJerk,
    "jerk": JerkLimited,
    "approach": Approach,
}


def move_duration(
    kind: str | TargetGenerator | None, duration: float | None, start: ArrayLike, goal: ArrayLike
) -> float:
    """How long [s] a generator (a kind with its default parameters, or an instance like
    the one a task uses) takes from ``start`` at rest to ``goal`` when given ``duration``
    (None: its default): 0 for a step, 3τ (95 % of the way) for the attractor, the
    duration for minimum jerk, the length-derived time of an approach, ruckig's profile
    time for the jerk-limited kind."""
    gen = kind if isinstance(kind, TargetGenerator) else make_generator(kind)  # (an instance is not moved)
    if isinstance(gen, Step):
        return 0.0
    if isinstance(gen, LinearAttractor):
        return float(duration) if duration else 3.0 * gen.tau
    if isinstance(gen, Approach) and duration is None:
        return gen.time_for(start, goal)
    if isinstance(gen, MinimumJerk):
        return float(duration) if duration is not None else gen.duration
    if isinstance(gen, JerkLimited):
        probe = JerkLimited(**gen.limits)
        probe.reset(start)
        probe.set_goal(goal, duration)
        return probe.duration
    return float(duration or 0.0)


def make_generator(spec: str | TargetGenerator | None) -> TargetGenerator:
    """A generator from a kind name (``"step"``, ``"attractor"``, ``"min_jerk"``, ``"jerk"``,
    with default parameters), an instance (returned as is), or None (:class:`Step`)."""
    if spec is None:
        return Step()
    if isinstance(spec, TargetGenerator):
        return spec
    if isinstance(spec, str) and spec in KINDS:
        return KINDS[spec]()
    from actionframes.errors import UnknownNameError

    raise UnknownNameError("trajectory kind", spec, KINDS, where="the target generators")


__all__ = [
    "TargetGenerator",
    "Step",
    "LinearAttractor",
    "MinimumJerk",
    "JerkLimited",
    "Approach",
    "Schedule",
    "KINDS",
    "make_generator",
    "move_duration",
]
