"""Tracking: the simulated joints and base against the commanded ones."""

from __future__ import annotations

import numpy as np

from actionframes.parameters import number
from actionframes.physics.simulation import Simulation
from actionframes.physics.validators.base import Recorder, Validator, Verdict
from actionframes.spatial import rotation_vector, xyz_euler_to_matrix


class TrackingValidator(Validator):
    """How closely the simulation follows the commanded q.

    Args:
        max_joint_error: largest error of an actuated joint [rad or m].
        max_base_error: largest distance [m] between the simulated and the commanded root link.
        max_base_rotation: largest rotation [rad] between them.
    """

    name = "tracking"

    def __init__(self, *, max_joint_error: float = 0.1, max_base_error: float = 0.05, max_base_rotation: float = 0.1):
        owner = "tracking validator"
        self.max_joint_error = number(max_joint_error, "max_joint_error", owner, low=0.0, open_low=True)
        self.max_base_error = number(max_base_error, "max_base_error", owner, low=0.0, open_low=True)
        self.max_base_rotation = number(max_base_rotation, "max_base_rotation", owner, low=0.0, open_low=True)

    def __repr__(self) -> str:
        return (
            f"TrackingValidator(max_joint_error={self.max_joint_error}, max_base_error={self.max_base_error}, "
            f"max_base_rotation={self.max_base_rotation})"
        )

    def start(self, sim: Simulation) -> None:
        self._idx = sim.q_index
        self._names = [sim.robot.joints[i].name for i in self._idx]
        self._peak = np.zeros(len(self._idx))
        self._sq = np.zeros(len(self._idx))
        self._floating = sim.floating
        self.rec = Recorder("max_joint_error", "rms_joint_error", "base_error", "base_rotation")
        self._failed_at: dict[str, float] = {}

    def update(self, sim: Simulation, t: float) -> None:
        q = sim.state().q
        cmd = sim.commanded.q
        e = np.abs(q[self._idx] - cmd[self._idx])
        np.maximum(self._peak, e, out=self._peak)
        self._sq += e * e
        worst = float(e.max()) if e.size else 0.0
        base_err = base_rot = 0.0
        if self._floating:
            b = sim.base_dofs
            base_err = float(np.linalg.norm(q[b[:3]] - cmd[b[:3]]))
            R = xyz_euler_to_matrix(cmd[b[3:]]).T @ xyz_euler_to_matrix(q[b[3:]])
            base_rot = float(np.linalg.norm(rotation_vector(R)))
        self.rec.add(
            t,
            max_joint_error=worst,
            rms_joint_error=float(np.sqrt(np.mean(e * e))) if e.size else 0.0,
            base_error=base_err,
            base_rotation=base_rot,
        )
        for key, value, limit in (
            ("joint", worst, self.max_joint_error),
            ("base", base_err, self.max_base_error),
            ("rotation", base_rot, self.max_base_rotation),
        ):
            if value > limit and key not in self._failed_at:
                self._failed_at[key] = t

    def verdict(self) -> Verdict:
        s = self.rec.arrays()
        n = max(len(self.rec), 1)
        rms = np.sqrt(self._sq / n)
        order = np.argsort(-self._peak, kind="stable")[:5]
        figures = {
            "max_joint_error": float(self._peak.max()) if self._peak.size else 0.0,
            "rms_joint_error": float(np.sqrt(np.mean(self._sq / n))) if self._peak.size else 0.0,
            "worst_joints": {self._names[i]: float(self._peak[i]) for i in order},
            "worst_joints_rms": {self._names[i]: float(rms[i]) for i in order},
            "max_base_error": float(s["base_error"].max()) if len(self.rec) else 0.0,
            "max_base_rotation": float(s["base_rotation"].max()) if len(self.rec) else 0.0,
            "joint_failed_at": self._failed_at.get("joint"),
            "base_failed_at": self._failed_at.get("base"),
            "rotation_failed_at": self._failed_at.get("rotation"),
            "thresholds": {
                "max_joint_error": self.max_joint_error,
                "max_base_error": self.max_base_error,
                "max_base_rotation": self.max_base_rotation,
            },
        }
        failures = []
        if "joint" in self._failed_at:
            worst = self._names[int(order[0])]
            failures.append(
                f"joint error {figures['max_joint_error']:.4f} > {self.max_joint_error} "
                f"(worst {worst}) first at t={self._failed_at['joint']:.3f} s"
            )
        if "base" in self._failed_at:
            failures.append(
                f"base position error {figures['max_base_error']:.4f} m > {self.max_base_error} m "
                f"first at t={self._failed_at['base']:.3f} s"
            )
        if "rotation" in self._failed_at:
            failures.append(
                f"base rotation error {figures['max_base_rotation']:.4f} rad > "
                f"{self.max_base_rotation} rad "
                f"first at t={self._failed_at['rotation']:.3f} s"
            )
        return Verdict(self.name, not failures, figures, s, tuple(failures))


__all__ = ["TrackingValidator"]
