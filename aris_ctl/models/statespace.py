"""From the second-order equations (R1) to the 15-state models of the MIM seed.

Base state x = [rho, rho_dot, x_c]. With rho_ddot = M^-1 (G w - K rho - D rho_dot):

* acceleration of a flotor point E at r_E (inertial, stator angular velocity negligible):
  a_E = point_map(r_E) (rho_ddot + [a_in; alpha_in])        (MIM seed eqs. 11, 49)
* acceleration filter (eq. 92): x_c_dot = -w_h x_c + w_h a_E, so that
  x_c = w_h/(s + w_h) a_E (eq. 93) ~ a_E for w << w_h (eq. 94).

State sets (eq. 96 order x_a, x_b, x_c, x_d, x_e; Euler-parameter vector beta = theta/2 for
small angles, eqs. 26-30, 203-204):

* ``mim`` (eqs. 97-101, the "R" states): x_a = displacement of the umbilical flotor point F_u
  (eq. 16: x_a = dp + theta x r_Fu), x_b = its rate (eq. 17);
* ``mim2`` (eqs. 118-127, the "C" states of MIM-2): x_a = displacement of the mass center,
  x_b its rate. Eqs. 115-116 linearized: x_a^R = x_a^C + 2 x_d x r_Fu and
  x_b^R = x_b^C + 2 x_e x r_Fu; x_c, x_d, x_e are shared (eqs. 109-111). The ``mim2`` model
  is built from the ``mim`` model by this exact similarity transform, so both have the same
  input-output behaviour.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.constants import AXES
from ..core.signals import to_ct_list
from .kinematics import point_map, rotation_map, skew
from .rigid import SecondOrderModel

STATE_GROUPS = ("x_a", "x_b", "x_c", "x_d", "x_e")


def state_names() -> list[str]:
    return [f"{g}.{a}" for g in STATE_GROUPS for a in AXES]


def base_matrices(model: SecondOrderModel, accel_point, filter_corner):
    """A, B of the base state [rho, rho_dot, x_c] and the rho_ddot and a_E maps."""
    n_in = model.forcing.shape[1]
    minv = np.linalg.inv(model.mass)
    acc_state = np.hstack([-minv @ model.stiffness, -minv @ model.damping, np.zeros((6, 3))])
    acc_input = minv @ model.forcing
    base_sel = np.zeros((6, n_in))
    for k, name in enumerate(model.input_names):
        if name.startswith("w.a_in.") or name.startswith("w.alpha_in."):
            axis = AXES.index(name[-1])
            base_sel[axis + (3 if "alpha" in name else 0), k] = 1.0
    pe = point_map(accel_point)
    a = np.zeros((15, 15))
    a[:6, 6:12] = np.eye(6)
    a[6:12] = acc_state
    a[12:15] = filter_corner * (pe @ acc_state)
    a[12:15, 12:15] -= filter_corner * np.eye(3)
    b = np.zeros((15, n_in))
    b[6:12] = acc_input
    b[12:15] = filter_corner * pe @ (acc_input + base_sel)
    return a, b, acc_state, acc_input, base_sel


def state_transform(point) -> np.ndarray:
    """T with z = T x, from x = [rho, rho_dot, x_c] to z = [x_a, x_b, x_c, x_d, x_e].

    x_a is the displacement of the flotor point at ``point`` (relative to F*_h).
    """
    t = np.zeros((15, 15))
    pm = point_map(point)
    t[0:3, 0:6] = pm
    t[3:6, 6:12] = pm
    t[6:9, 12:15] = np.eye(3)
    t[9:12, 0:6] = 0.5 * rotation_map()
    t[12:15, 6:12] = 0.5 * rotation_map()
    return t


def mim_to_mim2(umbilical_point) -> np.ndarray:
    """T_CR with z_C = T_CR z_R (inverse of eqs. 115-116, linearized)."""
    t = np.eye(15)
    # x_a^C = x_a^R - 2 x_d x r_Fu = x_a^R + 2 skew(r_Fu) x_d, and likewise for the rates.
    t[0:3, 9:12] = 2.0 * skew(umbilical_point)
    t[3:6, 12:15] = 2.0 * skew(umbilical_point)
    return t


def output_rows(model: SecondOrderModel, acc_state, acc_input, base_sel, points: dict,
                position_point, accel_point):
    """Output names and C, D rows in the base state (docs/conventions.md)."""
    names, rows_c, rows_d = [], [], []
    n_in = model.forcing.shape[1]

    def add(prefix, c, d):
        if isinstance(prefix, str):
            names.extend(f"{prefix}.{a}" for a in AXES)
        else:
            names.extend(prefix)
        rows_c.append(c)
        rows_d.append(d)

    for label, r in {"E": accel_point, "cm": np.zeros(3), **points}.items():
        pm = point_map(r)
        add(f"a.{label}", pm @ acc_state, pm @ (acc_input + base_sel))
    zero_d = np.zeros((3, n_in))
    pos = np.zeros((3, 15))
    pos[:, :6] = point_map(position_point)
    add("y.rel_pos", pos, zero_d)
    rot = np.zeros((3, 15))
    rot[:, :6] = rotation_map()
    add("y.rel_rot", rot, zero_d)
    pe = point_map(accel_point)
    add("y.acc", pe @ acc_state, pe @ (acc_input + base_sel))
    for extra in model.extra_outputs:
        if not extra.names:
            continue
        c = np.zeros((len(extra.names), 15))
        c[:, :6] = extra.on_position
        c[:, 6:12] = extra.on_velocity
        d = extra.on_input if extra.on_input is not None else np.zeros((len(extra.names), n_in))
        add(list(extra.names), c, d)
    return names, np.vstack(rows_c), np.vstack(rows_d)


@dataclass(frozen=True)
class NamedMatrices:
    """A, B, C, D with python-control style signal names (``u:coil1``), without python-control.

    The attributes a :class:`control.StateSpace` reader of a model uses (``A`` .. ``D``,
    ``state_labels``, ``input_labels``, ``output_labels``, ``nstates``, ``name``), so that
    ``build-model`` need not import python-control (scipy.signal, matplotlib); ``to_control``
    gives the StateSpace.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_labels: list[str]
    input_labels: list[str]
    output_labels: list[str]
    name: str

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    def to_control(self):
        import control as ct

        return ct.ss(self.A, self.B, self.C, self.D, inputs=self.input_labels,
                     outputs=self.output_labels, states=self.state_labels, name=self.name)


