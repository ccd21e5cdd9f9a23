"""Physics check: the robot in PyBullet (DIRECT mode) driven by joint targets, and the
validators that judge what it did (balance, collisions, tracking)."""

from __future__ import annotations

from ._pybullet import pb as pybullet  # PyBullet, imported without its build-time banner
from .inertia import InertiaRepair
from .simulation import FLOOR, STIFFNESS, Contact, Gains, SimState, Simulation

__all__ = ["Simulation", "SimState", "Gains", "Contact", "FLOOR", "STIFFNESS", "InertiaRepair", "pybullet"]
