"""The sympy derivation of :mod:`.symbolic` with the numbers of one config: the linearized
second-order model in rho = [dp, theta] that the tests compare with the numeric build.

References
----------
.. [1] ARIS seed eqs. 30-36, 43, 47, 51, 56-57, 62-64 (umbilicals), 13-21 (assemblies).
.. [2] MIM seed eqs. 96-127.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..config.schema import frame_matrix
from .rigid import BASE_INPUTS, DIRECT_INPUTS, SecondOrderModel
from .symbolic import Derivation, derive

# --------------------------------------------------------------------------------------------
# Numbers of a config
# --------------------------------------------------------------------------------------------


@dataclass
class ConfigData:
    """The numbers of one config, in the order of a :class:`Derivation`'s symbols."""

    params: np.ndarray  # m, inertia (6), actuators (point, force/A), umbilicals (point[, K, C])
    stiffness: list  # Ks_j = B^T K_j B, stator components (6x6 each)
    damping: list  # Cs_j
    bias: list  # b_S,j = B^T [F_b; M_b] (6 each)
    umbilical_points: list  # F_Uj relative to F*_h
    input_names: list  # u.<coil>..., w.a_in.*, w.alpha_in.*, w.a_d.*, w.alpha_d.*
    accel_point: np.ndarray  # E relative to F*_h
    bias_mode: str
    # MIM seed (eqs. 172, 174, 185-186): the biases act at the mass centre, not at F_U
    bias_at_mass_center: bool = False
    # positions in input_names of the point-force currents (the derivation's current inputs)
    point_currents: list = field(default_factory=list)
    # ARIS assemblies with coil_reaction: arm: (position of the current, ChainNumbers)
    assemblies: list = field(default_factory=list)

    def flotor_inputs(self, w) -> np.ndarray:
        """The derivation's inputs (point currents, base, direct) from a vector (..., n) in
        ``input_names`` order."""
        n_cur, w = len(self.point_currents) + len(self.assemblies), np.asarray(w)
        return np.concatenate([w[..., self.point_currents], w[..., n_cur:]], -1)


def is_point_actuator(config, actuator) -> bool:
    """MIM coils and ARIS coils with ``coil_reaction: none`` are point forces on the flotor;
    ARIS assemblies with the reaction on the arm are chains (:mod:`.assembly_chain`)."""
    return config.system == "mim" or actuator.coil_reaction == "none"


