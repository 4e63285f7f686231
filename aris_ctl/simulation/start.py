"""Where a nonlinear run starts for ``start: steady``: the linear model's sinusoidal steady
state at t = 0 mapped onto the nonlinear state [q, u] about the static equilibrium."""

from __future__ import annotations

import numpy as np

from ..core.constants import AXES


def steady_start(model, x_eq, plant, bvec, coef, s) -> np.ndarray:
    """The nonlinear state at t = 0 of a ``start: steady`` run: the equilibrium plus the
    linear model's sinusoidal steady state at t = 0 (``x_a``, ``x_b``, theta = 2 ``x_d``,
    omega = 2 ``x_e``), mapped to q, u through the Jacobians of theta(q) and omega(q, u)
    at the equilibrium (exact to first order: the run starts O(amplitude^2) off the
    nonlinear steady state, as the nonlinear response differs from the linear one)."""
    from ..analysis.scenario_response import exponential_response
    from ..core.signals import from_ct_list

    sys = plant.system
    y0 = exponential_response(np.asarray(sys.A), np.asarray(sys.B) @ bvec, np.asarray(sys.C),
                              np.asarray(sys.D) @ bvec, np.zeros(1), coef, s, steady=True)[0]
    names = from_ct_list(sys.output_labels)

    def state(prefix):
        return y0[[names.index(f"{prefix}.{a}") for a in AXES]]

    return state_from_linear(model, x_eq, *(state(f"x.{g}") for g in ("x_a", "x_b", "x_d",
                                                                       "x_e")))


def state_from_linear(model, x_eq, x_a, x_b, x_d, x_e) -> np.ndarray:
    """The nonlinear state [q, u] of the equilibrium ``x_eq`` plus the linear (``mim2``)
    state increments x_a, x_b (mass centre displacement, rate), theta = 2 x_d, omega = 2 x_e,
    mapped to q, u through the Jacobians of theta(q) and omega(q, u) at the equilibrium
    (exact to first order)."""
    q_eq, h = x_eq[:6], 1e-6
    theta_of = model.derivation.theta
    d_theta = np.column_stack([(np.ravel(theta_of(q_eq + h * e)) -
                                np.ravel(theta_of(q_eq - h * e))) / (2 * h)
                               for e in np.eye(6)[3:]])
    d_omega = np.column_stack([np.ravel(model.derivation.omega(q_eq, np.r_[0, 0, 0, e]))
                               for e in np.eye(3)])   # omega is linear in u
    q0 = q_eq + np.r_[x_a, np.linalg.solve(d_theta, 2 * np.asarray(x_d))]
    u0 = np.r_[x_b, np.linalg.solve(d_omega, 2 * np.asarray(x_e))]
    return np.concatenate([q0, u0])
