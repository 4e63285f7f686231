"""Mixed-sensitivity H-infinity design (weights on S, KS and T), solved by our hinf engine.

At the plant output (``at="output"``, as MATLAB's ``augw``/``mixsyn``), with the measurement
e = w - G u and u = K e (positive feedback on e):

    z1 = W1 S w,   z2 = W2 K S w,   z3 = W3 T w,   S = (I + G K)^-1,  T = G K S.

At the plant input (``at="input"``), with an input disturbance d, u_p = u + d, e = -G u_p:

    z1 = W1 S_i d,   z2 = W2 K G S_i d (= W2 T_i d, the control signal),   z3 = W3 G S_i d,
    S_i = (I + K G)^-1.

A weight may be omitted (None). The generalized plant is assembled by signal name with
:func:`control.interconnect` and solved by :func:`aris_ctl.synthesis.hinf.hinfsyn`.

References
----------
.. [1] S. Skogestad, I. Postlethwaite, "Multivariable Feedback Control", Wiley 2005, sec. 3.8.
.. [2] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989.
"""

from __future__ import annotations

import control

from ..core.errors import ConfigError
from ..core.signals import from_ct_list
from ..design.plant import PartitionedPlant
from ..design.weights import diag_weight


def mixsyn_plant(G: control.StateSpace, w1=None, w2=None, w3=None,
                 at: str = "output", noise: float = 0.0) -> PartitionedPlant:
    """Generalized plant of the mixed-sensitivity problem (see the module docstring).

    Parameters
    ----------
    G : control.StateSpace or TransferFunction
        The plant (ny outputs, nu inputs).
    w1, w2, w3 : weight spec, optional
        SISO weights (anything :func:`aris_ctl.design.weights.weight` accepts), applied on
        every channel; ``w2`` acts on the nu controls, ``w1``/``w3`` on the ny (output) or nu
        (input) channels.
    at : {"output", "input"}
    noise : float
        Adds measurement noise ``noise * v`` to e (needed at the input of a strictly proper G,
        where D21 would otherwise be zero).
    """
    if at not in ("output", "input"):
        raise ConfigError("at", "expected 'output' or 'input'", at)
    G = control.ss(G)
    ny, nu = G.noutputs, G.ninputs
    gu = [f"gu{i}" for i in range(nu)]
    gy = [f"gy{i}" for i in range(ny)]
    plant = control.ss(G.A, G.B, G.C, G.D, inputs=gu, outputs=gy)
    u = [f"u{i}" for i in range(nu)]
    e = [f"e{i}" for i in range(ny)]
    n_w = ny if at == "output" else nu
    w = [f"w{i}" for i in range(n_w)]
    v = [f"v{i}" for i in range(ny)] if noise > 0 else []
    systems = [plant]
    if v:
        systems += [control.ss([], [], [], [[noise]], inputs=[v[i]], outputs=[f"nv{i}"])
                    for i in range(ny)]
    extra = [[f"nv{i}"] if v else [] for i in range(ny)]
    if at == "output":
        systems += [control.summing_junction([u[i]], gu[i]) for i in range(nu)]
        systems += [control.summing_junction([w[i], "-" + gy[i]] + extra[i], e[i])
                    for i in range(ny)]
        s_sig, t_sig = e, gy
    else:
        systems += [control.summing_junction([u[i], w[i]], gu[i]) for i in range(nu)]
        systems += [control.summing_junction(["-" + gy[i]] + extra[i], e[i]) for i in range(ny)]
        s_sig, t_sig = gu, gy
    zs = []
    for k, (wt, sig) in enumerate(((w1, s_sig), (w2, u), (w3, t_sig)), start=1):
        if wt is None:
            continue
        names = [f"z{k}_{i}" for i in range(len(sig))]
        systems.append(diag_weight(wt, len(sig), list(sig), names))
        zs += names
    if not zs:
        raise ConfigError("weights", "give at least one of w1, w2, w3")
    sys = control.interconnect(systems, inplist=w + v + u, outlist=zs + e,
                               inputs=[f"w:{s}" for s in w + v] + [f"u:{s}" for s in u],
                               outputs=[f"z:{s}" for s in zs] + [f"y:{s}" for s in e],
                               check_unused=False)
    return PartitionedPlant.from_statespace(control.ss(sys), meta={"mixsyn": at})


def mixsyn_design(G, w1=None, w2=None, w3=None, at: str = "output", noise: float = 0.0,
                  **options):
    """Mixed-sensitivity H-infinity controller (u = K e, e = r - y at the output).

    Returns
    -------
    tuple
        (SynthesisResult, PartitionedPlant); ``result.gamma`` is the optimal gamma.
    """
    plant = mixsyn_plant(G, w1, w2, w3, at, noise)
    return mixsyn(plant, **options), plant


def mixsyn(plant: PartitionedPlant, **options):
    """Solve an already assembled mixed-sensitivity plant with the hinf engine."""
    from .hinf import hinfsyn

    result = hinfsyn(plant, **options)
    result.method = "mixsyn"
    return result


def plant_channels(model: control.StateSpace, inputs: list[str], outputs: list[str]):
    """The sub-system of the named physical model from the ``inputs`` to the ``outputs``
    (dotted or colon prefixes, e.g. ``u.coil`` -> ``y.rel_pos``)."""
    from ..core.signals import group, to_ct
    from ..design.generalized import check_each_prefix

    ins, outs = list(model.input_labels), list(model.output_labels)

    def pick(names, prefixes, what):
        # each entry must match (a typo in one would drop that channel silently)
        check_each_prefix(names, list(prefixes), f"design.mixsyn.{what}", "the model")
        idx = sorted({i for pre in prefixes for i in group(names, to_ct(pre))})
        if not idx:
            raise ConfigError(f"design.mixsyn.{what}", "no model signal matches", prefixes)
        return idx

    ii, oi = pick(ins, inputs, "inputs"), pick(outs, outputs, "outputs")
    G = control.ss(model)[oi, ii]
    return control.ss(G.A, G.B, G.C, G.D, inputs=[ins[i] for i in ii],
                      outputs=[outs[i] for i in oi])


def mixsyn_from_config_plant(model: control.StateSpace, spec, config_name: str = ""):
    """Mixed-sensitivity generalized plant of a ``design.mixsyn`` section
    (:class:`aris_ctl.config.sections.design.Mixsyn`) around the physical ``model``."""
    G = plant_channels(model, spec.inputs, spec.outputs)
    plant = mixsyn_plant(G, spec.w1, spec.w2, spec.w3, spec.at, spec.noise)
    # physical signal names: u are the model inputs; the error e = r - y (output) or -y (input)
    # is measured as y = -e (r = 0), so the controller u = K y connects to the physical model
    # directly (positive feedback convention) and every norm is unchanged
    plant = plant.with_blocks(C2=-plant.C2, D21=-plant.D21, D22=-plant.D22,
                              u=from_ct_list(G.input_labels),
                              y=from_ct_list(G.output_labels))
    meta = {**plant.meta, "config": config_name, "mixsyn_inputs": list(spec.inputs),
            "mixsyn_outputs": list(spec.outputs),
            "mixsyn_plant_inputs": from_ct_list(G.input_labels),
            "mixsyn_plant_outputs": from_ct_list(G.output_labels)}
    return plant.with_blocks(meta=meta)
