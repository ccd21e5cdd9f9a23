"""Joint damping PyBullet can integrate: a URDF's ``<dynamics damping>`` capped where it
would make the simulation blow up.

PyBullet applies a joint's damping d as an explicit torque −d q̇ each step, so the joint's
velocity is multiplied by (1 − d·dt/I) per step (I the inertia the joint moves): beyond
d = 2 I/dt it grows instead of decaying. Real descriptions cross that line: the Allegro
hand's finger joints have d = 3 … 10 N·m·s/rad on links of about 1e-5 kg m², two hundred
times the bound at dt = 1 ms; its fingers spin away as soon as they move (joint errors of
1 rad within 0.4 s). A damping of I/dt already takes all of the joint's velocity in one step
(what any larger damping does when integrated implicitly), so the copy caps it there: the
joint is as damped as the step can show, and the cap is listed with the joint's name.

I is the smallest inertia the joint can see at the start pose: 1/(M⁻¹)ᵢᵢ of PyBullet's
joint-space mass matrix (the other joints free; with motors holding them it is larger).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class DampingCap:
    """A joint whose damping the simulation lowered to what its step can integrate.

    Attributes:
        joint: the joint name.
        damping: the URDF's damping [N·m·s/rad or N·s/m].
        inertia: the smallest inertia the joint moves at the start pose [kg m² or kg].
        capped: the damping simulated, inertia / time step.
    """

    joint: str
    damping: float
    inertia: float
    capped: float

    def __str__(self) -> str:
        return (
            f"joint {self.joint!r}: damping {self.damping:g} lowered to {self.capped:.3g} (the inertia it moves: "
            f"{self.inertia:.3g}; PyBullet's explicit damping is unstable above 2 × inertia / step)"
        )


def damping_caps(
    joints: Sequence[str], damping: ArrayLike, mass_matrix: ArrayLike, time_step: float
) -> list[DampingCap]:
    """The joints whose damping exceeds inertia / time_step, with the damping to simulate.

    Args:
        joints: the joint names, (n,).
        damping: their damping as loaded, (n,).
        mass_matrix: the joint-space mass matrix of these joints (the floating base's rows,
            if any, first and dropped), (n, n) or (n + 6, n + 6).
        time_step: the physics step [s].
    """
    d = np.asarray(damping, dtype=float)
    M = np.asarray(mass_matrix, dtype=float)
    n = len(joints)
    if n == 0 or not np.any(d > 0.0):
        return []
    inverse = np.diag(np.linalg.inv(M))[-n:]
    inertia = 1.0 / inverse
    caps = []
    for name, di, Ii in zip(joints, d, inertia):
        bound = float(Ii) / time_step
        if di > bound:
            caps.append(DampingCap(str(name), float(di), float(Ii), bound))
    return caps


__all__ = ["DampingCap", "damping_caps"]
