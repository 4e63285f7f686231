"""Actuation authority: the wrench matrix of the coils about the mass centre and its rank.

The coil columns of the generalized forcing G of eq. R1 (:mod:`.rigid`) are, in the
coordinates rho = [dp, theta] of the mass centre, the wrench [F; M] (N/A, N m/A) that one
ampere in each coil applies to the flotor about F*_h: for the MIM F_i = -L_i l_i x B_i at B_i
(MIM seed eq. 14) and M_i = r_i x F_i; for ARIS the assembly's force along its pushrod
through the bell-crank statics (ARIS seed eqs. 13-21). A flotor is levitated with full 6-DOF
authority only if that 6 x n_coils matrix has rank 6; a rank-deficient layout reaches the
missing direction only through the umbilical (the loop is then stabilizable at best by the
umbilical's own restoring force and no design can isolate it).

Forces and moments have different units, so the singular values are taken of the matrix with
the moment rows divided by a characteristic length (the RMS coil distance from the mass
centre): the rank does not depend on that choice, the condition number is then unit-free.

References
----------
.. [1] The MIM seed, NASA/TM-1999-208906, eq. 14 (Lorentz force), eqs. 12-13 (loads).
.. [2] The ARIS seed (Rupert, Hampton, Beech), eqs. 13-21 (actuator assembly statics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ConfigError

WRENCH_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
RANK_TOL = 1e-9  # relative to the largest singular value


@dataclass
class Actuation:
    """Singular values of the scaled wrench matrix and what they say.

    ``wrench`` is 6 x n (SI, about the mass centre); ``length`` the scale [m] of the moment
    rows; ``missing`` one unit wrench direction per singular value below the rank tolerance.
    """

    wrench: np.ndarray
    length: float
    singular_values: list[float]
    rank: int
    condition: float
    missing: list[list[float]]

    def to_dict(self) -> dict:
        return {"singular_values": self.singular_values, "rank": self.rank,
                "condition": self.condition if np.isfinite(self.condition) else None,
                "moment_scale_m": self.length, "missing_directions": self.missing}


def wrench_matrix(model, n_coils: int) -> np.ndarray:
    """The 6 x n_coils coil block of G (eq. R1): wrench about F*_h per ampere."""
    return np.asarray(model.forcing, float)[:, :n_coils]


def moment_length(points: np.ndarray) -> float:
    """RMS distance [m] of the coil points from the mass centre (1 m if they are all on it)."""
    points = np.atleast_2d(np.asarray(points, float))
    r = float(np.sqrt(np.mean(np.sum(points ** 2, axis=1)))) if points.size else 0.0
    return r if r > 0 else 1.0


def actuation(wrench: np.ndarray, length: float = 1.0) -> Actuation:
    """Rank, singular values and missing directions of a wrench matrix.

    >>> import numpy as np
    >>> a = actuation(np.vstack([np.eye(3), np.zeros((3, 3))]))
    >>> a.rank, a.missing[0][3:]
    (3, [1.0, 0.0, 0.0])
    """
    w = np.asarray(wrench, float)
    scaled = w.copy()
    scaled[3:] /= length
    if scaled.shape[1] == 0:
        u, s = np.eye(6), np.zeros(0)
    else:
        u, s, _ = np.linalg.svd(scaled, full_matrices=True)
    sv = np.zeros(6)
    sv[: s.size] = s[:6]
    tol = RANK_TOL * max(sv.max(), 1e-300)
    rank = int(np.sum(sv > tol))
    missing = []
    for k in range(rank, 6):
        d = u[:, k].copy()
        d = d * np.sign(d[np.argmax(np.abs(d))])
        missing.append([round(float(x), 6) + 0.0 for x in d])
    cond = float(sv[0] / sv[5]) if sv[5] > tol else float("inf")
    return Actuation(w, float(length), [float(x) for x in sv], rank, cond, missing)


def describe_direction(direction) -> str:
    """``[0,0,0,0,0,1]`` -> ``'Mz'``; mixed directions as a signed combination."""
    parts = [(abs(c), f"{'+' if c > 0 else '-'}{c and abs(c):.3g} {n}")
             for c, n in zip(direction, WRENCH_NAMES, strict=True) if abs(c) > 1e-3]
    if len(parts) == 1:
        return parts[0][1].split(" ", 1)[1]
    return " ".join(p for _, p in sorted(parts, reverse=True))


def require_full_authority(act: Actuation, allowed: bool) -> None:
    """Raise ConfigError (exit 2) for a rank-deficient layout unless ``allowed``.

    A model without actuators is passive (verify's flotor_only variant, derived in code):
    there is no authority to judge. A config file without them is refused at load unless it
    sets ``actuators_underactuated`` (aris_ctl.config.schema.ConfigBase).
    """
    if act.rank == 6 or allowed or act.wrench.shape[1] == 0:
        return
    dirs = "; ".join(describe_direction(d) for d in act.missing)
    sv = ", ".join(f"{x:.3g}" for x in act.singular_values)
    raise ConfigError(
        "actuators", f"the coils cannot produce the wrench direction(s) {dirs} about the mass "
        f"centre (wrench matrix rank {act.rank} of 6, singular values {sv}); expected full "
        "6-DOF authority (set actuators_underactuated: true to build it anyway)")
