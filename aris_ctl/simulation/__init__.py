"""Simulation layer: the seed's section-7 verification cases and the nonlinear simulators."""