def build_statespace(model: SecondOrderModel, accel_point, filter_corner, state_point,
                     position_point, points: dict, name: str) -> NamedMatrices:
    """Named state-space matrices in the state set whose x_a is at ``state_point``."""
    a, b, acc_state, acc_input, base_sel = base_matrices(model, accel_point, filter_corner)
    out_names, c, d = output_rows(model, acc_state, acc_input, base_sel, points,
                                  position_point, accel_point)
    t = state_transform(state_point)
    tinv = np.linalg.inv(t)
    az, bz, cz = t @ a @ tinv, t @ b, c @ tinv
    states = state_names()
    c_states = np.eye(15)
    all_c = np.vstack([c_states, cz])
    all_d = np.vstack([np.zeros((15, b.shape[1])), d])
    outputs = [f"x.{s}" for s in states] + out_names
    return NamedMatrices(az, bz, all_c, all_d, to_ct_list(states),
                         to_ct_list(model.input_names), to_ct_list(outputs), name)


def transform_states(sys, t: np.ndarray, name: str):
    """Similarity transform z' = T z of a named StateSpace, keeping the signal names.

    The ``x.<state>`` outputs keep meaning "the state of the new set", so their rows are reset
    to the identity. A :class:`NamedMatrices` gives a NamedMatrices, anything else (a
    :class:`control.StateSpace`) a StateSpace.
    """
    tinv = np.linalg.inv(t)
    c = sys.C @ tinv
    n = sys.nstates
    c[:n] = np.eye(n)
    out = NamedMatrices(t @ sys.A @ tinv, t @ sys.B, c, sys.D, list(sys.state_labels),
                        list(sys.input_labels), list(sys.output_labels), name)
    return out if isinstance(sys, NamedMatrices) else out.to_control()
