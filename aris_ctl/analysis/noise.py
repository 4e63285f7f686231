"""Sensor noise as inputs of the loop: the budgets and ISS bands see it beside the environment.

The controller reads y + n, n the noise of each measurement: white, one-sided amplitude
spectral densities from ``controller`` (``accelerometer_noise_ug_rthz`` on ``y.acc.*``,
``position_noise_um_rthz`` on ``y.rel_pos.*``, ``rotation_noise_urad_rthz`` on
``y.rel_rot.*``), independent of each other and of the stator environment. Each n_i is an
input ``w:n:<measurement>`` of the model that feeds its measurement output alone (a unit
column of D), so the closed loop of :func:`~aris_ctl.analysis.closed_loop.close_loop`
carries it to every output: G_o(f) = sum_j |H_oj|^2 G_j(f) over the environment and the
noise inputs alike (:func:`aris_ctl.analysis.budgets.output_psd`). A measurement without a
noise figure (the ARIS arm angles ``y.q1.*``) is taken as noiseless.

Without this, a controller whose gain from the position sensors to the coils peaks at
300 Hz passed every budget: the coils would carry ~7 A (3 sigma) of noise against a 2 A
limit, unseen by an environment-only prediction.

References
----------
.. [1] Bendat, Piersol, *Random Data*, 4th ed., Wiley 2010, sec. 6.1 (output PSD of a linear
   system driven by uncorrelated inputs).

Examples
--------
>>> import control as ct
>>> m = ct.ss([[-1.0]], [[1.0]], [[1.0], [2.0]], [[0.0], [0.0]], inputs=["u:c"],
...           outputs=["y:rel_pos:x", "a:E:x"])
>>> noisy = with_noise_inputs(m)
>>> noisy.input_labels, noisy.D[:, 1].tolist()
(['u:c', 'w:n:y:rel_pos:x'], [1.0, 0.0])
>>> round(noise_psd(None)["w:n:y:rel_pos:x"], 15)   # (1 um/sqrt(Hz))^2, the default
1e-12
"""

from __future__ import annotations

from dataclasses import replace

import control as ct
import numpy as np

from ..core.constants import MICRO_G

PREFIX = "w:n:"   # w:n:<measurement label>: the noise on that measurement


def _asd_si(spec) -> dict[str, float]:
    """Measurement group -> noise ASD in SI (m/s^2, m, rad per sqrt(Hz))."""
    return {"y:acc:": spec.accelerometer_noise_ug_rthz * MICRO_G,
            "y:rel_pos:": spec.position_noise_um_rthz * 1e-6,
            "y:rel_rot:": spec.rotation_noise_urad_rthz * 1e-6}


def noise_psd(config) -> dict[str, float]:
    """Noise input label -> one-sided PSD (SI^2/Hz) of every measurement with a figure, from
    ``config.controller`` (its representative defaults for None); keyed for the measurement
    labels of the shipped models (``y:acc:x`` ... ``y:rel_rot:z``)."""
    from ..config.sections.controller import parse_controller

    asd = _asd_si(parse_controller(config))
    out = {}
    for group, value in asd.items():
        for ax in ("x", "y", "z"):
            out[f"{PREFIX}{group}{ax}"] = float(value) ** 2
    return out


def with_noise_inputs(model: ct.StateSpace) -> ct.StateSpace:
    """The model with one input ``w:n:<y>`` per measurement output ``y:*`` (its D column
    the unit vector of that output): y + n is what the controller reads."""
    ys = [i for i, name in enumerate(model.output_labels) if name.startswith("y:")]
    if not ys:
        return model
    a, b, c, d = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
    e = np.zeros((d.shape[0], len(ys)))
    e[ys, np.arange(len(ys))] = 1.0
    names = [PREFIX + model.output_labels[i] for i in ys]
    return ct.ss(a, np.hstack([b, np.zeros((a.shape[0], len(ys)))]), c, np.hstack([d, e]),
                 inputs=list(model.input_labels) + names, outputs=list(model.output_labels),
                 states=list(model.state_labels))


def with_noise(env, config):
    """The environment PSD ``env`` (:class:`~.environment.EnvironmentPSD`) with the config's
    sensor noise (:func:`noise_psd`): what the budgets and bands of a loop built from
    :func:`with_noise_inputs` integrate."""
    return replace(env, noise=noise_psd(config))
