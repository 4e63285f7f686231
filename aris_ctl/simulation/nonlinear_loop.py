"""A controller closed around the nonlinear model: the flight loop's large-motion check.

``simulate --controller`` runs the linear loop exactly and with the coil currents clipped
(:mod:`aris_ctl.analysis.saturated`); this module closes the same controller, with the same
clip, around the nonlinear Kane model of :mod:`.nonlinear` (ARIS with its assembly chains,
finite rotations, the umbilicals' nonlinear kinematics)::

    x'   = f(x, w(t) + sat(u)),            x = [q, u_flotor] (12)
    x_k' = A_k x_k + B_k y,   u = C_k x_k + D_k y
    y    = [y.rel_pos, y.rel_rot, y.acc](x, sat(u)) - the same at the equilibrium

The measurements are those of the linear model (:mod:`aris_ctl.models.statespace`) taken
on the nonlinear state: the relative displacement of the position point (q[:3] + (R - I) b),
the rotation vector theta(q) (eq. 51) and the inertial acceleration of E, each about the
static equilibrium under the biases (the linear model's ``model.bias: shift``). Without
biases its difference from the linear loop falls with the amplitude, as the nonlinearity's
does (``tests/test_nonlinear_loop.py``); with them it also keeps the linearization about the
biased pose, which the linear model does not have. The shipped ARIS h2 crew_pushoff peaks at
1.775 mm against the linear loop's 1.755 (+1.1 %); without the biases at 1.772 (+0.96 %):
most of it is the motion's own nonlinearity (the rack moves ~4 mm). A controller
feedthrough from y.acc, which sees the currents, makes u implicit; it is solved by
fixed-point iteration as in the linear saturated loop.

The loop is stiff (controller poles to ~3e3 rad/s); LSODA gets the Jacobian of the loop
linearized once at the equilibrium (finite differences of f and y in x and the currents),
with the coils at their limits cut out of the feedback at each call
(:meth:`~aris_ctl.analysis.saturated.SaturatedLoop.jacobian_with`): the Newton iterations
need only an approximation, the error test sets the accuracy. The controller's states get
the norm-wise tolerance of :func:`~aris_ctl.analysis.saturated.loop_atol` (a componentwise
one made LSODA re-form its Jacobian every 6 evaluations: the ARIS h2 crew_pushoff took
19 016 evaluations of the nonlinear model and 13 s, now 1 541 and 1.1 s). Each evaluation
of the ARIS model costs ~0.3 ms (its eight assembly chains compiled,
:mod:`aris_ctl.models.chain_kernel`), and the CLI run 4-9 s against 2-3 s without it: the
loop runs only when asked (``simulate --controller K --nonlinear``).
The run ends where the flotor leaves the model's domain (OutOfReach: the ARIS chains' reach,
the MIM ``stops.gap``).
"""

from __future__ import annotations

import numpy as np

from ..analysis.saturated import (
    SaturatedLoop,
    _linear_steady_state,
    input_level,
    limit_fraction,
)
from ..core.constants import AXES
from ..core.errors import ConfigError
from ..core.lti import abcd
from ..core.ode import IntegrationError, integrate
from ..core.signals import from_ct_list
from ..models import sensor_points
from .nonlinear import NonlinearModel
from .start import state_from_linear
from .stops import point_displacements

METHOD = "LSODA"
RTOL, ATOL = 1e-7, 1e-11   # ATOL: the flotor states (m, rad, m/s, rad/s)
MEASURED = [f"y.{g}.{a}" for g in ("rel_pos", "rel_rot", "acc") for a in AXES]


def check_measured(input_labels) -> None:
    """Refuse a controller (its ``input_labels``, colon or dotted names) reading a signal the
    nonlinear loop does not measure.

    Raises
    ------
    ConfigError
        At ``controller``, naming the signals (e.g. the ARIS joint angles y.q1.*).
    """
    unknown = [n for n in from_ct_list(list(input_labels)) if n not in MEASURED]
    if unknown:
        raise ConfigError("controller", "the nonlinear loop measures y.rel_pos, y.rel_rot "
                          "and y.acc only; without --nonlinear the linear loops run", unknown)


