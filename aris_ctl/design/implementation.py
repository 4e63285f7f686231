"""Implementation lag in the design plant: the controller's delay and hold as a Pade block.

A sampled controller with computational delay tau and a zero-order hold at period T acts,
below Nyquist, like the continuous loop with a delay tau + T/2 (the hold's average lag) on
every coil. ``design.implementation_delay: true`` puts that delay, as a Pade approximant of
``order`` per coil, in series with the model's coil inputs before the generalized plant is
built, so every method designs against the phase lag the flight loop will have (instead of
learning about it only from ``check``). Signal names are unchanged; the delay states are
named ``pade:<coil>:<k>``.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., sec. 6.3
   (the ZOH's T/2 delay).
.. [2] G. A. Baker, *Essentials of Pade Approximants*, 1975 (the (n, n) approximant of e^-s).
"""

from __future__ import annotations

import control as ct
import numpy as np


def implementation_lag(controller_spec) -> float:
    """tau + T/2 [s] of a :class:`~aris_ctl.config.controller.ControllerSpec`."""
    return controller_spec.delay_s + 0.5 / controller_spec.sample_rate_hz


def delayed_model(model: ct.StateSpace, seconds: float, order: int = 1) -> ct.StateSpace:
    """``model`` with e^{-s seconds} (Pade, ``order``) on every ``u:*`` input.

    >>> import control as ct
    >>> m = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["u:c1", "w:a"],
    ...           outputs=["y:a"])
    >>> delayed_model(m, 1e-3).nstates
    2
    """
    if seconds <= 0:
        return model
    ins = list(model.input_labels)
    coils = [i for i, n in enumerate(ins) if n.startswith("u:")]
    num, den = ct.pade(seconds, order)
    one = ct.ss(ct.tf(num, den))
    a1, b1, c1, d1 = (np.asarray(m, float) for m in (one.A, one.B, one.C, one.D))
    n, m, nc, q = model.nstates, model.ninputs, len(coils), a1.shape[0]
    a, b, c, d = (np.asarray(x, float) for x in (model.A, model.B, model.C, model.D))
    bu, du = b[:, coils], d[:, coils]
    # states [x; z_1..z_nc]: z_i' = a1 z_i + b1 u_i, plant sees c1 z_i + d1 u_i on coil i
    az = np.kron(np.eye(nc), a1)
    bz = np.zeros((nc * q, m))
    bz[:, coils] = np.kron(np.eye(nc), b1)
    cz = np.kron(np.eye(nc), c1)
    a_new = np.block([[a, bu @ cz], [np.zeros((nc * q, n)), az]])
    b_new = np.vstack([b, bz])
    b_new[:n, coils] = bu * d1.item()
    c_new = np.hstack([c, du @ cz])
    d_new = d.copy()
    d_new[:, coils] = du * d1.item()
    states = list(model.state_labels) + [f"pade:{ins[i]}:{k}" for i in coils for k in range(q)]
    return ct.ss(a_new, b_new, c_new, d_new, inputs=ins, outputs=list(model.output_labels),
                 states=states)
