"""The nonlinear flotor model of :mod:`aris_ctl.models.symbolic` with a config's numbers, and
its simulation (LSODA, :func:`integrate`), beside the linear model on the same inputs.

The derivation (Kane's method, sympy) stays in the models layer; what integrates it in time
lives here, so a scenario run (the seed's section 7 cases, ``aris-ctl simulate
--nonlinear``) can use the analysis layer's scenario inputs and :class:`TimeResponse`.

References
----------
.. [1] Kane & Levinson (1985), chapter 6; ARIS seed eqs. 4-21, 30-36; MIM seed eqs. 128-204.
"""

from __future__ import annotations

import time
import types
from dataclasses import dataclass

import numpy as np

from ..core.constants import AXES
from ..core.errors import OutOfReach
from ..core.ode import IMPLICIT_METHODS, IntegrationError, integrate
from ..models.kinematics import matvec
from ..models.rigid import BASE_INPUTS, DIRECT_INPUTS
from ..models.symbolic_model import (
    config_data,
    derivation_of,
    symbolic_second_order,
)
from .start import steady_start
from .stops import check_stops, stop_points


@dataclass
class Trajectory:
    """The raw state trajectories of one integration (:func:`simulate_nonlinear`,
    :func:`simulate_linear`): time histories (rows: samples), S components, absolute (not about
    the equilibrium). Not a scenario's result: :func:`run_nonlinear_scenario` turns one into
    the :class:`~aris_ctl.analysis.scenario_response.TimeResponse` the linear runs give.

    ``dp``: displacement of F* from F*_h; ``theta``: rotation vector (eq. 51, = 2 beta);
    ``angles``: body-123 angles (nonlinear) or theta (linear); ``velocity``: ^S v^{F*};
    ``omega``: ^S omega^F; ``accel``: inertial acceleration of the sensor point E
    (``sensors.acceleration_point``, F* if absent), ``accel_cm``: of F*.
    """

    t: np.ndarray
    dp: np.ndarray
    theta: np.ndarray
    angles: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    accel: np.ndarray
    accel_cm: np.ndarray  # inertial acceleration of F*
    model: str
    seconds: float
    message: str = ""

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns (``dp.x`` ... ``a.E.z``), e.g. for a CSV file."""
        out = {"t": self.t}
        for key, arr in (("dp", self.dp), ("theta", self.theta), ("v", self.velocity),
                         ("omega", self.omega), ("a.E", self.accel)):
            out.update({f"{key}.{a}": arr[:, k] for k, a in enumerate(AXES)})
        return out


def _chains(assemblies):
    """The ARIS assemblies' ChainBatch, None without assemblies (MIM: numba not imported)."""
    if not assemblies:
        return None
    from ..models.assembly_batch import ChainBatch

    return ChainBatch([n for _, n in assemblies])


def _input_vector(names: list[str], value) -> np.ndarray:
    """An input sample as a vector in ``names`` order; a dict may give any subset by name."""
    if isinstance(value, dict):
        unknown = set(value) - set(names)
        if unknown:
            raise KeyError(f"unknown inputs {sorted(unknown)}; expected names from {names}")
        return np.array([float(value.get(n, 0.0)) for n in names])
    vec = np.asarray(value, float).ravel()
    if vec.shape != (len(names),):
        raise ValueError(f"expected {len(names)} inputs ({names}), got {vec.shape}")
    return vec


def _stacked_array(rows):
    """``array`` for lambdify's generated code whose entries are arrays of one batch shape or
    scalars (constants): (rows, cols, *batch)."""
    try:
        return np.array(rows)  # all scalars, or all arrays of the batch shape
    except ValueError:
        flat = [e for row in rows for e in row]
        out = np.empty((len(flat), *np.broadcast_shapes(*map(np.shape, flat))))
        for k, entry in enumerate(flat):
            out[k] = entry
        return out.reshape(len(rows), len(rows[0]), *out.shape[1:])


