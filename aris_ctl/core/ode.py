"""LSODA on a sample grid, the whole integration inside the compiled solver.

:func:`scipy.integrate.odeint` runs ODEPACK's LSODA over every sample and calls Python only
for the right-hand side and the Jacobian; ``solve_ivp(method="LSODA")`` drives the same
solver one step per Python call (with its dense output and event handling around each). That
driver costs where steps are many and cheap: the ARIS saturated loop's base_translation
(115 000 steps) 3.4 s against 4.7 s, the same evaluations; the nonlinear open loop's
quasi_steady (9 800 steps of 0.27 ms right-hand sides) ~0.2 s of 3.7 s.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 3)
>>> x = lsoda(lambda t, x: -x, np.array([1.0]), t, rtol=1e-10, atol=1e-12)
>>> bool(np.allclose(x[:, 0], np.exp(-t), rtol=1e-8))
True

References
----------
.. [1] A. C. Hindmarsh, "ODEPACK, a systematized collection of ODE solvers", in Scientific
   Computing, North-Holland 1983; L. Petzold, "Automatic selection of methods for solving
   stiff and nonstiff systems of ordinary differential equations", SIAM J. Sci. Stat.
   Comput. 4 (1983) (LSODA).
"""

from __future__ import annotations

import numpy as np

# LSODA steps allowed between two samples: no limit in effect (solve_ivp has none); the ARIS
# saturated loop's switching takes up to ~200 steps of ~50 us in a 10 ms sample
MXSTEP = 10 ** 7
SUCCESS = "Integration successful."
IMPLICIT_METHODS = ("LSODA", "BDF", "Radau")   # the solve_ivp methods that use a Jacobian


class IntegrationError(ValueError):
    """LSODA stopped before the last sample (its message: excess work, error test failures)."""


def lsoda(fun, x0, t, rtol: float, atol, jac=None) -> np.ndarray:
    """The state at every sample of ``t`` (rows), from ``x0`` at ``t[0]``.

    Parameters
    ----------
    fun : callable
        ``fun(t, x)`` -> dx/dt; an exception it raises ends the run and propagates.
    x0 : array_like
    t : array_like
        Increasing sample times; the run starts at ``t[0]``.
    rtol : float
    atol : float or array_like
        Per state when an array.
    jac : callable, optional
        ``jac(t, x)`` -> d fun / dx (full); LSODA forms it by differences otherwise.

    Raises
    ------
    IntegrationError
        With LSODA's message, or where the state stops being finite.
    """
    import warnings

    from scipy.integrate import ODEintWarning, odeint

    t = np.asarray(t, float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ODEintWarning)   # its message is raised below
        x, info = odeint(fun, np.asarray(x0, float), t, Dfun=jac,
                         tfirst=True, rtol=rtol, atol=atol, mxstep=MXSTEP, full_output=True)
    if info["message"] != SUCCESS:
        raise IntegrationError(info["message"].strip())
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():   # a NaN right-hand side passes LSODA's error test: "successful"
        raise IntegrationError(f"the state is not finite from t = {t[np.argmax(bad)]:.6g}")
    return x


def integrate(fun, x0, t_span, t_eval, method: str, rtol: float, atol: float, jac=None):
    """(t, x with a row per sample, message) of ``fun(t, x)`` from ``x0`` at ``t_span[0]``.

    LSODA on a sample grid runs through :func:`lsoda` (the module docstring); any other
    method, or no ``t_eval``, through ``solve_ivp`` (``jac`` only to its implicit methods).

    Raises
    ------
    IntegrationError
        The solver stopped early.
    """
    from scipy.integrate import solve_ivp

    if method == "LSODA" and t_eval is not None:
        t_eval = np.asarray(t_eval, float)
        head = t_eval.size == 0 or t_span[0] < t_eval[0]   # odeint starts at its first time
        grid = np.concatenate([[t_span[0]], t_eval]) if head else t_eval
        x = lsoda(fun, x0, grid, rtol, atol, jac)
        return t_eval, (x[1:] if head else x), SUCCESS
    sol = solve_ivp(fun, t_span, x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    **({"jac": jac} if jac is not None and method in IMPLICIT_METHODS else {}))
    if not sol.success:
        raise IntegrationError(sol.message)
    return sol.t, sol.y.T, sol.message
