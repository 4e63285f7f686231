"""The synthesis problem of a config: the design model, the generalized plant of a method and
the method's options (from the parsed ``design:`` section), and the roll-off on the way out.

The config-to-controller front door that strings these together is
:func:`synthesize_from_config` (used by ``synthesize CONFIG``, the package root and the
sweep of :mod:`aris_ctl.batch.sweep`).

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   ch. 11 (the main loop theorem: uncertainty channels first, then performance).
.. [2] S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley 2005,
   sec. 3.8 (generalized plant), sec. 8.12 (mu synthesis).
"""

from __future__ import annotations

import numpy as np

from ..core.errors import ConfigError, SynthesisError
from ..design.plant import PartitionedPlant
from ..design.weights import weight
from .mu import MuStructure


def design_model(config, model, spec):
    """The model the design sees: + implementation lag and roll-off filter on the coils.

    The roll-off filter is part of the design plant (so the synthesis accounts for its phase)
    and of the controller that is returned; the implementation lag (delay + T/2 of the
    ``controller:`` section) only of the design plant: the flight loop supplies it.
    """
    from ..design.implementation import delayed_model, filtered_model, implementation_lag

    if spec.implementation_delay:
        from ..config.sections.controller import parse_controller

        model = delayed_model(model, implementation_lag(parse_controller(config)))
    if spec.rolloff is not None:
        model = filtered_model(model, weight(spec.rolloff), "rolloff")
    from ..design.generalized import with_design_points

    return with_design_points(config, model, spec)


def design_plant(method: str, config, model, spec) -> PartitionedPlant:
    """The generalized plant ``method`` designs on.

    ``lqg`` uses Hampton's formulation from ``design.lqg`` (state and current weights, noise
    intensities, :func:`aris_ctl.design.generalized.lqg_generalized_plant`); ``mu`` the design
    plant with the ``uncertainty:`` channels (:func:`mu_problem`, its own model: the centre of
    the uncertainty ranges); every other method uses the weighted generalized plant of the
    ``design:`` section (:func:`aris_ctl.design.generalized.design_from_config`), except
    ``mixsyn`` with a ``design.mixsyn`` section: the mixed-sensitivity plant of the chosen
    model channels (:func:`aris_ctl.synthesis.mixsyn.mixsyn_from_config_plant`).
    """
    from ..design.generalized import design_from_config, lqg_generalized_plant

    if method == "mu":
        return mu_problem(config, spec)[0]
    model = design_model(config, model, spec)
    if method == "lqg":
        return lqg_generalized_plant(model, spec)
    if method == "mixsyn" and spec.mixsyn is not None:
        from .mixsyn import mixsyn_from_config_plant

        return mixsyn_from_config_plant(model, spec.mixsyn, getattr(config, "name", ""))
    return design_from_config(config, model)


def design_options(method: str, config, spec, options: dict) -> dict:
    """The method's options: ``hinf``/``mixsyn``/``mu`` take ``tol`` from
    ``design.hinf.tolerance`` unless given, ``mu`` its first controller from the config
    (``design.mu.start: h2``); a ``gamma`` of None is dropped (the method's default)."""
    options = dict(options)
    if method in ("hinf", "mixsyn", "mu"):
        options.setdefault("tol", spec.hinf.tolerance)
    if method == "mu" and spec.mu.start == "h2":
        options.setdefault("start", nominal_start(config, spec))
    if options.get("gamma") is None:
        options.pop("gamma", None)
    return options


def with_rolloff(result, spec, method: str):
    """The returned controller = roll-off filter x design controller (not for ``mixsyn``,
    whose plant has no roll-off)."""
    if spec.rolloff is not None and method != "mixsyn":
        from ..design.implementation import with_output_filter

        result.controller = with_output_filter(result.controller, weight(spec.rolloff))
        result.controller_order = result.controller.nstates
        result.plant = None  # the filter is already in the design plant: no CL of the two
        result.info["rolloff"] = "controller = rolloff filter x design controller"
    return result


