r"""The centre-of-mass pattern from the divergent component of motion (DCM) of the LIPM.

On the linear inverted pendulum at height z_c the horizontal COM c and the ZMP p obey
p = c − c̈/ω², ω = √(g/z_c). The DCM ξ = c + ċ/ω splits this into an unstable part
ξ̇ = ω(ξ − p) and a stable one ċ = ω(ξ − c). With a piecewise-linear ZMP reference
(constant under the stance foot, moving linearly in double support) both have closed
forms per phase:

- ξ is integrated *backward* from its end, where it rests on the final ZMP:
  ξ(t) = p(t) + ṗ/ω + (ξ(t₁) − p(t₁) − ṗ/ω)·e^{ω(t − t₁)};
- c is integrated *forward* from the standing COM:
  c(τ) = p₀ + ṗ·τ + ½d·e^{ω(τ − T)} + K·e^{−ωτ}, d = ξ(t₁) − p(t₁) − ṗ/ω,
  K fixed by c at the phase start.

Then c − c̈/ω² = p(t) exactly, at every instant: the pattern's ZMP *is* the reference.
Starting from standing (ċ = 0) needs ξ(0) = c(0): the first phase's starting ZMP is
chosen for that (it moves a little away from the first stance foot, the counter-movement
that sets the COM going). At the end the ZMP rests in the middle of the feet and the COM
converges to it as e^{−ωt}.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from actionframes.parameters import number
from actionframes.walking.timing import Phase

GRAVITY = 9.81


@dataclass(frozen=True)
class ComSample:
    """The horizontal COM and ZMP of the pattern at one instant, world [m, m/s, m/s²], each (2,)."""

    com: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    zmp: NDArray[np.float64]
    dcm: NDArray[np.float64]


class DcmPattern:
    """The COM of the LIPM following a piecewise-linear ZMP reference (closed form per phase).

    Args:
        phases: the walk's phases (their ``zmp0``/``zmp1``), contiguous in time.
        com0: the standing COM, world xy (2,) [m]; the COM starts there at rest.
        height: the pendulum height z_c [m] (COM above the floor).
        gravity: [m/s²], positive.

    Attributes:
        omega: √(g/z_c) [1/s].
        zmp_start: the first phase's starting ZMP (moved so that the COM starts at rest), (2,).
    """

    def __init__(self, phases: Sequence[Phase], com0: ArrayLike, height: float, gravity: float = GRAVITY):
        owner = "DcmPattern"
        self.height = number(height, "height", owner, low=0.0, open_low=True, unit="m")
        g = number(gravity, "gravity", owner, low=0.0, open_low=True, unit="m/s²")
        self.omega = w = math.sqrt(g / self.height)
        n = len(phases)
        self.t0 = np.array([p.t0 for p in phases])
        self.T = np.array([p.t1 - p.t0 for p in phases])
        p0 = np.array([p.zmp0 for p in phases], dtype=float)
        p1 = np.array([p.zmp1 for p in phases], dtype=float)
        c0 = np.asarray(com0, dtype=float).reshape(2)
        # backward: the DCM at each phase's end; the last phase ends at rest on its ZMP
        xi_end = np.zeros((n, 2))
        xi_end[-1] = p1[-1]
        for i in range(n - 2, -1, -1):
            xi_end[i] = self._xi_start(p0[i + 1], p1[i + 1], self.T[i + 1], xi_end[i + 1])
        # the first ZMP start such that ξ(0) = c0: ξ(0) is affine in p0[0]
        T0 = self.T[0]
        e = math.exp(-w * T0)
        alpha = 1.0 - 1.0 / (w * T0) + e / (w * T0)
        beta = p1[0] / (w * T0) + (xi_end[0] - p1[0] - p1[0] / (w * T0)) * e
        p0[0] = (c0 - beta) / alpha
        self.zmp_start = p0[0].copy()
        self.p0 = p0
        self.slope = np.where(self.T[:, None] > 0, (p1 - p0) / np.maximum(self.T, 1e-300)[:, None], 0.0)
        self.d = xi_end - p1 - self.slope / w
        # forward: K per phase from the COM at its start
        self.K = np.zeros((n, 2))
        self._T = self.T.tolist()
        self._rows: list = [None] * n  # per phase: ZMP start, ZMP slope, d, K as float pairs
        c = c0
        for i in range(n):
            base = p0[i] + 0.5 * self.d[i] * math.exp(-w * self.T[i])
            self.K[i] = c - base
            self._rows[i] = tuple((float(a[i, 0]), float(a[i, 1])) for a in (p0, self.slope, self.d, self.K))
            c = self._com(i, self.T[i])[0]
        self._last = 0

    def _xi_start(self, p0, p1, T, xi1):
        w = self.omega
        s = (p1 - p0) / T if T > 0 else np.zeros(2)
        return p0 + s / w + (xi1 - p1 - s / w) * math.exp(-w * T)

    def _com(self, i: int, tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        # plain floats: a dozen numpy calls on (2,) arrays cost more than the arithmetic
        w = self.omega
        (px, py), (sx, sy), (dx, dy), (kx, ky) = self._rows[i]
        eu = 0.5 * math.exp(w * (tau - self._T[i]))
        es = math.exp(-w * tau)
        ax, ay = dx * eu + kx * es, dy * eu + ky * es  # the exponential parts
        bx, by = dx * eu - kx * es, dy * eu - ky * es
        return (
            np.array([px + sx * tau + ax, py + sy * tau + ay]),
            np.array([sx + w * bx, sy + w * by]),
            np.array([w * w * ax, w * w * ay]),
        )

    def phase_index(self, t: float) -> int:
        """The phase that holds time t (the first before the start, the last after the end)."""
        i = self._last  # ticks go forward: look from the last phase first
        if not (self.t0[i] <= t and (i + 1 == len(self.t0) or t < self.t0[i + 1])):
            i = int(np.searchsorted(self.t0, t, side="right")) - 1
            i = min(max(i, 0), len(self.t0) - 1)
            self._last = i
        return i

    def at(self, t: float) -> ComSample:
        """The pattern at time t [s]; before 0 the standing start, after the end the COM keeps converging."""
        t = max(float(t), 0.0)
        i = self.phase_index(t)
        tau = t - self.t0[i]
        c, cd, cdd = self._com(i, tau)
        w = self.omega
        return ComSample(c, cd, cdd, c - cdd / (w * w), c + cd / w)

    @property
    def duration(self) -> float:
        return float(self.t0[-1] + self.T[-1])

    def zmp_reference(self, t: float) -> NDArray[np.float64]:
        """The piecewise-linear ZMP reference at t, world (2,) [m]."""
        i = self.phase_index(max(float(t), 0.0))
        tau = min(max(t - self.t0[i], 0.0), self.T[i]) if i + 1 < len(self.t0) else max(t - self.t0[i], 0.0)
        return self.p0[i] + self.slope[i] * tau

    def __repr__(self) -> str:
        return f"DcmPattern({len(self.t0)} phases, {self.duration:.2f} s, height={self.height:.3f} m)"


__all__ = ["DcmPattern", "ComSample", "GRAVITY"]
