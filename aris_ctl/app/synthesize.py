"""Config -> plant -> method: the front door of ``synthesize CONFIG`` and of the package root.

References
----------
.. [1] docs/conventions.md: the positive-feedback convention (u = K y) of every controller.
"""

from __future__ import annotations


def synthesize_from_config(method: str, config, model, **options):
    """Synthesize from a loaded config and its physical model.

    The plant is that of :func:`aris_ctl.synthesis.problem.design_plant` (``lqg``: Hampton's
    formulation of ``design.lqg``; ``mu``: the design plant with the ``uncertainty:``
    channels; ``mixsyn`` with a ``design.mixsyn`` section: the mixed-sensitivity plant of the
    chosen model channels; otherwise the weighted generalized plant of ``design:``); the
    options default from the config (:func:`aris_ctl.synthesis.problem.design_options`:
    ``mixed`` takes gamma from ``options`` or ``design.mixed.gamma``, ``hinf``/``mixsyn``/``mu``
    take ``tol`` from ``design.hinf.tolerance`` unless given) and a roll-off filter of the
    ``design:`` section is part of the returned controller
    (:func:`aris_ctl.synthesis.problem.with_rolloff`).

    Returns
    -------
    tuple
        (SynthesisResult, PartitionedPlant): save the plant next to the controller with
        :func:`aris_ctl.design.plant.save_plant` (``K.plant.npz``).
    """
    from ..config.sections.design import parse_design
    from ..synthesis import synthesize
    from ..synthesis.problem import design_options, design_plant, with_rolloff

    spec = parse_design(getattr(config, "design", None))
    plant = design_plant(method, config, model, spec)
    result = synthesize(plant, method=method, **design_options(method, config, spec, options))
    return with_rolloff(result, spec, method), plant
