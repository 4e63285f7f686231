"""Optimal H2 synthesis by two algebraic Riccati equations.

The plant is first brought to normal form (:func:`~aris_ctl.synthesis.normalize.normalize`):
D22 is loop-shifted away, D12 and D21 are scaled to orthonormal columns/rows and the states are
balanced. With F = -(B2'X + D12'C1) and L = -(Y C2' + B1 D21') the optimal controller is the
observer-based ``xk' = (A + B2 F + L C2) xk - L y, u = F xk`` (u = K y, positive feedback).

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 831-847, 1989.
.. [2] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   ch. 14 (H2 optimal control, the general case with cross terms).
"""

from __future__ import annotations

import time

import numpy as np

from ..core.errors import AssumptionError, SynthesisError
from ..design.plant import PartitionedPlant
from .normalize import Normalization, normalize
from .result import make_result
from .riccati import check_stabilizable, hamiltonian, ric

# D11 is cancellable when the part no feedthrough reaches is this small relative to D11 itself
# (an absolute floor called an uncancellable D11 of 1e-11 cancellable, and the design's H2
# norm was then infinite)
D11_CANCEL_RTOL = 1e-9


def check_h2_assumptions(plant: PartitionedPlant, what: str = "h2",
                         cancel_d11: bool = False, pbh: bool = True) -> Normalization:
    """Check the standing assumptions of the H2 problem; return the normal form.

    With ``cancel_d11`` a nonzero D11 is accepted here (see :func:`fold_d11`: it must be
    cancellable by a controller feedthrough, D11 + D12 Dk D21 = 0). With ``pbh=False`` the
    stabilizability/detectability tests are left to the caller (:func:`check_h2_pbh`).

    Raises
    ------
    AssumptionError
        Naming the assumption that fails: D11 = 0, D12 full column rank, D21 full row rank,
        (A, B2) stabilizable, (C2, A) detectable, no imaginary-axis zeros of P12 or P21.
    """
    d11 = float(np.abs(plant.D11).max(initial=0.0))
    if d11 > 1e-12 and not cancel_d11:
        raise AssumptionError(_d11_message(plant, d11, what))
    normalization = normalize(plant, what=what)
    if pbh:
        check_h2_pbh(normalization.plant, what)
    return normalization


def check_h2_pbh(p: PartitionedPlant, what: str = "h2") -> None:
    """(A, B2) stabilizable and (C2, A) detectable (PBH, one eigenvalue computation of A).

    Raises
    ------
    AssumptionError
        Naming the modes the control inputs cannot reach or the measurements do not see.
    """
    ev = np.linalg.eigvals(p.A) if p.A.size else np.zeros(0)
    check_stabilizable(p.A, p.B2, what, eigenvalues=ev)
    check_stabilizable(p.A, p.C2, what, dual=True, eigenvalues=ev)


def _d11_message(plant: PartitionedPlant, d11: float, what: str) -> str:
    """Why D11 != 0 is refused: whether a controller feedthrough could cancel it or not."""
    P12 = plant.D12 @ np.linalg.pinv(plant.D12)
    P21 = np.linalg.pinv(plant.D21) @ plant.D21
    resid = float(np.abs(plant.D11 - P12 @ plant.D11 @ P21).max(initial=0.0))
    head = f"{what}: D11 must be 0 on the H2 channel (max |D11| = {d11:.3g})"
    if resid <= D11_CANCEL_RTOL * d11:
        return (head + "; here a controller feedthrough can cancel it (D11 + D12 Dk D21 = 0 "
                "is solvable): call h2syn(plant, cancel_d11=True) to fold it into the design, "
                "or use strictly proper weights on that path")
    return (head + ": w feeds z directly and no controller feedthrough can cancel it "
            f"(D11 + D12 Dk D21 = 0 has no solution; residual {resid:.3g}), so every "
            "closed-loop H2 norm is infinite; use strictly proper weights on that path")


def fold_d11(normalization: Normalization, what: str = "h2") -> np.ndarray | None:
    """Cancel D11 != 0 by the only feedthrough that makes the H2 norm finite.

    On the normal form (D12'D12 = I, D21 D21' = I, D22 = 0) a controller with feedthrough Dk
    gives the closed-loop feedthrough D11 + D12 Dk D21, which must vanish for a finite H2
    norm; its only solution is Dk0 = -D12' D11 D21' and it exists iff
    (I - D12 D12') D11 = 0 and D11 (I - D21' D21) = 0. The static loop u = Dk0 y + v is folded
    into ``normalization.plant`` in place (D11 becomes 0, the rest stays in normal form) and Dk0 is
    returned, to be added to the controller found for the folded plant (None if D11 = 0).

    Raises
    ------
    AssumptionError
        D11 != 0 and no controller feedthrough cancels it: the H2 norm is infinite for every
        controller.
    """
    p = normalization.plant
    d11 = float(np.abs(p.D11).max(initial=0.0))
    if d11 <= 1e-12:
        return None
    Dk0 = -p.D12.T @ p.D11 @ p.D21.T
    resid = float(np.abs(p.D11 + p.D12 @ Dk0 @ p.D21).max(initial=0.0))
    if resid > D11_CANCEL_RTOL * d11:
        raise AssumptionError(f"{what}: D11 must be 0 on the H2 channel (max |D11| = "
                              f"{d11:.3g}): w feeds z directly and no controller feedthrough "
                              "can cancel it (D11 + D12 Dk D21 = 0 has no solution; residual "
                              f"{resid:.3g}), so every closed-loop H2 norm is infinite; use "
                              "strictly proper weights on that path")
    normalization.plant = p.with_blocks(A=p.A + p.B2 @ Dk0 @ p.C2, B1=p.B1 + p.B2 @ Dk0 @ p.D21,
                               C1=p.C1 + p.D12 @ Dk0 @ p.C2, D11=np.zeros_like(p.D11))
    return Dk0


