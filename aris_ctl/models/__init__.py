"""Linearized physical models: MIM / MIM-2 (MIM seed) and ARIS (ARIS seed).

``build_model(config, states=...)`` returns a python-control StateSpace whose signals follow
docs/conventions.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ConfigError
from .actuation import Actuation, actuation, moment_length, require_full_authority, wrench_matrix
from .rigid import SecondOrderModel
from .statespace import build_statespace, mim_to_mim2, transform_states

STATE_SETS = ("mim", "mim2")


@dataclass
class ModelInfo:
    """What a built model needs beside its matrices (written to the file's ``meta``)."""

    system: str
    states: str
    equilibrium: list[float]  # rho at the biased equilibrium (bias: shift), else zeros
    bias_mode: str
    filter_corner: float
    actuation: dict | None = None  # singular values, rank, condition (models.actuation)
    state_point_umbilical: str | None = None  # the umbilical whose F_u is x_a's point (mim)


def second_order(config) -> SecondOrderModel:
    """Eq. R1 of :mod:`aris_ctl.models.rigid` for a config of either system."""
    if config.system == "mim":
        from .mim import mim_second_order

        return mim_second_order(config)
    from .aris import aris_second_order

    return aris_second_order(config)


def _equilibrium(config, model: SecondOrderModel) -> np.ndarray:
    if config.model.bias == "input" or not np.any(model.bias):
        return np.zeros(6)
    try:
        # The biases are removed by shifting the reference to K rho_eq = f_bias.
        return np.linalg.solve(model.stiffness, model.bias)
    except np.linalg.LinAlgError:
        raise ConfigError("model.bias", "'shift' needs a nonsingular total stiffness; "
                          "use bias: input", "shift") from None


def sensor_points(config) -> tuple[np.ndarray, np.ndarray, dict]:
    """(E, the position point, {name: point} of ``sensors.points``) from the mass centre, m
    (a point left out is the mass centre)."""
    cm = np.asarray(config.flotor.mass_center)
    s = config.sensors
    accel = np.asarray(s.acceleration_point) - cm if s.acceleration_point else np.zeros(3)
    position = np.asarray(s.position_point) - cm if s.position_point else np.zeros(3)
    named = {k: np.asarray(v) - cm for k, v in s.points.items()}
    return accel, position, named


def point_offsets(config) -> dict[str, np.ndarray]:
    """Each named flotor point (``E``, ``cm``, ``sensors.points``: the model's ``a.<point>.*``)
    from the position point (``y.rel_pos``), in m; none for a config-like object without
    sensors (a test fixture)."""
    if getattr(config, "sensors", None) is None:
        return {}
    accel, position, named = sensor_points(config)
    return {name: np.asarray(r, float) - position
            for name, r in {"E": accel, "cm": np.zeros(3), **named}.items()}


def config_actuation(config, model: SecondOrderModel | None = None) -> Actuation:
    """The :class:`~.actuation.Actuation` of a config's coils about its mass centre."""
    model = model if model is not None else second_order(config)
    cm = np.asarray(config.flotor.mass_center)
    points = [np.asarray(getattr(a, "location", None) if config.system == "mim"
                         else a.cross_flexure.point) - cm for a in config.actuators]
    length = moment_length(np.array(points)) if points else 1.0
    return actuation(wrench_matrix(model, len(config.actuators)), length)


def default_states(config) -> str:
    return "mim" if config.system == "mim" else "mim2"


def build_model_with_info(config, states: str | None = None, matrices_only: bool = False):
    """Build the model and its :class:`ModelInfo`. See :func:`build_model`.

    ``matrices_only`` gives a :class:`~.statespace.NamedMatrices` (same matrices and names)
    instead of a python-control StateSpace: ``build-model`` then never imports python-control.
    """
    from ..config.loader import require_config

    require_config(config)
    states = states or default_states(config)
    if states not in STATE_SETS:
        raise ConfigError("states", f"expected one of {', '.join(STATE_SETS)}", states)
    model = second_order(config)
    if np.linalg.eigvalsh(0.5 * (model.mass + model.mass.T)).min() <= 0:
        raise ConfigError("flotor", "the generalized mass matrix is not positive definite")
    act = config_actuation(config, model)
    require_full_authority(act, bool(getattr(config, "actuators_underactuated", False)))
    equilibrium = _equilibrium(config, model)
    accel, position, named = sensor_points(config)
    if not config.umbilicals:
        umbilical_point = np.zeros(3)  # no F_u: both state sets refer to the mass center
    else:
        # The MIM seed has one umbilical and its x_a is the relative position of that
        # umbilical's flotor point F_u (eqs. 96-101); with several, F_u is umbilicals[0],
        # recorded in the model meta (state_point_umbilical) rather than chosen silently.
        umbilical_point = np.asarray(config.umbilicals[0].flotor_point) - np.asarray(
            config.flotor.mass_center)
    corner = config.sensors.filter_corner
    sys = build_statespace(model, accel, corner, umbilical_point, position, named, config.name)
    if states == "mim2":
        sys = transform_states(sys, mim_to_mim2(umbilical_point), config.name)
    info = ModelInfo(config.system, states, equilibrium.tolist(), config.model.bias, corner,
                     act.to_dict(), config.umbilicals[0].name
                     if states == "mim" and config.umbilicals else None)
    return (sys if matrices_only else sys.to_control()), info


def build_model(config, states: str | None = None):
    """Linearized state-space model of a MIM or ARIS config.

    Parameters
    ----------
    config : MimConfig or ArisConfig
        From :func:`aris_ctl.load_config`.
    states : {"mim", "mim2"}, optional
        State set: ``mim`` (x_a at the umbilical flotor point, MIM seed eqs. 96-101) or
        ``mim2`` (x_a at the mass center, eqs. 118-127). Default ``mim`` for MIM configs and
        ``mim2`` (mass-center states) for ARIS.

    Returns
    -------
    control.StateSpace
        15 states x_a..x_e, inputs u:/w:, outputs x:/a:/y:/f: (docs/conventions.md).

    Examples
    --------
    The ARIS seed's section-7 rack: its two natural frequencies, 0.4241 and 0.7346 rad/s (TM
    section 7), are poles of the model (the 628 rad/s ones are the 100 Hz acceleration filter):

    >>> from pathlib import Path
    >>> import control as ct
    >>> import numpy as np
    >>> import aris_ctl
    >>> configs = Path(aris_ctl.__file__).parents[1] / "configs"
    >>> model = build_model(aris_ctl.load_config(configs / "verify" / "7_1_impulse_force.yaml"))
    >>> model.nstates
    15
    >>> sorted({round(float(w), 4) for w in np.abs(ct.poles(model)) if w < 100})
    [0.4241, 0.7346]
    """
    return build_model_with_info(config, states)[0]
