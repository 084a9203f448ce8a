"""Solvers: the Rosenbrock integrator template compiled with each circuit, and the run driver."""
