"""Distances between bodies, and the collision potential built on them."""