class NonlinearLoop:
    """Right-hand side, Jacobian and currents of the controller on the nonlinear model.

    Parameters
    ----------
    config : MimConfig or ArisConfig
    controller : control.StateSpace
        Inputs among :data:`MEASURED` (colon or dotted names), outputs the coils ``u.*``.
    b_model : array
        The scenario's input vector over the model's inputs; w(t) = r(t) b_model.
    limit : float or None
        Current limit (A) of every coil; None: no clip.
    """

    def __init__(self, config, controller, b_model, limit):
        check_measured(controller.input_labels)
        self.model = m = NonlinearModel(config)
        self.x_eq = m.equilibrium()
        self.controller = controller
        ins, outs = from_ct_list(controller.input_labels), from_ct_list(controller.output_labels)
        self.iy = [MEASURED.index(n) for n in ins]
        self.iu = [m.input_names.index(n) for n in outs]
        self.ak, self.bk, self.ck, self.dk = abcd(controller)
        self.acc_fed = bool(np.any(self.dk[:, [k for k, i in enumerate(self.iy) if i >= 6]]))
        self.limit = np.inf if limit is None else float(limit)
        self.b = np.asarray(b_model, float)
        self._b_pos = np.asarray(sensor_points(config)[1], float)[None]
        self.y_eq = self._raw_measured(self.x_eq, np.zeros(len(m.input_names)))[0]
        self.linear = SaturatedLoop(self._linearization(), (self.ak, self.bk, self.ck, self.dk),
                                    self.limit)

    def pose(self, x) -> np.ndarray:
        """[y.rel_pos, y.rel_rot] at state x before the equilibrium is taken off: the position
        point's displacement and theta(q)."""
        return np.concatenate([point_displacements(x, self._b_pos)[0],
                               np.ravel(self.model.derivation.theta(x[:6]))])

    def _raw_measured(self, x, w, rates=None):
        """(y over MEASURED, (qdot, udot)) at state x, inputs w, the equilibrium not taken
        off."""
        qdot, udot = self.model.rates(0.0, x, w) if rates is None else rates
        return np.concatenate([self.pose(x), self.model.accel(x, w, udot)]), (qdot, udot)

    def _measured(self, x, w, rates=None):
        """(y over MEASURED about the equilibrium, (qdot, udot)) at state x, inputs w."""
        y, rates = self._raw_measured(x, w, rates)
        return y - self.y_eq, rates

    def _clip(self, u):
        return np.minimum(np.maximum(u, -self.limit), self.limit)

    def evaluate(self, t, z, r):
        """(z', currents) at time t, state z = [x, x_k] and input level r."""
        n = len(self.x_eq)
        x, xk, w = z[:n], z[n:], r * self.b
        u = self._clip(self.ck @ xk + self.dk @ self._measured_without_acc(x))
        for _ in range(50 if self.acc_fed else 1):
            w_u = w.copy()
            w_u[self.iu] = u
            rates = self.model.rates(t, x, w_u)
            y, _ = self._measured(x, w_u, rates)
            u_new = self._clip(self.ck @ xk + self.dk @ y[self.iy])
            if not self.acc_fed or (np.abs(u_new - u) <= 1e-15 + 1e-12 * np.abs(u)).all():
                break
            u = u_new
        dx = np.concatenate(rates)
        return np.concatenate([dx, self.ak @ xk + self.bk @ y[self.iy]]), u

    def currents(self, t, z, r):
        """sat(u) at time t, state z, input level r (without the rates when no current is
        fed back through y.acc)."""
        if self.acc_fed:
            return self.evaluate(t, z, r)[1]
        n = len(self.x_eq)
        return self._clip(self.ck @ z[n:] + self.dk @ self._measured_without_acc(z[:n]))

    def _measured_without_acc(self, x):
        """y over the controller's inputs with y.acc left at 0 (known before the currents)."""
        return np.r_[self.pose(x) - self.y_eq[:6], 0.0, 0.0, 0.0][self.iy]

    def _linearization(self, x=None, w=None, u=None, h_x: float = 1e-3, h_u: float = 1.0):
        """(F_x, F_u, 0, Y_x, Y_u, 0), the layout of :class:`SaturatedLoop`: forward
        differences of the rates f and measurements y at state x (default the equilibrium),
        inputs w and currents u, in the states (steps sqrt(eps) x max(|x|, h_x)) and the
        currents (sqrt(eps) x h_u A)."""
        n, nu = len(self.x_eq), len(self.iu)
        x = self.x_eq if x is None else x
        w = np.zeros(len(self.b)) if w is None else w
        u = np.zeros(nu) if u is None else u

        def g(dx, du):
            w_u = w.copy()
            w_u[self.iu] = u + du
            y, rates = self._measured(x + dx, w_u)
            return np.concatenate([*rates, y[self.iy]])

        eps = np.sqrt(np.finfo(float).eps)
        g0, cols = g(np.zeros(n), np.zeros(nu)), []
        for k in range(n + nu):
            h = eps * (max(abs(x[k]), h_x) if k < n else h_u)
            e = np.zeros(n + nu)
            e[k] = h
            cols.append((g(e[:n], e[n:]) - g0) / h)
        d = np.column_stack(cols)
        f_x, f_u, y_x, y_u = d[:n, :n], d[:n, n:], d[n:, :n], d[n:, n:]
        return f_x, f_u, np.zeros(n), y_x, y_u, np.zeros(len(self.iy))

    def jacobian(self, t, z, r):
        """The loop's Jacobian: the plant's linearization at the equilibrium with the coils
        at their limits at z cut out of the feedback (an approximation away from the
        equilibrium: it serves LSODA's Newton iterations, its error test sets the accuracy)."""
        n = len(self.x_eq)
        demand = self.ck @ z[n:] + self.dk @ self._measured_without_acc(z[:n])
        return self.linear.jacobian_with(np.abs(demand) < self.limit)

    def steady_start(self, mim2, coef, s) -> np.ndarray:
        """z at t = 0 for ``start: steady``: the linear loop's sinusoidal steady state on the
        mass-centre (``mim2``) model ``mim2`` (a StateSpace with the model's signals), its
        plant part mapped to the nonlinear state (:func:`~.start.state_from_linear`)."""
        from ..analysis.saturated import _loop_of

        bw = np.array([self.b[self.model.input_names.index(n)]
                       for n in from_ct_list(mim2.input_labels)])
        loop, _ = _loop_of(mim2, self.controller, bw, 1e300)
        z_lin = _linear_steady_state(loop, coef, s)
        names = list(from_ct_list(mim2.state_labels))
        part = [z_lin[[names.index(f"{g}.{a}") for a in AXES]]
                for g in ("x_a", "x_b", "x_d", "x_e")]
        return np.concatenate([state_from_linear(self.model, self.x_eq, *part),
                               z_lin[mim2.nstates:]])


