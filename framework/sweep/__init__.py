"""Sweeps: many variants of one scenario, run in-process or on Dask, and their maps."""
