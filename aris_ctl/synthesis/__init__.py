"""aris_ctl.synthesis: h2, lqg, hinf, mixed (LMI / Youla), mixsyn, mu on a generalized plant.

Entry point: :func:`synthesize` (generalized plant, method), the method registry. Every method
is ``<name>syn(plant, **options) -> SynthesisResult`` (:mod:`.result`); the methods share
:mod:`.riccati` (Riccati/Hamiltonian tools), :mod:`.normalize` (loop shifting and scaling)
and :mod:`.result`, never this package module (the registry imports the methods, lazily).
A config becomes a plant in :mod:`.problem`; the config-to-controller front door is
:func:`aris_ctl.synthesis.problem.synthesize_from_config`.
"""

from __future__ import annotations

import functools
import inspect

from ..core.errors import AssumptionError, ConfigError
from .options import check_option_values

METHODS = ("h2", "lqg", "hinf", "mixed", "mixsyn", "mu")
# the methods that design a plant without states (its optimal static gain); the others build
# state-space machinery (observers, LMIs, Youla bases, D-scales) that has nothing to act on
STATIC_METHODS = ("h2", "hinf")


@functools.cache
def _methods() -> dict:
    """Method name -> (function, the functions whose keyword options it accepts); built once,
    on the first call (the method modules are imported then, not with this package)."""
    from . import h2, hinf, lqg, mixed, mixsyn, mu, youla

    return {"h2": (h2.h2syn, [h2.h2syn]), "lqg": (lqg.lqgsyn, [lqg.lqgsyn]),
            "hinf": (hinf.hinfsyn, [hinf.hinfsyn]),
            # mixed hands its options to the LMI and the Youla solvers (solver="auto": both)
            "mixed": (mixed.mixedsyn, [mixed.mixedsyn, mixed.lmi_mixedsyn, youla.youlasyn]),
            "mixsyn": (mixsyn.mixsyn, [hinf.hinfsyn]), "mu": (mu.musyn, [mu.musyn])}


def _accepted(functions) -> set[str]:
    key = tuple(functions)
    if key not in _ACCEPTED:
        _ACCEPTED[key] = _signature_names(functions)
    return _ACCEPTED[key]


_ACCEPTED: dict[tuple, set[str]] = {}


def _signature_names(functions) -> set[str]:
    names = set()
    for func in functions:
        params = list(inspect.signature(func).parameters.values())[1:]  # after the plant
        names |= {p.name for p in params if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)}
    return names


def _as_plant(plant, nmeas, ncon):
    """A PartitionedPlant from a PartitionedPlant, or a continuous-time StateSpace by counts
    or by names; every one of w, u, z, y has at least one signal (as in a plant file)."""
    import control

    from ..design.plant import PartitionedPlant

    if isinstance(plant, PartitionedPlant):
        if nmeas is not None or ncon is not None:
            raise ConfigError("nmeas", "a PartitionedPlant carries its own partition; give "
                              "nmeas/ncon only with a plain StateSpace")
        p = plant
    elif isinstance(plant, control.StateSpace):   # continuous-time: from_* refuse a dt
        if nmeas is None and ncon is None:   # named w:/u:/z:/y: signals
            p = PartitionedPlant.from_statespace(plant)
        else:
            p = PartitionedPlant.from_counts(plant, nmeas, ncon)
    else:
        hint = " (convert it with control.ss)" if isinstance(plant, control.LTI) else ""
        raise ConfigError("plant", f"expected a PartitionedPlant or a control.StateSpace{hint}",
                          type(plant).__name__)
    for key, what in (("w", "disturbance inputs"), ("u", "control inputs"),
                      ("z", "performance outputs"), ("y", "measurements")):
        if not getattr(p, key):
            raise ConfigError(key, f"the plant has no {what} ({key}); a generalized plant "
                              "needs at least one w, u, z and y signal")
    return p


def synthesize(plant, nmeas: int | None = None, ncon: int | None = None, *,
               method: str = "h2", **options):
    """Synthesize a controller u = K y (positive feedback) for a generalized plant.

    Parameters
    ----------
    plant : PartitionedPlant or control.StateSpace
        A StateSpace is partitioned like ``control.hinfsyn(P, nmeas, ncon)`` and MATLAB's
        ``h2syn``/``hinfsyn``: the last ``ncon`` inputs are u, the last ``nmeas`` outputs y
        (its signal names are kept when they carry those prefixes:
        :meth:`~aris_ctl.design.plant.PartitionedPlant.from_counts`); without counts its
        signals must be named ``w:``/``u:`` and ``z:``/``y:``. Continuous-time only.
    nmeas, ncon : int, optional
        Measurement and control counts (only with a StateSpace).
    method : {"h2", "lqg", "hinf", "mixed", "mixsyn", "mu"}
        ``lqg`` solves the plant as an LQG problem (LQR and Kalman filter with cross terms);
        ``mixsyn`` expects a mixed-sensitivity plant (see
        :func:`aris_ctl.synthesis.mixsyn.mixsyn_plant`) and runs the H-infinity engine;
        ``mu`` expects a plant from :func:`aris_ctl.synthesis.problem.mu_problem` (its block
        structure and D-K options in ``meta``) and runs the D-K iteration.
    **options
        The method's keywords (``gamma``, ``tol``, ``allow_unstable``, ...); an unknown one
        raises (``tolerance=`` for ``tol=`` is an error, not ignored), and so does a value
        outside its range (:mod:`.options`: ``gamma`` positive and finite, ``tol`` in
        [1e-12, 1] as ``--tol``, flags True or False).

    Returns
    -------
    SynthesisResult
        ``.K`` the controller, ``.CL`` the closed loop, the norms, ``.gamma_history``.

    Raises
    ------
    ConfigError
        Unknown method or option, an option value out of range, or a plant that cannot be
        partitioned.
    AssumptionError
        A plant without states for a method other than h2 and hinf (and each method's own).

    Examples
    --------
    The H2 optimum of the 1-DOF isolator of the catalog, given as a plain StateSpace:

    >>> from aris_ctl.testing.catalog import generalized
    >>> P = generalized("sdof").to_statespace()
    >>> result = synthesize(P, nmeas=2, ncon=1, method="h2")
    >>> result.closed_loop_stable, result.K.nstates, round(result.h2_norm, 6)
    (True, 5, 6.087122)
    >>> synthesize(P, 2, 1, method="hinf", tolerance=1e-3)
    Traceback (most recent call last):
    ...
    aris_ctl.core.errors.ConfigError: tolerance: hinf takes no option 'tolerance'; ...
    """
    table = _methods()
    if method not in table:
        raise ConfigError("method", f"unknown synthesis method; expected one of {METHODS}",
                          method)
    func, takers = table[method]
    accepted = _accepted(takers)
    for key in options:
        if key not in accepted:
            raise ConfigError(key, f"{method} takes no option {key!r}; expected one of "
                              f"{sorted(accepted)}")
    check_option_values(options)
    p = _as_plant(plant, nmeas, ncon)
    if p.n == 0 and method not in STATIC_METHODS:
        raise AssumptionError(f"{method}: the plant has no states (a static map from w, u to "
                              f"z, y); use {' or '.join(STATIC_METHODS)}, which design its "
                              "static gain")
    return func(p, **options)


__all__ = ["METHODS", "synthesize"]
