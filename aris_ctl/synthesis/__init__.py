"""aris_ctl.synthesis: h2, lqg, hinf, mixed (LMI / Youla), mixsyn, mu on a generalized plant.

Entry point: :func:`synthesize` (method, generalized plant), the method registry. Every method
is ``<name>syn(plant, **options) -> SynthesisResult`` (:mod:`.result`); the methods share
:mod:`.riccati` (Riccati/Hamiltonian tools), :mod:`.normalize` (loop shifting and scaling)
and :mod:`.result`, never this package module (the registry imports the methods, lazily).
A config becomes a plant in :mod:`.problem`; the config-to-controller front door is
:func:`aris_ctl.app.synthesize.synthesize_from_config`.
"""

from __future__ import annotations

from ..core.errors import ConfigError

METHODS = ("h2", "lqg", "hinf", "mixed", "mixsyn", "mu")


def synthesize(method: str, plant, **options):
    """Run one synthesis method on a generalized plant.

    Parameters
    ----------
    method : {"h2", "lqg", "hinf", "mixed", "mixsyn", "mu"}
        ``lqg`` solves the plant as an LQG problem (LQR and Kalman filter with cross terms);
        ``mixsyn`` expects a mixed-sensitivity plant (see
        :func:`aris_ctl.synthesis.mixsyn.mixsyn_plant`) and runs the H-infinity engine;
        ``mu`` expects a plant from :func:`aris_ctl.synthesis.problem.mu_problem` (its block
        structure and D-K options in ``meta``) and runs the D-K iteration.
    plant : PartitionedPlant
    **options
        Passed to the method (``gamma``, ``tol``, ``allow_unstable``, ...).

    Returns
    -------
    SynthesisResult
    """
    from . import h2, hinf, lqg, mixed, mixsyn, mu

    table = {"h2": h2.h2syn, "lqg": lqg.lqgsyn, "hinf": hinf.hinfsyn,
             "mixed": mixed.mixedsyn, "mixsyn": mixsyn.mixsyn, "mu": mu.musyn}
    if method not in table:
        raise ConfigError("method", f"unknown synthesis method; expected one of {METHODS}",
                          method)
    return table[method](plant, **options)


__all__ = ["METHODS", "synthesize"]
