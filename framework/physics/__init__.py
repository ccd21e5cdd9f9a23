"""Physics check: the robot in PyBullet (DIRECT mode) driven by joint targets, and the
validators that judge what it did (balance, collisions, tracking)."""

from __future__ import annotations

from actionframes.physics._pybullet import pb as pybullet  # PyBullet, imported without its build-time banner
from actionframes.physics.inertia import InertiaRepair
from actionframes.physics.simulation import FLOOR, STIFFNESS, Contact, Gains, SimState, Simulation

__all__ = ["Simulation", "SimState", "Gains", "Contact", "FLOOR", "STIFFNESS", "InertiaRepair", "pybullet"]