def mu_problem(config, spec=None) -> tuple[PartitionedPlant, MuStructure, object]:
    """The D-K problem of a config: design plant + uncertainty channels + performance block.

    The design model is the centre model of the config's ``uncertainty:`` LFT
    (:func:`~aris_ctl.design.uncertainty.uncertain_model`) with its ``w:delta*`` inputs and
    ``z:delta*`` outputs passed through the design weights unweighted (the LFT is already
    normalized to ||Delta|| <= 1); the performance channels are those of ``design.mu.
    performance`` (default every design w and z), their outputs times
    ``design.mu.performance_scale``.

    Returns
    -------
    (PartitionedPlant, MuStructure, UncertainModel)

    Raises
    ------
    ConfigError
        No ``uncertainty:`` section, or a performance prefix that matches nothing.
    """
    from ..config.sections.design import mu_design, parse_design
    from ..config.sections.uncertainty import parse_uncertainty
    from ..design.generalized import _select, build_generalized_plant
    from ..design.uncertainty import uncertain_model

    spec = parse_design(getattr(config, "design", None)) if spec is None else spec
    unc = parse_uncertainty(config)
    if unc is None:
        raise ConfigError("uncertainty", "mu synthesis needs an uncertainty: section (the "
                          "ranges to be robust against)")
    um = uncertain_model(config, unc)
    model = design_model(config, um.system, spec)
    full = build_generalized_plant(model, mu_design(spec), passthrough=("w:delta", "z:delta"))
    is_delta = lambda n: n.startswith(("w.delta", "z.delta"))  # noqa: E731
    wd = [n for n in full.w if is_delta(n)]
    zd = [n for n in full.z if is_delta(n)]
    perf = spec.mu.performance
    wp = _select([n for n in full.w if not is_delta(n)], perf.inputs)
    zp = _select([n for n in full.z if not is_delta(n)], perf.outputs)
    wp = [n for n in full.w if not is_delta(n)] if wp is None else wp
    zp = [n for n in full.z if not is_delta(n)] if zp is None else zp
    for key, names in (("inputs", wp), ("outputs", zp)):
        if not names:
            raise ConfigError(f"design.mu.performance.{key}", "no signal matches the prefixes",
                              getattr(perf, key))
    plant = full.subplant([full.w.index(n) for n in wd + wp], [full.z.index(n) for n in zd + zp])
    scale = np.concatenate([np.ones(len(zd)), np.full(len(zp), spec.mu.performance_scale)])
    blocks = [(size, kind) for _, size, kind in um.blocks]
    structure = {"blocks": [list(b) for b in blocks], "n_perf_z": len(zp), "n_perf_w": len(wp),
                 "names": [n for n, _, _ in um.blocks]}
    plant = plant.with_blocks(C1=scale[:, None] * plant.C1, D11=scale[:, None] * plant.D11,
                              D12=scale[:, None] * plant.D12,
                              meta={**full.meta, "config": getattr(config, "name", ""),
                                    "mu": spec.mu.model_dump(), "mu_structure": structure})
    return plant, MuStructure(blocks, len(zp), len(wp)), um


def nominal_start(config, spec=None):
    """The first D-scales' controller: the H2 design of the config's own ``design:`` weights
    on the centre model of the uncertainty ranges (None when that design fails)."""
    from ..config.sections.design import parse_design
    from ..config.sections.uncertainty import parse_uncertainty
    from ..design.generalized import build_generalized_plant
    from ..design.uncertainty import uncertain_model
    from .h2 import h2syn

    spec = parse_design(getattr(config, "design", None)) if spec is None else spec
    unc = parse_uncertainty(config)
    if unc is None:
        return None
    model = design_model(config, uncertain_model(config, unc).system, spec)
    try:
        return h2syn(build_generalized_plant(model, spec)).controller
    except SynthesisError:
        return None