def _batched(function):
    """A lambdified function of :mod:`aris_ctl.models.symbolic` that broadcasts: a symbol's
    entry may be an array (the batch), its matrices come out as (*batch, rows, cols).

    The generated code is elementwise numpy except for the final ``array([[...]])``, which
    rejects constant entries beside batched ones; the same code object runs here with a
    broadcasting ``array`` in its globals.
    """
    code = types.FunctionType(function.__code__, {**function.__globals__,
                                                  "array": _stacked_array})

    def call(*args):
        out = np.asarray(code(*args))
        # (rows, cols, *batch) -> (*batch, rows, cols); a transpose (np.moveaxis normalizes
        # its axes in Python: ~5 us, a tenth of a small call)
        return out.transpose(*range(2, out.ndim), 0, 1) if out.ndim > 2 else out

    return call


def _arguments(x):
    """A state's entries as a lambdified function takes them: Python floats for one state
    (the generated scalar code then runs on floats, ~2x faster than on numpy scalars: a
    right-hand side of the integrator is one state), :func:`_columns` for a batch."""
    x = np.asarray(x)
    return x.tolist() if x.ndim == 1 else _columns(x)


def _one_state(model: NonlinearModel):
    """:func:`.compiled.one_state` of ``model``: its one-state derivatives, or None."""
    from .compiled import one_state

    return one_state(model.derivation, model._points, model.twist_wrenches, model.data.params,
                     lambda w: model.data.flotor_inputs(w + model._bias_w),
                     model.chain_terms if model.chains is not None else None, model.n_inputs)


def _columns(x) -> np.ndarray:
    """(..., k) -> (k, ...): the argument layout of a lambdified function for a batch."""
    x = np.asarray(x)
    return x if x.ndim < 2 else x.transpose(x.ndim - 1, *range(x.ndim - 1))


# samples per batched evaluation of the outputs: the ARIS chains' work arrays of 256 samples
# (a few MB) stay in cache; the 4001 samples of crew_pushoff at once took 1.03 s on the first
# call (fresh pages) and 0.46 s after, in batches of 256 0.35 s
OUTPUT_CHUNK = 256


