"""LSODA on a sample grid, the whole integration inside the compiled solver.

:func:`scipy.integrate.odeint` runs ODEPACK's LSODA over every sample and calls Python only
for the right-hand side and the Jacobian; ``solve_ivp(method="LSODA")`` drives the same
solver one step per Python call (with its dense output and event handling around each). On
this project's runs that driver is 20-30 % of the time: the ARIS saturated loop's
base_translation (115 000 steps) 3.4 s against 4.7 s, the same evaluations.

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
        With LSODA's message.
    """
    import warnings

    from scipy.integrate import ODEintWarning, odeint

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ODEintWarning)   # its message is raised below
        x, info = odeint(fun, np.asarray(x0, float), np.asarray(t, float), Dfun=jac,
                         tfirst=True, rtol=rtol, atol=atol, mxstep=MXSTEP, full_output=True)
    if info["message"] != SUCCESS:
        raise IntegrationError(info["message"].strip())
    return x