def actuator_points(config) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, point from F*_h, force on the flotor per ampere, fixed in F) of each point actuator.

    MIM: the Lorentz force -L l x B at B_i (MIM seed eq. 14). ARIS with ``coil_reaction: none``
    (massless, stiffness-free assemblies only): the coil force alone, -F^C a1^i at
    A3^i = F_i + (l1 + l4) f2^i with a1^i = f1^i at the reference (ARIS seed eqs. 13-15).
    ARIS assemblies with ``coil_reaction: arm`` are not point actuators (see
    :func:`assembly_numbers`).

    References
    ----------
    .. [1] MIM seed eq. 14; ARIS seed eqs. 13-15.
    """
    cm = np.asarray(config.flotor.mass_center, float)
    out = []
    for a in config.actuators:
        if not is_point_actuator(config, a):
            continue
        if config.system == "mim":
            out.append((a.name, np.asarray(a.location) - cm, a.force_per_amp()))
        else:
            f = frame_matrix(a.cross_flexure.frame)
            point = np.asarray(a.cross_flexure.point) + (a.l1 + a.l4) * f[1]
            out.append((a.name, point - cm, -a.force_constant * f[0]))
    return out


def config_data(config, full: bool = False) -> ConfigData:
    """Numeric parameter vector and umbilical data of ``config`` (SI, from the schema)."""
    cm = np.asarray(config.flotor.mass_center, float)
    j = config.flotor.inertia_matrix()
    params = [config.flotor.mass, j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[1, 2], j[2, 0]]
    actuators = actuator_points(config)
    for _, r, f in actuators:
        params += list(r) + list(f)
    ks, cs, bs, points = [], [], [], []
    for u in config.umbilicals:
        b = np.kron(np.eye(2), frame_matrix(u.frame))  # blockdiag(R_j, R_j)
        ks.append(b.T @ np.asarray(u.stiffness, float) @ b)
        cs.append(b.T @ np.asarray(u.damping, float) @ b)
        bs.append(b.T @ np.concatenate([u.bias_force, u.bias_moment]))
        points.append(np.asarray(u.flotor_point, float) - cm)
        params += list(points[-1])
        if full:
            params += list(ks[-1].ravel()) + list(cs[-1].ravel())
    names = [f"u.{a.name}" for a in config.actuators] + BASE_INPUTS + DIRECT_INPUTS
    acc = config.sensors.acceleration_point
    accel = np.asarray(acc, float) - cm if acc is not None else np.zeros(3)
    point = [k for k, a in enumerate(config.actuators) if is_point_actuator(config, a)]
    return ConfigData(np.asarray(params, float), ks, cs, bs, points, names, accel,
                      config.model.bias, config.system == "mim", point,
                      assembly_numbers(config))


def assembly_numbers(config) -> list:
    """(position of its current, :class:`~.assembly_chain.ChainNumbers`) of every ARIS
    assembly with ``coil_reaction: arm`` (arms, pushrods, cross-flexure and stinger springs,
    coil pair on the arm: ARIS seed eqs. 4-21)."""
    from .assembly_chain import chain_params

    if config.system != "aris":
        return []
    scale = config.model.actuator_stiffness_scale
    return [(k, chain_params(a, config.flotor.mass_center, scale))
            for k, a in enumerate(config.actuators) if not is_point_actuator(config, a)]


def derivation_of(config, full: bool = False) -> Derivation:
    """The (cached) derivation for the shape of ``config`` (its point actuators)."""
    n_point = sum(is_point_actuator(config, a) for a in config.actuators)
    return derive(len(config.umbilicals), n_point, full)


# --------------------------------------------------------------------------------------------
# Linearized model in rho = [dp, theta]
# --------------------------------------------------------------------------------------------


def _qu_form(deriv: Derivation, data: ConfigData):
    """Linearized Kane equations M ud + D u + K q = G r + bias in the (q, u) basis, and P."""
    m_lin, a_lin, b_lin = (np.asarray(x, float) for x in deriv.linear(data.params))
    b_lin = b_lin[:, deriv.lin_order]
    # Kane's equations read Fr + Fr* = 0: the Linearizer's dynamic rows carry -M; flip them
    # so that the mass matrix is positive definite (the sign of a whole row is arbitrary).
    sign = np.sign(np.trace(m_lin[6:, 6:]))
    m_lin[6:], a_lin[6:], b_lin[6:] = sign * m_lin[6:], sign * a_lin[6:], sign * b_lin[6:]
    kin_rows = np.linalg.solve(m_lin[:6, :6], np.hstack([a_lin[:6], b_lin[:6]]))
    if np.abs(kin_rows[:, :6]).max() > 1e-12 or np.abs(kin_rows[:, 12:]).max() > 1e-12:
        raise RuntimeError("unexpected kinematic coupling at the reference")
    p_map = kin_rows[:, 6:12]  # qdot = P u
    mass = m_lin[6:, 6:].copy()
    stiff, damp = -a_lin[6:, :6], -a_lin[6:, 6:]
    n_in = len(data.input_names)
    n_flotor = n_in - len(data.assemblies)  # the derivation's own inputs
    forcing, bias = np.zeros((6, n_in)), np.zeros(6)
    forcing[:, data.point_currents] = b_lin[6:, :len(data.point_currents)]
    forcing[:, n_in - 12:] = b_lin[6:, n_flotor - 12:n_flotor]
    mass, stiff, damp = _add_assemblies(data, mass, stiff, damp, forcing)
    n_in = n_flotor
    for j in range(deriv.n_umbilicals):
        b_w = b_lin[6:, n_in + 6 * j:n_in + 6 * j + 6]
        if deriv.full:  # b_w is the map of the bias inputs b_S
            bias += b_w @ data.bias[j]
            continue
        s_q, sd_q, sd_u = (np.asarray(x, float)
                           for x in deriv.twist_jacobians(data.umbilical_points[j]))
        stiff += b_w @ (data.stiffness[j] @ s_q + data.damping[j] @ sd_q)
        damp += b_w @ data.damping[j] @ sd_u
        bias += b_w @ data.bias[j]
    if data.bias_at_mass_center:
        bias = _bias_at_mass_center(data, forcing)
    return mass, damp, stiff, forcing, bias, p_map


def _add_assemblies(data: ConfigData, mass, stiff, damp, forcing):
    """The assemblies' linear terms (:func:`.assembly_chain.linearize_assembly`), in place for
    the forcing columns of their currents and of the base motion."""
    from .assembly_chain import ChainAssembly, linearize_assembly

    base = slice(len(data.input_names) - 12, len(data.input_names) - 6)
    for k, numbers in data.assemblies:
        m_a, k_a, d_a, b_a = linearize_assembly(ChainAssembly(chain_derivation(), numbers))
        mass, stiff, damp = mass + m_a, stiff + k_a, damp + d_a
        forcing[:, k] += b_a[:, 0]
        forcing[:, base] += b_a[:, 1:]
    return mass, stiff, damp


def chain_derivation():
    """The generic assembly's derivation (:func:`.assembly_chain.derive_chain`), cached."""
    from .assembly_chain import derive_chain

    return derive_chain()