def h2_riccati(p: PartitionedPlant, what: str = "h2") -> dict:
    """X, Y, F, L of a plant in normal form.

    Raises
    ------
    AssumptionError
        A Hamiltonian has imaginary-axis eigenvalues: with stabilizability/detectability
        checked, P12 (control -> performance) or P21 (disturbance -> measurement) has a zero on
        the imaginary axis.
    """
    try:
        X = ric(hamiltonian(p.A, p.B2, p.C1.T @ p.C1, None, p.C1.T @ p.D12))
    except SynthesisError:
        raise AssumptionError(f"{what}: P12 = [A - jwI, B2; C1, D12] loses rank on the "
                              "imaginary axis (a control-to-performance zero on the jw axis; "
                              "e.g. an integrator in the plant not weighted in z)") from None
    try:
        Y = ric(hamiltonian(p.A.T, p.C2.T, p.B1 @ p.B1.T, None, p.B1 @ p.D21.T))
    except SynthesisError:
        raise AssumptionError(f"{what}: P21 = [A - jwI, B1; C2, D21] loses rank on the "
                              "imaginary axis (a disturbance-to-measurement zero on the jw "
                              "axis)") from None
    F = -(p.B2.T @ X + p.D12.T @ p.C1)
    L = -(Y @ p.C2.T + p.B1 @ p.D21.T)
    return {"X": X, "Y": Y, "F": F, "L": L}


def h2_controller(p: PartitionedPlant, sol: dict) -> tuple[np.ndarray, ...]:
    """Observer-based optimal controller of a normal-form plant."""
    F, L = sol["F"], sol["L"]
    Ak = p.A + p.B2 @ F + L @ p.C2
    return Ak, -L, F, np.zeros((F.shape[0], L.shape[1]))


def h2syn(plant: PartitionedPlant, allow_unstable: bool = False, cancel_d11: bool = False,
          **_ignored):
    """Optimal H2 controller of a general plant.

    Parameters
    ----------
    plant : PartitionedPlant
        Any plant (D22 != 0 and unnormalized D12, D21 allowed).
    allow_unstable : bool
        Return the result even if the closed loop is unstable.
    cancel_d11 : bool
        Accept D11 != 0 when a controller feedthrough cancels it (:func:`fold_d11`); by
        default D11 = 0 is a standing assumption and a nonzero D11 is refused with a message
        that says whether it could be cancelled.

    Returns
    -------
    SynthesisResult
        ``info`` holds the state-feedback gain ``F`` and the filter gain ``L`` in the original
        coordinates (u = F x for the normalized... see :func:`h2_gains`).

    Raises
    ------
    AssumptionError
        A standing assumption fails (which one is said in words).
    UnstableDesign
        The closed loop is not stable.

    Notes
    -----
    The verification is what an H2 design needs: the closed loop rebuilt from the plant and
    the controller, its stability and its H2 norm (one real Schur form, :func:`make_result`);
    its H-infinity norm is computed only when ``hinf_norm`` is first read. The PBH tests of
    stabilizability/detectability run only when the design fails or its closed loop is
    unstable (they come first then, so the same AssumptionError is raised as before): a
    stable closed loop proves (A, B2) stabilizable and (C2, A) detectable.
    """
    t0 = time.perf_counter()
    normalization = check_h2_assumptions(plant, cancel_d11=cancel_d11, pbh=False)
    normal_form = normalization.plant
    try:
        result = _h2_design(plant, normalization, t0, allow_unstable)
    except Exception:
        check_h2_pbh(normal_form)  # a failing standing assumption is said as such, first
        raise
    if not result.closed_loop_stable:
        check_h2_pbh(normal_form)
    return result


def _h2_design(plant: PartitionedPlant, normalization: Normalization, t0: float,
               allow_unstable: bool):
    """Riccati solves, controller, closed-loop verification (stability and H2 norm)."""
    Dk0 = fold_d11(normalization)
    sol = h2_riccati(normalization.plant)
    Ak, Bk, Ck, Dk = h2_controller(normalization.plant, sol)
    if Dk0 is not None:  # D11 != 0 cancelled by the controller feedthrough
        Dk = Dk + Dk0
    K = normalization.controller((Ak, Bk, Ck, Dk))
    info = h2_gains(normalization, sol)
    if Dk0 is not None:
        info["d11_feedthrough"] = normalization.Tu @ Dk0 @ normalization.Ty
    return make_result(plant, K, "h2", None, t0, allow_unstable=allow_unstable, info=info)


def h2_gains(normalization: Normalization, sol: dict) -> dict:
    """Gains in the original coordinates: u = F x (state feedback, with y0 = y - D22 u)
    and the filter gain L with xhat' = ... + L (C2 xhat - y0)."""
    T = normalization.T          # diagonal (state balancing)
    F = normalization.Tu @ sol["F"] / np.diag(T)[None, :]
    L = T @ sol["L"] @ normalization.Ty
    return {"F": F, "L": L}
