"""The controller: trajectories, the solver, records, and the compiled tick."""
