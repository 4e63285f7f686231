"""Canonical plants and examples used by the tests, the benchmarks and the doctests.

Like ``sympy.physics.mechanics``' small model catalog: :mod:`.catalog` holds textbook
generalized plants with known optima, :mod:`.examples` small analysis examples.
"""
