"""A scenario on the closed loop with every coil current clipped at its limit.

The loop of :func:`saturated_run` (plant ``(A, B, C, D)``, controller ``(A_k, B_k, C_k, D_k)``,
u the coil currents, y the measurements, w(t) = r(t) b_w the scenario's input, r(t) =
Re(c e^{st}))::

    x'   = A x + B_u sat(u) + r B b_w
    x_k' = A_k x_k + B_k y,   y = C_y x + D_yu sat(u) + r D_yw b_w
    u    = C_k x_k + D_k y

is, in z = [x; x_k], ``z' = M z + N sat(u) + r e`` with ``u = sat(K_z z + D_k D_yu sat(u) +
r D_k D_yw b_w)``: two products with fixed matrices per evaluation (:class:`SaturatedLoop`).

The loop is stiff (the design controllers have poles from 1e-2 to 3e3 rad/s) and LSODA then
needs the Jacobian; a finite-difference one costs n + 1 evaluations each time it is formed
(the ARIS h2 loop: 630 000 evaluations, 27 s, for a 60 s push-off). It is exact and cheap
here: between the instants a current reaches or leaves its limit the loop is linear, and with
F the coils inside their limits (u_S of the others is constant)::

    du_F/dz = (I - (D_k D_yu)_FF)^-1 (K_z)_F,   J = M + N_F du_F/dz.

That linearity also gives the exact solution, one matrix exponential per mode of the coils:
:mod:`.saturated_exact`, which :func:`saturated_states` uses where the currents reach their
limit at the samples (LSODA elsewhere, and where the exact method does not apply).

References
----------
.. [1] A. C. Hindmarsh, "ODEPACK, a systematized collection of ODE solvers", in Scientific
   Computing, North-Holland 1983 (LSODA with a user Jacobian, JT = 1).
"""

from __future__ import annotations

import cmath

import numpy as np

from ..core.lti import abcd
from ..core.ode import IntegrationError, lsoda
from ..core.signals import from_ct_list
from .timedomain import _resolve, _result

RTOL, ATOL = 1e-8, 1e-12   # LSODA's tolerances (ATOL: the plant's states, SI units)
CONTROLLER_ATOL = 0.1      # the controller states' tolerance, norm-wise (loop_atol)


class SaturatedLoop:
    """Right-hand side, Jacobian and currents of the saturated loop (module docstring).

    Parameters
    ----------
    plant : tuple
        ``(A, B_u, B_w b_w, C_y, D_yu, D_yw b_w)`` of the model: B_w b_w and D_yw b_w are the
        scenario's input vector through the model's B and the measured rows of its D.
    controller : tuple
        ``(A_k, B_k, C_k, D_k)``.
    limit : float
        Current limit (A), the same for every coil.
    """

    def __init__(self, plant, controller, limit: float):
        a, bu, bw, cy, dyu, dyw = plant
        ak, bk, ck, dk = controller
        n, nk = a.shape[0], ak.shape[0]
        self.n, self.limit = n, float(limit)
        self.M = np.block([[a, np.zeros((n, nk))], [bk @ cy, ak]])
        self.N = np.vstack([bu, bk @ dyu])
        self.e = np.concatenate([bw, bk @ dyw])
        self.Kz = np.hstack([dk @ cy, ck])      # u before the feedthrough of sat(u)
        self.ku = dk @ dyu                       # u's own feedthrough: D_k D_yu
        self.kw = dk @ dyw
        self.implicit = bool(np.any(self.ku))
        self._MK = np.vstack([self.M, self.Kz])

    def _clip(self, u):
        return np.minimum(np.maximum(u, -self.limit), self.limit)

    def currents(self, z, r: float):
        """sat(u) at state z and input level r: the fixed point of u = sat(K_z z + D_k D_yu u
        + r D_k D_yw b_w) (a contraction: ||D_k D_yu|| < 1, checked by the caller)."""
        v = self.Kz @ z + r * self.kw
        if not self.implicit:
            return self._clip(v)
        u = self._clip(v)
        for _ in range(50):
            u_new = self._clip(v + self.ku @ u)
            if (np.abs(u_new - u) <= 1e-15 + 1e-12 * np.abs(u)).all():
                return u_new
            u = u_new
        return u

    def rhs(self, z, r: float):
        if self.implicit:
            return self.M @ z + self.N @ self.currents(z, r) + r * self.e
        v = self._MK @ z   # M z and K_z z in one product (~10 us a call, 184 000 calls)
        n = len(z)
        return v[:n] + self.N @ self._clip(v[n:] + r * self.kw) + r * self.e

    def free_currents(self) -> np.ndarray:
        """G with u = G [z; r] when no coil is at its limit: (I - D_k D_yu)^-1 [K_z, k_w]."""
        g = np.hstack([self.Kz, self.kw[:, None]])
        return np.linalg.solve(np.eye(len(self.kw)) - self.ku, g) if self.implicit else g

    def jacobian(self, z, r: float):
        """d rhs / dz: M plus the feedback through the coils inside their limits."""
        return self.jacobian_with(np.abs(self.currents(z, r)) < self.limit)

    def jacobian_with(self, free):
        """d rhs / dz with the coils ``free`` (a mask) inside their limits."""
        if not free.any():
            return self.M
        kz = self.Kz[free]
        if self.implicit:
            kz = np.linalg.solve(np.eye(int(free.sum())) - self.ku[np.ix_(free, free)], kz)
        return self.M + self.N[:, free] @ kz