def _bias_at_mass_center(data: ConfigData, forcing: np.ndarray) -> np.ndarray:
    """The biases as a force at F* and a moment: through the partial velocities of the direct
    disturbance inputs (a_d = F/m at F*, alpha_d = J^-1 M), i.e. Kane's own map at F*."""
    names = list(data.input_names)
    i_f = [names.index(f"w.a_d.{a}") for a in "xyz"]
    i_m = [names.index(f"w.alpha_d.{a}") for a in "xyz"]
    m, (j11, j22, j33, j12, j23, j31) = data.params[0], data.params[1:7]
    inertia = np.array([[j11, j12, j31], [j12, j22, j23], [j31, j23, j33]])
    total = sum(data.bias, np.zeros(6))
    return forcing[:, i_f] @ (total[:3] / m) + forcing[:, i_m] @ np.linalg.solve(inertia,
                                                                                 total[3:])


def _to_rho(deriv: Derivation, mass, damp, stiff, forcing, bias, p_map):
    """From (q, u) to rho = [dp, theta]: rho = T q, u = L rho_dot, L = (T P)^-1.

    Generalized forces for rho_dot are L^T times those for u (partial velocities V L).
    """
    t_map = np.eye(6)
    t_map[3:, 3:] = deriv.theta_jacobian
    t_inv = np.linalg.inv(t_map)
    l_map = np.linalg.inv(t_map @ p_map)
    return (l_map.T @ mass @ l_map, l_map.T @ damp @ l_map, l_map.T @ stiff @ t_inv,
            l_map.T @ forcing, l_map.T @ bias)


def symbolic_second_order(config, full: bool = False) -> SecondOrderModel:
    """Linearized equations M rho_ddot + D rho_dot + K rho = G w from sympy's KanesMethod.

    Same coordinates, signs and input order as :func:`aris_ctl.models.rigid.assemble`
    (``w.bias`` column when ``model.bias == "input"``), for MIM and ARIS configs (ARIS:
    flotor, umbilicals and coil forces only, see :func:`actuator_points`).

    Parameters
    ----------
    config : MimConfig or ArisConfig
    full : bool
        Linearize the umbilical law through the Linearizer too (see :func:`derive`).

    Returns
    -------
    SecondOrderModel
        ``umbilicals`` and ``extra_outputs`` are left empty.

    References
    ----------
    .. [1] Kane & Levinson (1985); ARIS seed eqs. 15-16, 30-59; MIM seed eqs. 128-204.
    .. [2] SymPy docs: ``Linearizer.linearize(op_point=..., A_and_B=False)``.
    """
    deriv = derivation_of(config, full)
    data = config_data(config, full)
    mass, damp, stiff, forcing, bias = _to_rho(deriv, *_qu_form(deriv, data))
    names = list(data.input_names)
    if config.model.bias == "input":
        forcing = np.hstack([forcing, bias[:, None]])
        names.append("w.bias")
    return SecondOrderModel(mass, damp, stiff, forcing, names, bias,
                            float(config.flotor.mass), config.flotor.inertia_matrix())


def bare_assemblies(config):
    """The config with massless, stiffness-free point-force assemblies (ARIS; MIM unchanged).

    Arm and pushrod masses and inertias zero, cross-flexure stiffness zero and the coil
    reaction on the arm off (``coil_reaction: none``): the flotor + umbilicals + coil forces of
    the ARIS seed's eq. 15 alone, the reference the tests compare the flotor derivation with.

    References
    ----------
    .. [1] ARIS seed eqs. 13-21 (assembly masses, flexure stiffness k1, coil force).
    """
    if config.system != "aris":
        return config
    from ..config import parse_config

    raw = config.model_dump()
    for act in raw["actuators"]:
        act["flexure_stiffness"], act["coil_reaction"] = 0.0, "none"
        for body in ("arm", "pushrod"):
            act[body].update(mass=0.0, inertia=None, principal=None)
    return parse_config(raw)
