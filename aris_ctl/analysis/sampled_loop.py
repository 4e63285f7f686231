"""The sampled-data isolation loop of a discrete controller, for the same gate as a continuous one.

The loop: the continuous model P (with the coil amplifier, a first-order lag per coil, in
series with the currents, and the anti-alias filter, ``controller.anti_alias``, on the
measurements when configured), a sampler on the measurements y at T, the discrete controller K_d,
a delay of n = ceil(tau / T) samples (the computational delay) and a zero-order hold on the
current commands. Three views of it are used:

* **Discrete loop** (exact at the sampling instants): P_d = ZOH equivalent of P_yu, in
  feedback with z^-n K_d. Its poles decide stability; its return ratios at z = e^{jwT}
  (0 < f < f_s/2) give the loop-at-a-time, disk and delay margins.
* **Fundamental-harmonic response** (:meth:`SampledLoop.frf`): for a stator or direct
  disturbance w = e^{jwt}, the samples of y are exactly a discrete sinusoid, so the commands
  are exactly u_k = (I - z^-n K_d P_d)^-1 z^-n K_d P_yw(jw) e^{jwkT} at z = e^{jwT}; the
  continuous output is z(t) = P_zw(jw) e^{jwt} + P_zu(jw) (held u)(t), and the held staircase
  has at the frequency w the component H0(jw) u_k with H0 = (1 - e^{-jwT}) / (jwT) [1]_. So
  T_zw(jw) = P_zw + P_zu H0 (I - K P_d)^-1 K P_yw is the exact same-frequency component of
  the continuous output, between the samples too. **Approximation**: the images at
  w + m 2 pi/T (m != 0) that the hold adds (intersample ripple) are not part of T_zw; they are
  filtered by P_zu H0(j(w + m w_s)) and, for the ISS bands, land above f_s - f, i.e. outside
  the judged bands when f_max < f_s/2 (reported). Isolation, the ISS band RMS and the
  displacement budgets use T_zw; the current budget uses u_k, whose mean square equals that
  of the held staircase exactly.
* **Time domain** (:func:`sampled_scenario_runs`): the plant, the disturbance e^{st} and the
  hold are discretized exactly (one matrix exponential with the exosystem appended); outputs
  at the sampling instants at (or just before) the scenario's time grid.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., secs. 4.3
   (ZOH equivalent, delay states), 4.5 (the hold's frequency response), 6.4 (sampled-data
   frequency response and aliasing).
.. [2] Araki, Ito, Hagiwara, "Frequency response of sampled-data systems", Automatica 32(4),
   1996 (the fundamental component of the sampled-data frequency response).
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..core.fastfreq import freqresp
from .closed_loop import _check_names, equivalent_poles
from .sampled import (
    SampledStability,
    checked_delay_samples,
    delay_line,
    discretize_controller,
)
from .systems import add_angular_acceleration, as_statespace, labels_with


def with_amplifier(model: ct.StateSpace, coils, amplifier_hz: float | None) -> ct.StateSpace:
    """``model`` with a first-order lag w_a/(s + w_a) on each of the inputs ``coils``."""
    if not amplifier_hz:
        return model
    ins, coils = list(model.input_labels), list(coils)
    cols = [ins.index(c) for c in coils]
    a, b, c, d = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
    n, m, wa = a.shape[0], len(cols), 2 * np.pi * amplifier_hz
    a_new = np.block([[a, b[:, cols]], [np.zeros((m, n)), -wa * np.eye(m)]])
    b_new = np.vstack([b, np.zeros((m, b.shape[1]))])
    b_new[:n, cols] = 0.0
    b_new[n:, cols] = wa * np.eye(m)
    c_new = np.hstack([c, d[:, cols]])
    d_new = d.copy()
    d_new[:, cols] = 0.0
    return ct.ss(a_new, b_new, c_new, d_new, inputs=ins, outputs=list(model.output_labels))


def with_anti_alias(model: ct.StateSpace, measurements, corner_hz: float, order: int
                    ) -> ct.StateSpace:
    """``model`` with an analog Butterworth low-pass (``order``, ``corner_hz``) on each of the
    outputs ``measurements`` (the filter before the ADC; other outputs unchanged)."""
    from scipy import signal

    num, den = signal.butter(order, 2 * np.pi * corner_hz, analog=True)
    f = ct.tf2ss(num, den)
    af, bf, cf, df = (np.atleast_2d(np.asarray(m, float)) for m in (f.A, f.B, f.C, f.D))
    outs = list(model.output_labels)
    rows = [outs.index(n) for n in measurements]
    a, b, c, d = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))
    n, nf, m = a.shape[0], af.shape[0], len(rows)
    a_new = np.zeros((n + m * nf, n + m * nf))
    a_new[:n, :n] = a
    b_new = np.vstack([b, np.zeros((m * nf, b.shape[1]))])
    c_new, d_new = np.hstack([c, np.zeros((c.shape[0], m * nf))]), d.copy()
    for i, r in enumerate(rows):
        s = slice(n + i * nf, n + (i + 1) * nf)
        a_new[s, s] = af
        a_new[s, :n] = bf @ c[[r]]
        b_new[s] = bf @ d[[r]]
        c_new[r] = 0.0
        c_new[r, :n], c_new[r, s] = df[0, 0] * c[r], cf[0]
        d_new[r] = df[0, 0] * d[r]
    return ct.ss(a_new, b_new, c_new, d_new, inputs=list(model.input_labels), outputs=outs)


@dataclass
class SampledLoop:
    """The loop of the module docstring (build with :func:`sampled_loop`)."""

    plant: ct.StateSpace  # continuous model with a:alpha outputs and the amplifier
    controller: ct.StateSpace  # K_d
    delay_samples: int
    amplifier_hz: float | None
    discrete_model: ct.StateSpace  # ZOH of P_yu (inputs u:*, outputs y:*), dt = T
    delayed: ct.StateSpace  # z^-n K_d (inputs y:*, outputs u:*)
    closed: ct.StateSpace  # the discrete loop (no external inputs): its A decides stability

    @property
    def dt(self) -> float:
        return float(self.controller.dt)

    @property
    def input_labels(self) -> list[str]:
        return labels_with(self.plant.input_labels, "w")

    @property
    def output_labels(self) -> list[str]:
        return list(self.plant.output_labels) + list(self.controller.output_labels)

    def equivalent_poles(self) -> np.ndarray:
        """Closed-loop poles z as s = ln(z)/T (Re s < 0 iff |z| < 1)."""
        a = np.asarray(self.closed.A, float)
        return equivalent_poles(np.linalg.eigvals(a), self.dt) if a.size else np.zeros(0)

    def max_abs_pole(self) -> float:
        a = np.asarray(self.closed.A, float)
        return float(np.max(np.abs(np.linalg.eigvals(a)))) if a.size else 0.0

    def frf(self, outputs, inputs, f_hz) -> np.ndarray:
        """Fundamental-harmonic response (len(f), outputs, inputs) (module docstring)."""
        f = np.atleast_1d(np.asarray(f_hz, float))
        s, z = 2j * np.pi * f, np.exp(2j * np.pi * f * self.dt)
        p, k = self.plant, self.delayed
        pin, pout = list(p.input_labels), list(p.output_labels)
        cu = [pin.index(n) for n in k.output_labels]
        cw = [pin.index(n) for n in inputs]
        ry = [pout.index(n) for n in k.input_labels]
        outs = [n for n in outputs if n in pout]
        ro = [pout.index(n) for n in outs]
        rows = ry + ro
        g = freqresp(p.A, p.B[:, cu + cw], p.C[rows], p.D[rows][:, cu + cw], s)
        nu, ny = len(cu), len(ry)
        kz = freqresp(k.A, k.B, k.C, k.D, z)
        pd = self.discrete_model
        pz = freqresp(pd.A, pd.B, pd.C, pd.D, z)
        rhs = kz @ g[:, :ny, nu:]
        u = np.linalg.solve(np.eye(nu)[None] - kz @ pz, rhs)  # u_k per unit w
        wt = 2 * np.pi * f * self.dt
        h0 = np.where(wt > 0, (1 - np.exp(-1j * wt)) / (1j * np.where(wt > 0, wt, 1.0)), 1.0)
        zo = g[:, ny:, nu:] + g[:, ny:, :nu] @ (h0[:, None, None] * u)
        out = np.empty((len(f), len(outputs), len(inputs)), complex)
        kout = list(k.output_labels)
        for i, name in enumerate(outputs):
            out[:, i] = zo[:, outs.index(name)] if name in outs else u[:, kout.index(name)]
        return out


def sampled_loop(model, controller, delay_s: float, amplifier_hz: float | None = None,
                 anti_alias: tuple[float, int] | None = None) -> SampledLoop:
    """The sampled-data loop of a continuous ``model`` and a discrete ``controller``.

    Parameters
    ----------
    model : control.StateSpace or dict
        The continuous physical model (docs/conventions.md).
    controller : control.StateSpace or dict
        Discrete (``dt`` > 0), inputs ``y:*``, outputs ``u:*``, positive feedback u = K y.
    delay_s : float
        Computational delay, rounded up to whole samples (at most
        :data:`~aris_ctl.analysis.sampled.MAX_DELAY_SAMPLES`, else ConfigError).
    amplifier_hz : float, optional
        Coil current-loop bandwidth (first-order lag), part of the sampled plant.
    anti_alias : (corner_hz, order), optional
        Analog Butterworth filter on every measurement before the sampler.
    """
    k = as_statespace(controller, "controller")
    dt = float(k.dt)
    n = checked_delay_samples(delay_s, dt)
    plant = add_angular_acceleration(as_statespace(model, "model"))
    _check_names(plant, k)
    plant = with_amplifier(plant, k.output_labels, amplifier_hz)
    if anti_alias is not None:
        plant = with_anti_alias(plant, k.input_labels, *anti_alias)
    pyu = plant[list(k.input_labels), list(k.output_labels)]
    pd = ct.c2d(ct.ss(pyu.A, pyu.B, pyu.C, pyu.D), dt, method="zoh")
    pd = ct.ss(pd.A, pd.B, pd.C, pd.D, dt, inputs=list(k.output_labels),
               outputs=list(k.input_labels))
    kk = delay_line(k.noutputs, n, dt) * ct.ss(k.A, k.B, k.C, k.D, dt)
    delayed = ct.ss(kk.A, kk.B, kk.C, kk.D, dt, inputs=list(k.input_labels),
                    outputs=list(k.output_labels))
    closed = ct.feedback(ct.ss(pd.A, pd.B, pd.C, pd.D, dt),
                         ct.ss(kk.A, kk.B, kk.C, kk.D, dt), sign=+1)
    return SampledLoop(plant, k, n, amplifier_hz, pd, delayed, closed)


def sampled_frequency_data(loop: SampledLoop, model, f_hz=None, point: str = "E"):
    """:class:`~.freqresp.FrequencyData` of the sampled-data loop.

    Transmissibility and compliance: the fundamental-harmonic response (module docstring), on
    the whole grid (it is exact for the same-frequency component above Nyquist too). Loop
    shapes: the discrete loop at z = e^{j 2 pi f T}.
    """
    from .closed_loop import open_loop
    from .freqresp import (
        FrequencyData,
        axis_responses,
        isolation_pairs,
        log_grid,
        loop_shapes,
        pole_frequencies_hz,
    )

    ol = open_loop(model)
    if f_hz is None:
        f_hz = log_grid(extra_hz=np.concatenate([pole_frequencies_hz(loop),
                                                 pole_frequencies_hz(ol)]))
    f_hz = np.asarray(f_hz, dtype=float)
    trans, comp = isolation_pairs(loop.output_labels, loop.input_labels, point)
    return FrequencyData(
        f_hz=f_hz, point=point,
        transmissibility=axis_responses(ol, loop, trans, f_hz, "-"),
        compliance=axis_responses(ol, loop, comp, f_hz, "-"),
        loop=loop_shapes(loop.discrete_model, loop.delayed, f_hz))


def sampled_stability(model, controller, sample_rate_hz: float, delay_s: float,
                      method: str = "tustin", prewarp_hz: float | None = None,
                      amplifier_hz: float | None = None,
                      anti_alias: tuple[float, int] | None = None) -> SampledStability:
    """Stability of the ZOH-sampled loop with a computational delay (module docstring).

    The loop is :func:`~aris_ctl.analysis.sampled_loop.sampled_loop` of the discretized
    controller, the one ``check --discrete`` judges: ``amplifier_hz``, the coil current loop
    as a first-order lag of that bandwidth on every coil, and ``anti_alias`` (corner Hz,
    order), the analog filter on the measurements, are part of the continuous plant sampled.
    """
    k = as_statespace(controller, "controller")
    kd = discretize_controller(k, sample_rate_hz, method, prewarp_hz)
    kd = ct.ss(kd.A, kd.B, kd.C, kd.D, kd.dt, inputs=list(k.input_labels),
               outputs=list(k.output_labels))
    loop = sampled_loop(model, kd, delay_s, amplifier_hz, anti_alias)
    a = np.asarray(loop.closed.A, float)
    z = np.linalg.eigvals(a) if a.size else np.zeros(1)
    j = int(np.argmax(np.abs(z)))
    zmax, dt = float(abs(z[j])), float(kd.dt)
    f = float(abs(np.log(z[j] + 0j)) / (2 * np.pi * dt)) if abs(z[j]) > 0 else float("inf")
    return SampledStability(float(sample_rate_hz), loop.delay_samples, method, bool(zmax < 1.0),
                            zmax, f)