def _linear_steady_state(loop: SaturatedLoop, coef, s) -> np.ndarray:
    """z at t = 0 of the unsaturated loop's sinusoidal steady state (``start: steady``):
    Re(c (sI - A_cl)^-1 B_cl) with A_cl the loop's Jacobian with no coil at its limit."""
    a_cl, b_cl = _free_loop(loop)
    return np.real(coef * np.linalg.solve(s * np.eye(len(a_cl)) - a_cl, b_cl.astype(complex)))


def _free_loop(loop: SaturatedLoop) -> tuple[np.ndarray, np.ndarray]:
    """(A_cl, B_cl) of the loop with no coil at its limit: z' = A_cl z + r B_cl."""
    g = loop.free_currents()
    return loop.M + loop.N @ g[:, :-1], loop.e + loop.N @ g[:, -1]


def saturated_run(model, controller, plant, scenario, limit: float):
    """The scenario with every coil current clipped at +-``limit`` (nonlinear loop).

    Integrated by :func:`saturated_states`: exactly, mode by mode of the coils, when the
    currents reach their limit at the samples, else by LSODA with the exact Jacobian (module
    docstring). A controller feedthrough D_k with the accelerometer's D_yu makes u implicit;
    it is solved by fixed-point iteration (a contraction when ||D_k D_yu|| < 1, checked). The
    run starts at rest, or (``start: steady``) at the unsaturated loop's steady state, as
    :func:`~.timedomain.closed_loop_run` does: the two agree while no current reaches the
    limit.

    Parameters
    ----------
    model, controller : control.StateSpace or dict
    plant : ScenarioPlant
    scenario : Scenario
    limit : float

    Returns
    -------
    ClosedLoopRun

    Raises
    ------
    ValueError
        The loop is not well posed (||D_k D_yu|| >= 1) or cannot be integrated.
    """
    from .systems import as_statespace

    m, k = as_statespace(model, "model"), as_statespace(controller, "controller")
    scenario, bw, coef, s = _resolve(m, plant, scenario)
    loop, iu = _loop_of(m, k, bw, limit)

    t = scenario.time()
    z = saturated_states(loop, scenario, coef, s)
    r = np.real(coef * np.exp(s * t))
    u_t = np.array([loop.currents(zi, ri) for zi, ri in zip(z, r, strict=True)])
    c, d = np.asarray(m.C, float), np.asarray(m.D, float)
    y_all = z[:, :loop.n] @ c.T + u_t @ d[:, iu].T + np.outer(r, d @ bw)
    return _result(scenario, t, from_ct_list(list(m.output_labels)), y_all, u_t,
                   from_ct_list(k.output_labels), limit_fraction(u_t, limit))


def limit_fraction(u_t: np.ndarray, limit: float) -> float:
    """The fraction of samples (rows of ``u_t``) with some coil current at its limit."""
    return float(np.mean(np.any(np.abs(u_t) >= limit * (1 - 1e-9), axis=1)))


def saturated_states(loop: SaturatedLoop, scenario, coef, s, rtol: float = RTOL,
                     atol: float = ATOL, method: str = "exact") -> np.ndarray:
    """The loop's state z (one row per sample of ``scenario.time()``) under the input level
    r(t) = Re(c e^{st}), from rest or (``start: steady``) the unsaturated loop's steady state.

    ``method="exact"`` (the default): when the loop with no coil at its limit has a current
    at or over the limit at some sample, the piecewise-linear loop is integrated exactly
    (:func:`~.saturated_exact.exact_states`: a matrix exponential per mode of the coils, the
    switches located to a quantum of time); on the ARIS h2 loop's base_translation 1.3-1.8 s
    against 3.2-3.7 s, and 200 x closer to a tight reference (currents within 4.8e-5 A, not
    8.9e-3 A). Otherwise -- the currents reach the limit between samples at most, or the
    method does not apply (a grid that is not uniform, a loop too fast for 128 steps a
    sample) -- and with ``method="lsoda"``: LSODA with the exact Jacobian and the tolerances
    of :func:`loop_atol`, through :func:`~aris_ctl.core.ode.lsoda` (odeint: the steps inside
    the compiled solver).

    Raises
    ------
    ValueError
        The loop cannot be integrated.
    """
    from .saturated_exact import NotExact, exact_states

    if method not in ("exact", "lsoda"):
        raise ValueError(f"method must be 'exact' or 'lsoda', not {method!r}")
    t = scenario.time()
    z0 = _linear_steady_state(loop, coef, s) if scenario.start == "steady" \
        else np.zeros(loop.M.shape[0])
    z_free = unsaturated_states(loop, scenario, coef, s)
    if method == "exact" and _reaches_limit(loop, z_free, t, coef, s):
        try:
            return exact_states(loop, t, coef, s, z0)
        except NotExact:
            pass   # LSODA resolves it, to its tolerances
    level = input_level(coef, s)
    tolerances = loop_atol(loop, z_free, rtol, atol)
    try:
        with np.errstate(over="ignore", invalid="ignore"):   # a diverging run: said below
            return lsoda(lambda ti, z: loop.rhs(z, level(ti)), z0, t, rtol, tolerances,
                         jac=lambda ti, z: loop.jacobian(z, level(ti)))
    except IntegrationError as exc:
        raise ValueError(f"the saturated loop could not be integrated: {exc}") from None


