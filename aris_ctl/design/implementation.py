"""Implementation lag in the design plant: the controller's delay and hold as a lag block.

A sampled controller with computational delay tau and a zero-order hold at period T acts,
below Nyquist, like the continuous loop with a delay tau + T/2 (the hold's average lag) on
every coil. ``design.implementation_delay: true`` puts that lag in series with the model's
coil inputs before the generalized plant is built, so every method designs against the phase
lag the flight loop will have (instead of learning about it only from ``check``).

The lag is ``1 / (1 + s tau_e / n)^n`` (n = ``order``, tau_e = tau + T/2): the same phase
slope tau_e at low frequency as the delay, and strictly proper. A Pade approximant is *not*
used: its high-frequency gain is (-1)^n, which flips the sign of the accelerometer's
feedthrough from the currents (D22) in the design plant, and a controller tuned to that sign
destabilizes the delay-free model at very high frequency. Signal names are unchanged; the lag
states are named ``lag:<coil>:<k>``.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., sec. 6.3
   (the ZOH's T/2 delay).
"""

from __future__ import annotations

import control as ct
import numpy as np


def implementation_lag(controller_spec) -> float:
    """tau + T/2 [s] of a :class:`~aris_ctl.config.sections.controller.ControllerSpec`."""
    return controller_spec.delay_s + 0.5 / controller_spec.sample_rate_hz


def lag_filter(seconds: float, order: int = 2) -> ct.TransferFunction:
    """1 / (1 + s seconds / order)^order (unit DC gain, phase slope ``seconds``)."""
    return ct.tf([1.0], np.poly(-order / seconds * np.ones(order)) * (seconds / order) ** order)


def filtered_model(model: ct.StateSpace, filt, prefix: str = "lag") -> ct.StateSpace:
    """``model`` with the SISO ``filt`` in series on every ``u:*`` input (names kept).

    >>> import control as ct
    >>> m = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["u:c1", "w:a"],
    ...           outputs=["y:a"])
    >>> filtered_model(m, lag_filter(1e-3)).nstates
    3
    """
    ins = list(model.input_labels)
    coils = [i for i, n in enumerate(ins) if n.startswith("u:")]
    one = ct.ss(filt)
    a1, b1, c1, d1 = (np.asarray(m, float) for m in (one.A, one.B, one.C, one.D))
    n, m, nc, q = model.nstates, model.ninputs, len(coils), a1.shape[0]
    a, b, c, d = (np.asarray(x, float) for x in (model.A, model.B, model.C, model.D))
    bu, du = b[:, coils], d[:, coils]
    # states [x; z_1..z_nc]: z_i' = a1 z_i + b1 u_i, the model sees c1 z_i + d1 u_i on coil i
    bz = np.zeros((nc * q, m))
    bz[:, coils] = np.kron(np.eye(nc), b1)
    cz = np.kron(np.eye(nc), c1)
    a_new = np.block([[a, bu @ cz], [np.zeros((nc * q, n)), np.kron(np.eye(nc), a1)]])
    b_new = np.vstack([b, bz])
    b_new[:n, coils] = bu * d1.item()
    d_new = d.copy()
    d_new[:, coils] = du * d1.item()
    states = list(model.state_labels) + [f"{prefix}:{ins[i]}:{k}" for i in coils
                                         for k in range(q)]
    return ct.ss(a_new, b_new, np.hstack([c, du @ cz]), d_new, inputs=ins,
                 outputs=list(model.output_labels), states=states)


def delayed_model(model: ct.StateSpace, seconds: float, order: int = 2) -> ct.StateSpace:
    """``model`` with :func:`lag_filter` (tau + T/2 of the implementation) on every coil."""
    if seconds <= 0:
        return model
    return filtered_model(model, lag_filter(seconds, order), "lag")


def with_output_filter(controller: ct.StateSpace, filt) -> ct.StateSpace:
    """The controller followed by the SISO ``filt`` on every output (names kept)."""
    n = controller.noutputs
    bank = ct.ss(ct.append(*([ct.ss(filt)] * n)))
    k = bank * ct.ss(controller.A, controller.B, controller.C, controller.D)
    return ct.ss(k.A, k.B, k.C, k.D, inputs=list(controller.input_labels),
                 outputs=list(controller.output_labels),
                 states=[f"xk{i}" for i in range(k.nstates)])
