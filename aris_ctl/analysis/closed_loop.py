"""Close the isolation loop by signal name (positive feedback u = K y).

The interconnection itself is the one LFT of the package,
:func:`aris_ctl.core.lti.connect_by_name` (on :func:`aris_ctl.core.lti.lower_lft`); this
module checks the names and chooses the loop's inputs and outputs.

References
----------
.. [1] docs/conventions.md: model inputs/outputs and the positive-feedback convention.
.. [2] Skogestad, Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley 2005,
   sec. 3.2 (loop transfer, sensitivity at the plant input).
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..core.errors import ConfigError
from ..core.lti import connect_by_name
from ..core.signals import from_ct_list
from .systems import add_angular_acceleration, as_statespace, labels_with


def _check_names(model: ct.StateSpace, controller: ct.StateSpace) -> None:
    """The controller reads sensor signals (``y:*`` outputs of the model) and drives
    actuators (``u:*`` inputs), each once: a state, the ideal acceleration ``a:E:*`` or an
    umbilical force is an output of the model but no sensor measures it, so a controller
    reading it could not be built."""
    for key, names in (("controller.input_names", controller.input_labels),
                       ("controller.output_names", controller.output_labels)):
        repeated = sorted({n for n in names if list(names).count(n) > 1})
        if repeated:
            raise ConfigError(key, "each signal may appear once; repeated",
                              from_ct_list(repeated))
    not_sensors = [n for n in controller.input_labels if not n.startswith("y:")]
    if not_sensors:
        raise ConfigError("controller.input_names", "a controller reads sensor signals y.* "
                          "only (states, a.*, f.* are not measured)", from_ct_list(not_sensors))
    not_actuators = [n for n in controller.output_labels if not n.startswith("u:")]
    if not_actuators:
        raise ConfigError("controller.output_names", "a controller drives actuator inputs u.* "
                          "only", from_ct_list(not_actuators))
    outs, ins = set(model.output_labels), set(model.input_labels)
    missing_y = [n for n in controller.input_labels if n not in outs]
    missing_u = [n for n in controller.output_labels if n not in ins]
    if missing_y:
        raise ConfigError("controller.input_names", "not outputs of the model",
                          from_ct_list(missing_y))
    if missing_u:
        raise ConfigError("controller.output_names", "not inputs of the model",
                          from_ct_list(missing_u))


def close_loop(model, controller) -> ct.StateSpace:
    """Closed loop of the model and the controller, connected by signal name.

    Parameters
    ----------
    model : control.StateSpace or dict
        Physical model (inputs ``u:*`` then ``w:*``; outputs per the conventions).
    controller : control.StateSpace or dict
        Inputs: measurement names ``y:*``; outputs: current names ``u:*``. Positive feedback:
        the plant input is u = K y. A controller feedthrough from ``y:acc`` (which itself has
        feedthrough from the currents) is handled exactly (no algebraic-loop error).

    Returns
    -------
    control.StateSpace
        States: model states then controller states. Inputs: every model ``w:*`` input.
        Outputs: every model output (plus ``a:alpha:*`` when it can be derived, see
        :func:`~aris_ctl.analysis.systems.add_angular_acceleration`) followed by the
        controller outputs ``u:*``.

    Raises
    ------
    ConfigError
        When a controller signal is not a model signal or the loop is ill-posed.
    """
    plant = add_angular_acceleration(as_statespace(model, "model"))
    k = as_statespace(controller, "controller")
    _check_names(plant, k)
    w = labels_with(plant.input_labels, "w")
    outs = list(plant.output_labels) + list(k.output_labels)
    return connect_by_name(plant, k, w, outs)


def open_loop(model) -> ct.StateSpace:
    """The model with ``a:alpha:*`` outputs added and only its ``w:*`` inputs (K = 0)."""
    plant = add_angular_acceleration(as_statespace(model, "model"))
    w = labels_with(plant.input_labels, "w")
    return plant[list(plant.output_labels), w]


def input_loop(model, controller) -> ct.StateSpace:
    """The loop broken at the plant input: u (plant) -> K P u (controller output), all open.

    Inputs: the controller output labels (as plant inputs); outputs ``k:<u>``. With the
    positive-feedback convention the negative-feedback return ratio is L = -K P and the
    sensitivity at the plant input is S = (I - K P)^-1 = (I + L)^-1.
    """
    plant = as_statespace(model, "model")
    k = as_statespace(controller, "controller")
    _check_names(plant, k)
    u = list(k.output_labels)
    return connect_by_name(plant, k, u, ["k:" + n for n in u], broken=tuple(u))


def loop_at_a_time(model, controller, channel: str) -> ct.StateSpace:
    """Scalar return ratio L_i = -(K P)_ii with every other loop closed (negative-feedback sense).

    Parameters
    ----------
    channel : str
        A controller output (plant input) label, e.g. ``u:coil3``.
    """
    plant = as_statespace(model, "model")
    k = as_statespace(controller, "controller")
    _check_names(plant, k)
    return -connect_by_name(plant, k, [channel], ["k:" + channel], broken=(channel,))


def equivalent_poles(z, dt: float) -> np.ndarray:
    """s = ln(z) / T of discrete poles z (z = 0 becomes -1/T x 745, the log of the tiniest
    double)."""
    z = np.asarray(z, complex)
    return np.log(np.where(np.abs(z) > 1e-300, z, 1e-300)) / dt


def closed_loop_poles(sys: ct.StateSpace) -> np.ndarray:
    """Eigenvalues of the closed-loop A matrix, sorted by real part (largest first).

    A discrete system (or a sampled-data loop) gives its poles z as the equivalent continuous
    poles s = ln(z) / T, so Re s < 0 iff |z| < 1 (a pole at z = 0, a pure delay, is given a
    large negative real part).
    """
    if hasattr(sys, "equivalent_poles"):
        poles = sys.equivalent_poles()
        return poles[np.argsort(-poles.real)]
    a = np.asarray(sys.A, dtype=float)
    if a.size == 0:
        return np.zeros(0, dtype=complex)
    poles = np.linalg.eigvals(a)
    if sys.isdtime(strict=True):
        poles = equivalent_poles(poles, sys.dt)
    return poles[np.argsort(-poles.real)]
