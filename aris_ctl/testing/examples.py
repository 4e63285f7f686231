"""Small canonical systems named per docs/conventions.md (for tests and demonstrations).

:func:`sdof_isolator` is a rigid flotor on a spring-damper per axis (three translations, three
rotations about the mass center, decoupled), one coil per degree of freedom; its passive
transmissibility is the textbook spring-mass-damper one (Den Hartog, *Mechanical Vibrations*,
sec. 2.7), which the tests check against the closed form.
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..core.constants import AXES


def _names():
    ins = [f"u:coil{i + 1}" for i in range(6)]
    for group in ("a_in", "alpha_in", "a_d", "alpha_d"):
        ins += [f"w:{group}:{ax}" for ax in AXES]
    states = [f"x:x_{s}:{ax}" for s in "abde" for ax in AXES]
    return ins, states


def sdof_isolator(mass: float = 20.0, inertia: float = 0.6, fn_hz: float = 0.05,
                  zeta: float = 0.1, force_constant: float = 2.0) -> ct.StateSpace:
    """A decoupled 6-DOF rigid flotor on springs, E and every sensor at the mass center.

    States x_a (relative position), x_b (its rate), x_d = theta/2, x_e (its rate). Coils 1-3
    push along x, y, z with ``force_constant`` N/A; coils 4-6 twist about x, y, z with
    ``force_constant`` N m/A. Outputs: every state, ``a:E:*``, ``a:cm:*``, ``y:rel_pos:*``,
    ``y:rel_rot:*``, ``y:acc:*``.
    """
    wn = 2 * np.pi * fn_hz
    ins, states = _names()
    n, m = 12, len(ins)
    a, b = np.zeros((n, n)), np.zeros((n, m))
    eye = np.eye(3)
    # translation: x_a'' = -wn^2 x_a - 2 z wn x_b + f/m + a_d - a_in
    a[0:3, 3:6] = eye
    a[3:6, 0:3], a[3:6, 3:6] = -wn**2 * eye, -2 * zeta * wn * eye
    b[3:6, 0:3] = force_constant / mass * eye
    b[3:6, 6:9], b[3:6, 12:15] = -eye, eye
    # rotation: theta = 2 x_d; x_d'' = (-wn^2 theta - 2 z wn theta' + M/J + alpha_d - alpha_in)/2
    a[6:9, 9:12] = eye
    a[9:12, 6:9], a[9:12, 9:12] = -wn**2 * eye, -2 * zeta * wn * eye
    b[9:12, 3:6] = 0.5 * force_constant / inertia * eye
    b[9:12, 9:12], b[9:12, 15:18] = -0.5 * eye, 0.5 * eye
    c_states = np.eye(n)
    # inertial acceleration at the mass center = a_in + x_a''
    c_acc = a[3:6].copy()
    d_acc = b[3:6].copy()
    d_acc[:, 6:9] += eye
    c_pos, c_rot = c_states[0:3], 2 * c_states[6:9]
    c = np.vstack([c_states, c_acc, c_acc, c_pos, c_rot, c_acc])
    z3 = np.zeros((3, m))
    d = np.vstack([np.zeros((n, m)), d_acc, d_acc, z3, z3, d_acc])
    outs = states + [f"{g}:{ax}" for g in ("a:E", "a:cm", "y:rel_pos", "y:rel_rot", "y:acc")
                     for ax in AXES]
    return ct.ss(a, b, c, d, inputs=ins, outputs=outs, name="sdof_isolator")


def pd_controller(kp: float, kd: float, ka: float = 0.0, kr: float = 0.0, krd: float = 0.0,
                  force_constant: float = 2.0, tau: float = 1e-3) -> ct.StateSpace:
    """A per-axis PD (plus acceleration feedback) controller for :func:`sdof_isolator`.

    Per translational axis the current is -(kp x + kd x' + ka a)/force_constant with x' from a
    filtered derivative s/(tau s + 1); per rotational axis -(kr theta + krd theta')/kt.
    Inputs ``y:rel_pos:*``, ``y:rel_rot:*``, ``y:acc:*``; outputs ``u:coil1..6``.
    """
    ins = [f"y:rel_pos:{ax}" for ax in AXES] + [f"y:rel_rot:{ax}" for ax in AXES] + [
        f"y:acc:{ax}" for ax in AXES]
    outs = [f"u:coil{i + 1}" for i in range(6)]
    # one derivative-filter state per position/rotation channel: xf' = (-xf + y)/tau
    a = -np.eye(6) / tau
    b = np.hstack([np.eye(6) / tau, np.zeros((6, 3))])
    # derivative = (y - xf)/tau
    gains_p = np.array([kp] * 3 + [kr] * 3)
    gains_d = np.array([kd] * 3 + [krd] * 3)
    c = np.diag(gains_d / tau) / force_constant
    d = -np.hstack([np.diag(gains_p + gains_d / tau), np.zeros((6, 3))]) / force_constant
    d[0:3, 6:9] = -ka * np.eye(3) / force_constant
    return ct.ss(a, b, c, d, inputs=ins, outputs=outs, name="pd")


def soft_pd(f_hz: float = 0.004) -> ct.StateSpace:
    """The tests' PD loop for :func:`sdof_isolator`: translational stiffness 20 wn^2 and
    rotational 0.6 wn^2 (wn = 2 pi ``f_hz``), both damped at 0.7."""
    wn = 2 * np.pi * f_hz
    return pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                         krd=2 * 0.7 * 0.6 * wn)


def report_config(requirements: dict | None = None):
    """A minimal config-like object for :func:`aris_ctl.report.pdf.write_report` on
    :func:`sdof_isolator` (20 kg, 0.6 kg m^2)."""
    from types import SimpleNamespace

    flotor = SimpleNamespace(mass=20.0, inertia_matrix=lambda: 0.6 * np.eye(3))
    return SimpleNamespace(name="sdof-fixture", system="mim", units="si", flotor=flotor,
                           requirements=requirements or {}, disturbances={},
                           _meta={"sha256": "ab" * 32, "source": "x.yaml"})


def zero_controller(model: ct.StateSpace) -> ct.StateSpace:
    """A static zero controller from every ``y:*`` output to every ``u:*`` input."""
    y = [n for n in model.output_labels if n.startswith("y:")]
    u = [n for n in model.input_labels if n.startswith("u:")]
    return ct.ss([], [], [], np.zeros((len(u), len(y))), inputs=y, outputs=u, name="zero")
