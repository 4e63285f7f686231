"""LQG synthesis in Hampton's formulation.

Cost ``E[sum_i q_i x_i'x_i + r u'u]`` on the model states (x_a .. x_e) and the coil currents,
process noise (stator acceleration, direct disturbances) and sensor noise of given white-noise
intensities. By separation the controller is an LQR state feedback ``u = -K_lqr xhat`` on a
Kalman filter ``xhat' = A xhat + B u + L_kf (y - C xhat - D22 u)``.

The same problem is an H2 problem on the generalized plant of
:func:`aris_ctl.design.generalized.lqg_generalized_plant` (its closed-loop H2 norm squared is the
LQG cost), which is how the tests check this module against :mod:`aris_ctl.synthesis.h2`: same
closed-loop H2 norm, F = -K_lqr and L = -L_kf. The gains here are computed with python-control
``lqr`` (SLICOT; the filter as the LQR of the dual system), independently of the Hamiltonian
solver of ``h2``.

References
----------
.. [1] R. D. Hampton, C. R. Knospe, M. A. Townsend, "A practical solution to the deterministic
   nonstationary LQR problem for microgravity isolation", and the MIM/ARIS LQG designs.
.. [2] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989 (H2 = LQG).
"""

from __future__ import annotations

import time

import control
import numpy as np

from ..core.errors import AssumptionError
from ..design.plant import PartitionedPlant
from .normalize import normalize
from .result import make_result
from .riccati import check_stabilizable


def lqg_gains(plant: PartitionedPlant) -> dict:
    """LQR gain K (u = -K x) and Kalman gain L of the LQG problem posed by ``plant``.

    Raises
    ------
    AssumptionError
        D11 != 0 (infinite cost), R = D12'D12 or V = D21 D21' singular, (A, B2) not
        stabilizable or (C2, A) not detectable.
    """
    p = plant
    if np.abs(p.D11).max(initial=0.0) > 1e-12:
        raise AssumptionError("lqg: D11 must be 0 (white noise feeding the cost directly "
                              "gives an infinite LQG cost)")
    R = p.D12.T @ p.D12
    V = p.D21 @ p.D21.T
    if np.linalg.matrix_rank(R) < len(p.u):
        raise AssumptionError("lqg: the current weight R = D12'D12 is singular: every coil "
                              "current needs a positive weight")
    if np.linalg.matrix_rank(V) < len(p.y):
        raise AssumptionError("lqg: the sensor noise intensity V = D21 D21' is singular: every "
                              "measurement needs a positive noise intensity")
    check_stabilizable(p.A, p.B2, "lqg")
    check_stabilizable(p.A, p.C2, "lqg", dual=True)
    # solve on the scaled, balanced form (same problem), map the gains back
    normalization = normalize(p, what="lqg")
    q = normalization.plant
    R, V = q.D12.T @ q.D12, q.D21 @ q.D21.T
    K = _lqr_gain(q.A, q.B2, q.C1.T @ q.C1, R, q.C1.T @ q.D12)
    # Kalman filter with cross-covariance = LQR of the dual system (lqe has no cross term)
    L = _lqr_gain(q.A.T, q.C2.T, q.B1 @ q.B1.T, V, q.B1 @ q.D21.T).T
    Ti = np.linalg.inv(normalization.T)
    return {"K_lqr": normalization.Tu @ np.asarray(K) @ Ti,
            "L_kf": normalization.T @ L @ normalization.Ty}


def _lqr_gain(A, B, Q, R, N) -> np.ndarray:
    """Stabilizing LQR gain: SLICOT SB02MD, then scipy's ordered-Schur solver.

    SB02MD refuses some frequency-shaped problems (weight poles from 0.01 Hz to 3 kHz) as
    "poorly scaled" where scipy's solver (balancing, QZ) returns an accurate solution; either
    answer is accepted only if A - BK is stable.
    """
    errors = []
    for method in ("slycot", "scipy"):
        try:
            K, _, E = control.lqr(A, B, Q, R, N, method=method)
        except Exception as exc:  # SLICOT and scipy report several kinds of failure
            errors.append(f"{method}: {str(exc).splitlines()[0]}")
            continue
        if np.max(np.real(E)) < 0:
            return np.asarray(K)
        errors.append(f"{method}: closed loop not stable")
    raise AssumptionError(f"lqg: Riccati equation has no stabilizing solution "
                          f"({'; '.join(errors)}); a jw-axis zero of the cost or noise path")


def lqg_controller(plant: PartitionedPlant, gains: dict) -> tuple[np.ndarray, ...]:
    """Kalman filter + LQR as u = Kc y (positive feedback), D22 handled in the filter."""
    p, K, L = plant, gains["K_lqr"], gains["L_kf"]
    Ak = p.A - p.B2 @ K - L @ p.C2 + L @ p.D22 @ K
    return Ak, L, -K, np.zeros((len(p.u), len(p.y)))


def lqgsyn(plant: PartitionedPlant, allow_unstable: bool = False, **_ignored):
    """LQG controller for the LQG problem posed as a generalized plant.

    Q = C1'C1, R = D12'D12, N = C1'D12 (cost), W = B1 B1', V = D21 D21', cross B1 D21'
    (noise). The closed-loop H2 norm squared is the LQG cost.

    Returns
    -------
    SynthesisResult
        ``info`` holds ``K_lqr`` and ``L_kf``.
    """
    t0 = time.perf_counter()
    gains = lqg_gains(plant)
    K = lqg_controller(plant, gains)
    return make_result(plant, K, "lqg", None, t0, allow_unstable=allow_unstable, info=gains)


def lqg_design(model: control.StateSpace, design, allow_unstable: bool = False):
    """Hampton's LQG from the ``design.lqg`` weights and intensities on the physical model."""
    from ..design.generalized import lqg_generalized_plant

    plant = lqg_generalized_plant(model, design)
    return lqgsyn(plant, allow_unstable=allow_unstable), plant
