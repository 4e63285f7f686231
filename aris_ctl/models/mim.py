"""The MIM / MIM-2 linearized state-space model (the MIM seed, NASA/TM-1999-208906).

Derivation settled on (the OCR of the seed garbles many equations; this is what the surrounding
text and the physics give, with the seed's equation numbers):

* Newton for the flotor (eqs. 1-3), linearized about zero relative angular velocity (eq. 11):
  m r_ddot_F* = F, J alpha = M (gyroscopic term dropped).
* Loads (eqs. 12-13): eight Lorentz forces F_i = -I_i L_i l_i x B_i at flotor points B_i
  (eq. 14), the umbilical force F_u = -sum_i (k_i x_a,i + c_i x_b,i) s_i + F_b (eqs. 15-18) at
  F_u, the umbilical moment M_ur = -2 sum_i (kappa_i x_d,i + gamma_i x_e,i) s_i + M_b
  (eqs. 19-38, with x_d = beta the Euler-parameter vector and theta = 2 beta for small
  angles), the direct disturbances F_d = m a_d (eq. 41) and M_d = J alpha_d (eq. 42). Gravity
  is absent in free fall.
* Stator acceleration a_in (eq. 40) enters because x_a is measured relative to the stator:
  x_b_dot = r_ddot_Fu - a_in (eqs. 43, 69), with the flotor point acceleration
  r_ddot_Fu = r_ddot_F* + alpha x r_{F*Fu} (eq. 11).
* Rotational kinematics (eqs. 52-57, 70-76): beta_ddot = alpha / 2 for small angles.
* Acceleration filter (eqs. 92-95): x_c_dot = w_h (a_E - x_c), a_E the inertial acceleration
  of the flotor point E (eq. 49).
* Constant-coefficient form (eqs. 97-101): the rotation matrix S/F Q = I for small angles.

The MIM seed's umbilical matrices are diagonal in stator axes (eqs. 15, 19-20, 80-81, 87-88:
one stiffness and one damping per axis, translational and rotational). The umbilical here is
the general one of :mod:`.umbilicals` (a full 6x6 K and C in its own frame, coupled blocks
allowed), a superset that reduces to the seed's when K and C are diagonal in stator axes.

The model is assembled in the coordinates rho = [dp, theta] (:mod:`.rigid`) and
transformed to the x_a..x_e states (:mod:`.statespace`). The Kane derivation of the seed
(eqs. 128-204) is reproduced independently by :mod:`.symbolic` with sympy's KanesMethod; the
tests compare the two.

References
----------
.. [1] The MIM seed: "The Microgravity Vibration Isolation Mount: a dynamic model for optimal
   controller design", NASA/TM-1999-208906, eqs. 1-127 (Newton) and 128-204 (Kane).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..config.schema import MimConfig, frame_matrix
from .kinematics import frame_twist_map
from .rigid import SecondOrderModel, assemble
from .umbilicals import umbilical_terms


def umbilicals_of(config) -> list:
    """Umbilical terms of a config (ARIS seed eqs. 30-59), points relative to F*_h.

    The bias wrench follows each seed's convention. ARIS (eqs. 32-33, 47): F_b acts at the
    umbilical's flotor point F_U, so it also carries the moment r_U x F_b. MIM (eqs. 172,
    174, 185-186): F_b and M_b act at the mass centre, so there is no lever arm and the
    generalized bias is [R^T F_b; R^T M_b]. Stiffness and damping act at F_U in both cases.
    """
    cm = np.asarray(config.flotor.mass_center)
    terms = []
    for u in config.umbilicals:
        rotation = frame_matrix(u.frame)
        t = umbilical_terms(u.name, rotation, np.asarray(u.flotor_point) - cm, u.stiffness,
                            u.damping, u.bias_force, u.bias_moment)
        if config.system == "mim":
            at_cm = frame_twist_map(rotation, np.zeros(3))
            t = replace(t, bias=at_cm.T @ np.concatenate([u.bias_force, u.bias_moment]))
        terms.append(t)
    return terms


def mim_second_order(config: MimConfig) -> SecondOrderModel:
    """Eq. R1 of :mod:`.rigid` for a MIM config: flotor, umbilicals, Lorentz actuators."""
    cm = np.asarray(config.flotor.mass_center)
    actuators = [(a.name, np.asarray(a.location) - cm, a.force_per_amp())
                 for a in config.actuators]
    return assemble(config.flotor.mass, config.flotor.inertia_matrix(), umbilicals_of(config),
                    actuators, bias_input=config.model.bias == "input")