def synthesize_from_config(method: str, config, model, **options):
    """Synthesize from a loaded config and its physical model.

    The plant is that of :func:`aris_ctl.synthesis.problem.design_plant` (``lqg``: Hampton's
    formulation of ``design.lqg``; ``mu``: the design plant with the ``uncertainty:``
    channels; ``mixsyn`` with a ``design.mixsyn`` section: the mixed-sensitivity plant of the
    chosen model channels; otherwise the weighted generalized plant of ``design:``); the
    options default from the config (:func:`design_options`:
    ``mixed`` takes gamma from ``options`` or ``design.mixed.gamma``, ``hinf``/``mixsyn``/``mu``
    take ``tol`` from ``design.hinf.tolerance`` unless given) and a roll-off filter of the
    ``design:`` section is part of the returned controller
    (:func:`with_rolloff`).

    Returns
    -------
    tuple
        (SynthesisResult, PartitionedPlant): save the plant next to the controller with
        :func:`aris_ctl.design.plant.save_plant` (``K.plant.npz``).
    """
    from ..config.loader import require_config
    from ..config.sections.design import parse_design
    from . import synthesize

    require_config(config)
    spec = parse_design(getattr(config, "design", None))
    if method == "mu" and (options.pop("solver", None) or spec.mu.solver) == "dgq":
        return dgq_from_config(config, model, spec, **options)
    plant = design_plant(method, config, model, spec)
    result = synthesize(plant, method=method, **design_options(method, config, spec, options))
    return with_rolloff(result, spec, method), plant


def dgq_from_config(config, model, spec, **options):
    """``synthesize mu`` with ``design.mu.solver: dgq`` (:func:`~.mu_youla.dgqsyn`): from the
    config's mixed design (plant and ``design.mixed.gamma``), over its ``uncertainty:``
    section, for its isolation requirement at the robust-isolation frequencies of
    ``aris-ctl robustness``. A ``gamma`` or ``tol`` option is refused (they belong to the
    mixed design); the result is always a stable loop (``allow_unstable`` is moot).

    Returns
    -------
    (SynthesisResult, PartitionedPlant)
        The plant is the mixed design plant (its H2 / H-infinity channels are the result's
        norms).
    """
    from ..config.sections.requirements import parse_requirements
    from ..config.sections.uncertainty import parse_uncertainty
    from ..design.generalized import design_from_config
    from ..design.uncertainty import ROBUST_ISOLATION_HZ, uncertain_model
    from .mixed import AUTO_YOULA_OPTIONS
    from .mu_youla import dgqsyn

    for key in ("gamma", "tol"):
        if options.get(key) is not None:
            raise ConfigError(f"--{key}", "the dgq mu solver starts from the config's mixed "
                              "design (design.mixed.gamma); it takes no such option",
                              options[key])
    unc = parse_uncertainty(config)
    if unc is None:
        raise ConfigError("uncertainty", "mu synthesis needs an uncertainty: section (the "
                          "ranges to be robust against)")
    if spec.mixed.gamma is None:
        raise ConfigError("design.mixed.gamma", "the dgq mu solver starts from the mixed "
                          "design: give its gamma", None)
    if spec.rolloff is not None:
        raise ConfigError("design.rolloff", "the dgq mu solver does not take a roll-off "
                          "filter (use design.mu.solver: dk)", "set")
    seen = design_model(config, model, spec)
    plant = design_from_config(config, seen)  # design_plant("mixed", ...), model built once
    um = uncertain_model(config, unc)
    o = spec.mu
    result = dgqsyn(plant, seen, um,
                    parse_requirements(config).isolation, ROBUST_ISOLATION_HZ,
                    spec.mixed.gamma, pole=o.pole, order=o.basis_order,
                    iterations=o.dgq_iterations, **AUTO_YOULA_OPTIONS)
    return result, plant