def nonlinear_closed_run(config, model, controller, plant, scenario, limit=None):
    """The scenario with ``controller`` closed around the nonlinear model (currents clipped
    at ``limit`` when given): a :class:`~aris_ctl.analysis.timedomain.ClosedLoopRun` like the
    linear runs of ``simulate --controller``, from rest at the equilibrium or (``start:
    steady``) at the linear loop's steady state.

    Raises
    ------
    OutOfReach
        The flotor left the model's domain (its stops).
    ConfigError
        The controller reads a signal the nonlinear model does not measure.
    """
    from ..analysis.scenario_response import plant_for
    from ..analysis.systems import as_statespace
    from ..analysis.timedomain import _resolve, _result

    m, k = as_statespace(model, "model"), as_statespace(controller, "controller")
    scenario, bw, coef, s = _resolve(m, plant, scenario)
    names = from_ct_list(m.input_labels)
    b_model = [bw[names.index(n)] if n in names else 0.0
               for n in NonlinearModel.input_names_of(config)]
    loop = NonlinearLoop(config, k, b_model, limit)

    level = input_level(coef, s)
    t = scenario.time()
    atol = _tolerances(loop, m, k, bw, scenario, coef, s, limit)
    z0 = (loop.steady_start(plant_for(config).system, coef, s) if scenario.start == "steady"
          else np.concatenate([loop.x_eq, np.zeros(k.nstates)]))
    try:
        _, z, _ = integrate(lambda ti, z: loop.evaluate(ti, z, level(ti))[0], z0,
                            (t[0], t[-1]), t, METHOD, RTOL, atol,
                            jac=lambda ti, z: loop.jacobian(ti, z, level(ti)))
    except IntegrationError as exc:
        raise RuntimeError(f"the nonlinear closed loop could not be integrated: {exc}") from None
    u_t = np.array([loop.currents(ti, zi, level(ti)) for ti, zi in zip(t, z, strict=True)])
    y = np.array([loop.pose(zi) for zi in z]) - loop.y_eq[:6]
    at_limit = None if limit is None else limit_fraction(u_t, limit)
    return _result(scenario, t, MEASURED[:6], y, u_t, from_ct_list(k.output_labels), at_limit)


def _tolerances(loop, m, k, bw, scenario, coef, s, limit) -> np.ndarray:
    """Absolute tolerances of [x, x_k]: ATOL on the flotor's states (m, rad, m/s, rad/s)
    and on the controller's the norm-wise one of :func:`~aris_ctl.analysis.saturated.
    loop_atol`, scaled by the controller's states on the linear model's unsaturated loop (the
    same controller realization; why: the module docstring)."""
    from ..analysis.saturated import _loop_of, loop_atol, unsaturated_states

    lin, _ = _loop_of(m, k, bw, np.inf if limit is None else limit)
    tolerances = loop_atol(lin, unsaturated_states(lin, scenario, coef, s), RTOL, ATOL)
    return np.concatenate([np.full(len(loop.x_eq), ATOL), tolerances[lin.n:]])