def _reaches_limit(loop: SaturatedLoop, z_free: np.ndarray | None, t, coef, s) -> bool:
    """Whether the loop with no coil at its limit (``z_free``; None: unstable) has a current
    at or over the limit at a sample: then the saturated run switches for long and is
    integrated exactly; else its currents touch the limit between samples at most, and
    LSODA's few steps are the cheaper way (either is accurate: the choice is of speed)."""
    if z_free is None:
        return True
    g = loop.free_currents()
    u = z_free @ g[:, :-1].T + np.outer(np.real(coef * np.exp(s * np.asarray(t))), g[:, -1])
    return bool(np.abs(u).max(initial=0.0) >= loop.limit)


def input_level(coef, s):
    """r(t) = Re(c e^{st}), the scenario's input level, as a function of a scalar t: cmath,
    not numpy, for the integrators' right-hand sides (184 000 calls on base_translation)."""
    c, p = complex(coef), complex(s)

    def level(t: float) -> float:
        return (c * cmath.exp(p * t)).real

    return level


def unsaturated_states(loop: SaturatedLoop, scenario, coef, s) -> np.ndarray | None:
    """The state z of the loop with no coil at its limit (exact:
    :func:`~.scenario_response.exponential_response`), one row per sample; None when that
    loop is unstable (its states, growing without bound, give no scale to the saturated
    run's, which the limits may hold)."""
    from .scenario_response import exponential_response

    a_cl, b_cl = _free_loop(loop)
    if a_cl.size and np.max(np.linalg.eigvals(a_cl).real) >= 0:
        return None
    size = len(a_cl)
    return exponential_response(a_cl, b_cl, np.eye(size), np.zeros(size), scenario.time(),
                                coef, s, steady=scenario.start == "steady")


def loop_atol(loop: SaturatedLoop, z_free: np.ndarray | None, rtol: float,
              atol: float) -> np.ndarray:
    """Absolute tolerances of the loop state [x, x_k]: ``atol`` on the plant's states, and a
    norm-wise one on the controller's, CONTROLLER_ATOL x ``rtol`` x the largest controller
    state of the unsaturated run ``z_free`` (never below ``atol``; ``atol`` on every state
    when ``z_free`` is None: an unstable unsaturated loop, :func:`unsaturated_states`).

    A design controller's realization has states of very different sizes (the ARIS h2
    controller on sine_moment: 2e-7 to 5), and a componentwise tolerance asks for accuracy
    on the small ones that no output needs: their steps set LSODA's (that run took 95 135
    evaluations, 11 951 norm-wise; every shipped ARIS and MIM scenario 1.3 to 8 x fewer, the
    runs agreeing to 1.1e-6 of their peaks). Each state's error is then a fraction of
    ``rtol`` of the controller's largest state, the relative accuracy of the outputs it forms
    (u = C_k x_k + D_k y) either way.
    """
    scale = 0.0 if z_free is None else float(np.abs(z_free[:, loop.n:]).max(initial=0.0))
    n_k = loop.M.shape[0] - loop.n
    return np.concatenate([np.full(loop.n, atol),
                           np.full(n_k, max(CONTROLLER_ATOL * rtol * scale, atol))])


def _loop_of(m, k, bw, limit) -> tuple[SaturatedLoop, list[int]]:
    """The :class:`SaturatedLoop` of model ``m`` and controller ``k`` (closed by name) and the
    model's input columns of the coils."""
    ins, outs = list(m.input_labels), list(m.output_labels)
    iu, iy = [ins.index(n) for n in k.output_labels], [outs.index(n) for n in k.input_labels]
    a, b, c, d = (np.asarray(x, float) for x in (m.A, m.B, m.C, m.D))
    ak, bk, ck, dk = abcd(k)
    dyu = d[np.ix_(iy, iu)]
    if dk.size and np.linalg.norm(dk @ dyu, 2) >= 1:
        raise ValueError("controller feedthrough x accelerometer feedthrough >= 1: "
                         "the saturated loop is not well posed")
    plant = (a, b[:, iu], b @ bw, c[iy], dyu, d[iy] @ bw)
    return SaturatedLoop(plant, (ak, bk, ck, dk), limit), iu