class NonlinearModel:
    """The nonlinear equations of :func:`derive` with the numbers of one config.

    State x = [q (F* position in S, body-123 angles), u (^S v^{F*} in S, ^S omega^F in F)].
    Inputs in ``input_names`` order (as the linear model, without ``w.bias``: the umbilical
    biases are always applied, being physical loads). ARIS assemblies with the coil reaction on
    the arm add their terms of eq. C1 of :mod:`aris_ctl.models.assembly_chain` (arms,
    pushrods, flexure and stinger springs, coil currents) to the flotor's mass matrix and
    forcing.

    References
    ----------
    .. [1] Kane & Levinson (1985), chapter 6; ARIS seed eqs. 4-21, 30-36; MIM seed eqs.
       128-204.
    """

    def __init__(self, config):
        self.config = config
        self.derivation = derivation_of(config)
        self.data = d = config_data(config)
        self.input_names = list(d.input_names)
        self.n_inputs = len(self.input_names)
        # every assembly by the compiled kernels of ChainBatch (the per-assembly sympy
        # functions of ChainAssembly cost ~1 ms each per call; the results agree to roundoff)
        self.chains = _chains(d.assemblies)
        self._currents = [k for k, _ in d.assemblies]
        self._base = [self.input_names.index(n) for n in BASE_INPUTS]
        self._f = {name: _batched(getattr(self.derivation, name))
                   for name in ("mass", "forcing", "qdot", "twist", "accel", "theta", "omega")}
        n_u = len(d.umbilical_points)
        self._points = np.reshape(d.umbilical_points, (n_u, 3))
        self._umbilical = (np.reshape(d.stiffness, (n_u, 6, 6)), np.reshape(d.damping, (n_u, 6, 6)),
                           np.zeros((n_u, 6)) if d.bias_at_mass_center
                           else np.reshape(d.bias, (n_u, 6)))
        self._bias_w = self.bias_inputs()   # constant: once, not in every right-hand side
        self._param_floats = np.asarray(d.params, float).tolist()   # (see _arguments)
        self._stops = stop_points(config)
        self._one = _one_state(self)

    @staticmethod
    def input_names_of(config) -> list[str]:
        """Input names of the nonlinear model of ``config`` (no derivation needed)."""
        names = [f"u.{a.name}" for a in config.actuators]
        return names + BASE_INPUTS + DIRECT_INPUTS

    def wrenches(self, q, u) -> np.ndarray:
        """Umbilical wrenches -(Ks s + Cs s_dot) + b_S (S components), stacked (eq. 36); q, u
        (..., 6), all umbilicals in one call of the (broadcasting) twist function."""
        q, u = np.asarray(q, float), np.asarray(u, float)
        n_u = len(self._points)
        if not n_u:
            return np.zeros(q.shape[:-1] + (0,))
        q_args, u_args = _arguments(q), _arguments(u)
        if q.ndim > 1:   # a batch's columns broadcast against the points (floats do anyway)
            q_args, u_args = q_args[..., None], u_args[..., None]
        return self.twist_wrenches(self._f["twist"](q_args, u_args, self._points.T)[..., 0])

    def twist_wrenches(self, s) -> np.ndarray:
        """The wrenches of :meth:`wrenches` from the umbilicals' twists s (..., n_u, 12)."""
        stiffness, damping, bias = self._umbilical
        out = -matvec(stiffness, s[..., :6]) - matvec(damping, s[..., 6:]) + bias
        return out.reshape(s.shape[:-2] + (6 * len(self._points),))

    def bias_inputs(self) -> np.ndarray:
        """MIM convention: the biases as direct-disturbance inputs at F* (a_d = F/m,
        alpha_d = J^-1 M, stator components); zeros for ARIS (they act at F_U, in wrenches)."""
        d, w = self.data, np.zeros(self.n_inputs)
        if not d.bias_at_mass_center or not d.bias:
            return w
        total = sum(d.bias, np.zeros(6))
        w[[self.input_names.index(f"w.a_d.{a}") for a in "xyz"]] = total[:3] / d.params[0]
        w[[self.input_names.index(f"w.alpha_d.{a}") for a in "xyz"]] = np.linalg.solve(
            self.config.flotor.inertia_matrix(), total[3:])
        return w

    def chain_terms(self, q, u, w) -> tuple[np.ndarray, np.ndarray]:
        """(M_a, f_a) of the assembly chains (eq. C1) at q, u (..., 6) and inputs w."""
        shape = w.shape[:-1] + (len(self._currents), len(self._base))
        inputs = np.concatenate([w[..., self._currents, None],
                                 np.broadcast_to(w[..., None, self._base], shape)], -1)
        return self.chains.terms(q, u, inputs)[:2]

    def derivatives(self, x, w) -> tuple[np.ndarray, np.ndarray]:
        """(qdot, udot) at state x (..., 12) and input vector w (..., n_inputs); one state
        by the compiled functions where there are (:mod:`.compiled`)."""
        x, w = np.asarray(x, float), np.asarray(w, float)
        if self._one is not None and x.ndim == 1 and w.ndim == 1:
            return self._one(x, w)
        q, u, p = x[..., :6], x[..., 6:], self.data.params
        r = np.concatenate([self.data.flotor_inputs(w + self._bias_w),
                            self.wrenches(q, u)], -1)
        q_args, u_args = _arguments(q), _arguments(u)
        p = self._param_floats if x.ndim == 1 else p
        mass = self._f["mass"](q_args, u_args, p)
        forcing = self._f["forcing"](q_args, u_args, _arguments(r), p)[..., 0]
        if self.chains is not None:
            m_a, f_a = self.chain_terms(q, u, w)
            mass, forcing = mass + m_a, forcing + f_a
        qdot = self._f["qdot"](q_args, u_args)[..., 0]
        return qdot, np.linalg.solve(mass, forcing[..., None])[..., 0]

    def rhs(self, t, x, inputs_fn, stops: bool = True) -> np.ndarray:
        """d[q, u]/dt at time t; OutOfReach where the flotor leaves the model's domain: the
        ARIS assembly chains' reach, or (``stops``) a MIM point beyond ``stops.gap``."""
        return np.concatenate(self.rates(t, x, _input_vector(self.input_names, inputs_fn(t)),
                                         stops), -1)

    def rates(self, t, x, w, stops: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """(qdot, udot) of :meth:`derivatives` at time t (for the message) with the domain
        checks of :meth:`rhs`."""
        try:
            if stops and self._stops is not None:
                check_stops(x, *self._stops)
            return self.derivatives(x, w)
        except OutOfReach as exc:
            raise OutOfReach(f"nonlinear simulation stopped at t = {t:.4g} s: {exc}; the flotor "
                             "would be on its stops (--no-nonlinear gives the linear response "
                             "alone)") from None

    def jacobian(self, t, x, inputs_fn) -> np.ndarray:
        """d rhs / dx (12 x 12) at (t, x) by forward differences: steps of sqrt(eps) relative
        to each state, at least sqrt(eps) x 1e-3 (mm, mrad, mm/s: the scale of the flotor's
        motions)."""
        x = np.asarray(x, float)
        f0 = self.rhs(t, x, inputs_fn, stops=False)   # the model's, wherever the stops are
        steps = np.sqrt(np.finfo(float).eps) * np.maximum(np.abs(x), 1e-3)
        columns = [(self.rhs(t, x + h * e, inputs_fn, stops=False) - f0) / h
                   for h, e in zip(steps, np.eye(len(x)), strict=True)]
        return np.stack(columns, -1)

    def equilibrium(self, w=None) -> np.ndarray:
        """Static equilibrium state under the biases (and constant inputs ``w``)."""
        from scipy.optimize import fsolve

        w = np.zeros(self.n_inputs) if w is None else _input_vector(self.input_names, w)
        zero = np.zeros(6)

        def residual(q):
            return self.derivatives(np.concatenate([q, zero]), w)[1]

        lin = symbolic_second_order(self.config)
        guess = np.linalg.lstsq(lin.stiffness, lin.bias + lin.forcing[:, :self.n_inputs] @ w,
                                rcond=None)[0]
        q, info, ok, msg = fsolve(residual, guess, xtol=1e-12, full_output=True)
        scale = max(np.abs(residual(np.zeros(6))).max(), 1e-300)
        if np.abs(info["fvec"]).max() > 1e-8 * scale:
            raise RuntimeError(f"no static equilibrium found under the biases: {msg}")
        return np.concatenate([q, zero])

    def outputs(self, x, w) -> dict[str, np.ndarray]:
        """Physical outputs (S components) at states x (..., 12) and inputs w (..., n_inputs):
        the samples of a run (n, 12) in batches of OUTPUT_CHUNK."""
        x, w = np.asarray(x, float), np.asarray(w, float)
        if x.ndim != 2 or len(x) <= OUTPUT_CHUNK:
            return self._outputs(x, w)
        parts = [self._outputs(x[i:i + OUTPUT_CHUNK], w[i:i + OUTPUT_CHUNK])
                 for i in range(0, len(x), OUTPUT_CHUNK)]
        return {key: np.concatenate([part[key] for part in parts]) for key in parts[0]}

    def accel(self, x, w, ud, point=None) -> np.ndarray:
        """Inertial acceleration (..., 3), S components, of the flotor point at body vector
        ``point`` (default E) at states x, inputs w and accelerations ud (:meth:`derivatives`)."""
        q, u = x[..., :6], x[..., 6:]
        r = np.concatenate([self.data.flotor_inputs(w), self.wrenches(q, u)], -1)
        args = (_columns(q), _columns(u), _columns(ud), _columns(r), self.data.params)
        return self._f["accel"](*args, self.data.accel_point if point is None
                                else point)[..., 0]

    def _outputs(self, x, w) -> dict[str, np.ndarray]:
        q, u = x[..., :6], x[..., 6:]
        _, ud = self.derivatives(x, w)
        accel = self.accel(x, w, ud)
        accel_cm = self.accel(x, w, ud, np.zeros(3))
        return {"accel_cm": accel_cm, "dp": q[..., :3], "angles": q[..., 3:],
                "theta": self._f["theta"](_columns(q))[..., 0], "velocity": u[..., :3],
                "omega": self._f["omega"](_columns(q), _columns(u))[..., 0], "accel": accel}


def simulate_nonlinear(config, inputs_fn, t_span, t_eval, x0=None, method: str = "LSODA",
                       rtol: float = 1e-10, atol: float = 1e-13) -> Trajectory:
    """Integrate the nonlinear Kane model of ``config`` (LSODA by :func:`integrate`).

    Parameters
    ----------
    config : MimConfig or ArisConfig
    inputs_fn : callable
        ``inputs_fn(t)`` -> vector in ``NonlinearModel(config).input_names`` order
        (``u.<coil>`` [A], ``w.a_in.*`` [m/s^2], ``w.alpha_in.*``, ``w.a_d.*``, ``w.alpha_d.*``)
        or a dict giving any of them by name (others zero).
    t_span : (float, float)
    t_eval : array_like
    x0 : array_like, optional
        Initial state [q, u] (12). Default: the static equilibrium under the umbilical biases.
    method, rtol, atol
        Passed to :func:`integrate` (LSODA switches to a stiff method when needed). The implicit
        methods get the model's Jacobian at the start (:meth:`NonlinearModel.jacobian`) for
        the whole run: their Newton iterations need only an approximation of it (the error
        test sets the accuracy), and the flotor moves little about where it starts. LSODA's
        own finite-difference Jacobians cost 12 right-hand sides each -- a third of
        quasi_steady's 16 000 -- and give the same trajectories to the integrator's
        tolerance (quasi_steady against rtol 1e-12: the same largest error, 7.1e-11 m, either
        way; crew_pushoff's two runs differ by 1.6e-14 m).

    Returns
    -------
    Trajectory

    References
    ----------
    .. [1] SciPy docs, ``scipy.integrate.odeint`` and ``solve_ivp``.
    """
    start = time.perf_counter()
    model = NonlinearModel(config)
    x0 = model.equilibrium() if x0 is None else np.asarray(x0, float)
    jac = None
    if method in IMPLICIT_METHODS:
        jacobian = model.jacobian(t_span[0], x0, inputs_fn)

        def jac(t, x):   # one Jacobian for the run (see above)
            return jacobian
    try:
        t, x, message = integrate(lambda t, x: model.rhs(t, x, inputs_fn), x0, t_span,
                                  t_eval, method, rtol, atol, jac)
    except IntegrationError as exc:
        raise RuntimeError(f"nonlinear simulation failed: {exc}") from None
    stacked = model.outputs(x, [_input_vector(model.input_names, inputs_fn(ti)) for ti in t])
    return Trajectory(t, stacked["dp"], stacked["theta"], stacked["angles"],
                            stacked["velocity"], stacked["omega"], stacked["accel"],
                            stacked["accel_cm"], "nonlinear", time.perf_counter() - start,
                            message)


def _linear_rows(sys, names: list[str]) -> np.ndarray:
    from ..core.signals import to_ct

    labels = list(sys.output_labels)
    return np.array([labels.index(to_ct(n)) for n in names])


def simulate_linear(config, inputs_fn, t_span, t_eval, method: str = "LSODA",
                    rtol: float = 1e-10, atol: float = 1e-13) -> Trajectory:
    """Integrate the linear model of :func:`aris_ctl.models.build_model` with the same inputs.

    The ``mim2`` (mass-center) state set is used; with ``model.bias: shift`` the equilibrium
    is added back, with ``input`` the ``w.bias`` input is 1 and the run starts at the biased
    steady state, so the result is comparable with :func:`simulate_nonlinear` (x0=None).
    ``angles`` is theta. Same parameters as :func:`simulate_nonlinear`. Both models include
    the ARIS actuator assemblies (the nonlinear one through :mod:`aris_ctl.models.assembly_chain`).

    References
    ----------
    .. [1] MIM seed eqs. 96-127 (state sets); SciPy docs, ``odeint`` and ``solve_ivp``.
    """
    from ..core.signals import from_ct
    from ..models import build_model_with_info

    start = time.perf_counter()
    sys, info = build_model_with_info(config, "mim2")
    a, b, c, d = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    names = NonlinearModel.input_names_of(config)
    labels = [from_ct(x) for x in sys.input_labels]
    select = np.zeros((len(labels), len(names)))
    for k, n in enumerate(names):
        select[labels.index(n), k] = 1.0
    const = np.array([1.0 if n == "w.bias" else 0.0 for n in labels])
    x0 = -np.linalg.solve(a, b @ const) if const.any() else np.zeros(a.shape[0])

    def input_of(t):
        return select @ _input_vector(names, inputs_fn(t)) + const

    try:
        t, x, message = integrate(lambda t, x: a @ x + b @ input_of(t), x0, t_span, t_eval,
                                  method, rtol, atol, jac=lambda t, x: a)
    except IntegrationError as exc:
        raise RuntimeError(f"linear simulation failed: {exc}") from None
    uu = np.array([input_of(ti) for ti in t])
    y = x @ c.T + uu @ d.T
    eq = np.asarray(info.equilibrium) if info.bias_mode == "shift" else np.zeros(6)

    def group(prefix, scale=1.0):
        rows = _linear_rows(sys, [f"{prefix}.{ax}" for ax in AXES])
        return scale * y[:, rows]

    dp, theta = group("x.x_a") + eq[:3], group("x.x_d", 2.0) + eq[3:]
    return Trajectory(t, dp, theta, theta, group("x.x_b"), group("x.x_e", 2.0),
                            group("a.E"), group("a.cm"), "linear", time.perf_counter() - start,
                            message)


def run_nonlinear_scenario(config, scenario, natural_frequency: float | None = None):
    """A simulation scenario (:mod:`aris_ctl.config.sections.scenarios`) on the nonlinear model.

    The counterpart of :func:`~aris_ctl.analysis.scenario_response.run_linear_scenario`: the
    same input u(t) = Re(c e^{s t}) b over the same inputs and time grid, the same
    :class:`~aris_ctl.analysis.scenario_response.TimeResponse` fields. The run starts at rest
    at the static equilibrium under the umbilical biases (``start: steady``: there plus the
    linear steady state at t = 0, :func:`~.start.steady_start`), and displacement and rotation are
    reported relative to it (the linear model's states with ``model.bias: shift``);
    ``acceleration`` is the inertial acceleration of F*.

    Parameters
    ----------
    config : MimConfig or ArisConfig
    scenario : Scenario
        From :func:`aris_ctl.config.sections.scenarios.scenario_of`.
    natural_frequency : float, optional
        w_n for ``frequency_ratio`` [rad/s]; default that of the linear model of the same
        physics, ``build_model(config)``
        (:func:`~aris_ctl.analysis.scenario_response.axis_natural_frequency`).

    Returns
    -------
    TimeResponse

    References
    ----------
    .. [1] ARIS seed section 7, eqs. 60-61 (the scenarios).
    """
    from ..analysis import scenario_response as sc

    plant = sc.plant_for(config)
    if natural_frequency is None:
        natural_frequency = sc.axis_natural_frequency(plant.mass, plant.stiffness,
                                                      scenario.axis, scenario.is_rotational,
                                                      scenario.mode)
    scenario = scenario.absolute(natural_frequency)
    bvec, names = sc.input_vector(plant, scenario)
    coef, s = scenario.exponent()
    model_names = NonlinearModel.input_names_of(config)
    b_model = np.array([bvec[names.index(n)] for n in model_names])

    def inputs(t):
        return np.real(coef * np.exp(s * t)) * b_model

    t = scenario.time()
    model = NonlinearModel(config)
    x_eq = model.equilibrium()
    x0 = x_eq if scenario.start == "rest" else steady_start(model, x_eq, plant, bvec, coef, s)
    res = simulate_nonlinear(config, inputs, (t[0], t[-1]), t, x0=x0)
    theta_eq = np.ravel(model.derivation.theta(x_eq[:6]))
    disp, rot = res.dp - x_eq[:3], res.theta - theta_eq
    axis = np.asarray(scenario.axis)
    return sc.TimeResponse(scenario, t, names, np.outer(np.real(coef * np.exp(s * t)), bvec),
                           scenario.waveform(t), disp, rot, res.accel_cm,
                           (rot if scenario.is_rotational else disp) @ axis,
                           natural_frequency=natural_frequency)


