"""Configuration schema: YAML -> validated, SI-valued pydantic models.

Every model forbids unknown keys. Physical checks (positive mass, symmetric positive-definite
inertia, orthonormal rotations, positive semi-definite stiffness and damping) raise with a
message naming what was expected; :func:`aris_ctl.config.load_config` turns them into a
:class:`~aris_ctl.core.errors.ConfigError` carrying the key path.

References
----------
.. [1] Rupert, Hampton, Beech, "A Kane's Dynamics Model for the Active Rack Isolation System,
   Part Three", NASA TM (the ARIS seed): umbilical frames eqs. 1-2, attachment points eqs.
   22, 39-41, stiffness/damping and biases eqs. 32-36.
.. [2] The MIM state-space model TM (the MIM seed): Lorentz force eq. 14, filter eq. 92.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, Field, field_validator, model_validator

from . import members
from . import quantities as q
from .base import Strict, check_psd, check_spd, check_triangle


class Flotor(Strict):
    """The isolated body (MIM flotor, ARIS rack).

    ``mass_center`` is the home position of the mass center F* in the stator reference frame;
    ``inertia`` is the central inertia in the flotor frame (aligned with the stator frame at
    home), or ``principal`` gives its diagonal.
    """

    mass: q.Mass
    inertia: q.InertiaMatrix | None = None
    principal: q.PrincipalInertia | None = None
    mass_center: q.Point = Field(default_factory=lambda: [0.0, 0.0, 0.0])

    @field_validator("mass")
    @classmethod
    def _positive_mass(cls, v: float) -> float:
        if not v > 0.0:
            raise ValueError("mass must be positive")
        return v

    @field_validator("inertia")
    @classmethod
    def _spd_inertia(cls, v):
        if v is not None:
            check_spd(np.array(v), "inertia")
            check_triangle(np.linalg.eigvalsh(np.array(v)), "inertia")
        return v

    @field_validator("principal")
    @classmethod
    def _positive_principal(cls, v):
        if v is not None and min(v) <= 0:
            raise ValueError("principal moments of inertia must be positive")
        if v is not None:
            check_triangle(v, "principal")
        return v

    @model_validator(mode="after")
    def _one_inertia(self):
        if (self.inertia is None) == (self.principal is None):
            raise ValueError("give exactly one of 'inertia' (3x3) or 'principal' (3 values)")
        return self

    def inertia_matrix(self) -> np.ndarray:
        if self.inertia is not None:
            return np.array(self.inertia, dtype=float)
        return np.diag(self.principal)


class EulerFrame(Strict):
    """A rotation given by Euler angles (scipy sequence, e.g. ``xyz`` intrinsic ``XYZ``)."""

    euler: q.EulerAngles
    sequence: str = "XYZ"

    @field_validator("sequence")
    @classmethod
    def _valid_sequence(cls, v: str) -> str:
        if len(v) != 3 or not (set(v) <= set("xyz") or set(v) <= set("XYZ")):
            raise ValueError("sequence must be 3 letters of xyz (extrinsic) or XYZ (intrinsic)")
        return v

    def matrix(self) -> np.ndarray:
        # Rows of the matrix are the new unit vectors in stator components (eq. 1).
        return euler_matrix(self.sequence, self.euler).T


def _elementary(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis.lower()]
    r = np.eye(3)
    r[i, i] = r[j, j] = c
    r[i, j], r[j, i] = -s, s
    return r


def euler_matrix(sequence: str, angles) -> np.ndarray:
    """``scipy.spatial.transform.Rotation.from_euler(sequence, angles).as_matrix()`` in numpy.

    Upper case is intrinsic (R = R1 R2 R3), lower case extrinsic (R = R3 R2 R1); scipy is slow
    to import and this is on every model build (equal to scipy's to ~1e-16).
    """
    factors = [_elementary(a, float(x)) for a, x in zip(sequence, angles, strict=True)]
    if sequence.islower():
        factors.reverse()
    return factors[0] @ factors[1] @ factors[2]


def frame_matrix(frame: list[list[float]] | EulerFrame | None) -> np.ndarray:
    """3x3 rotation matrix of a ``frame`` key; rows are the frame's unit vectors (eq. 1)."""
    if frame is None:
        return np.eye(3)
    if isinstance(frame, EulerFrame):
        return frame.matrix()
    return np.array(frame, dtype=float)


def _check_rotation(matrix: list[list[float]] | EulerFrame):
    if isinstance(matrix, EulerFrame):
        return matrix
    r = np.array(matrix, dtype=float)
    err = np.abs(r @ r.T - np.eye(3)).max()
    if err > 1e-6:
        raise ValueError(f"rotation matrix must be orthonormal (max |R R^T - I| = {err:.3g})")
    if np.linalg.det(r) < 0:
        raise ValueError("rotation matrix must be proper (det = +1), not a reflection")
    return matrix


# A frame given as a rotation matrix (checked proper orthonormal) or as Euler angles: the
# one type of every frame key (umbilical frames, cross-flexure frames, stinger rotations).
Rotation = Annotated[q.RotationMatrix | EulerFrame, AfterValidator(_check_rotation)]


class Umbilical(Strict):
    """One umbilical: eqs. 30-36 of the ARIS seed.

    ``frame`` is the rotation matrix of eq. 1 (rows: the umbilical unit vectors xi_i in stator
    components) or Euler angles. ``stiffness``/``damping`` are 6x6 in the umbilical frame
    (order x1 x2 x3 phi1 phi2 phi3) or 6-vectors (their diagonals). Biases are in the
    umbilical frame (eqs. 32-33).
    """

    name: str
    flotor_point: q.Point
    stator_point: q.Point | None = None
    frame: Rotation | None = None
    stiffness: q.Stiffness6
    damping: q.Damping6 = Field(default_factory=lambda: np.zeros((6, 6)).tolist())
    bias_force: q.ForceVector = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    bias_moment: q.MomentVector = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Structural (hysteretic) damping, approximated: C = loss_factor * K / w_ref, the viscous
    # damping that dissipates the hysteretic energy per cycle at the reference frequency only
    # (below it the model is under-damped relative to hysteresis, above it over-damped).
    loss_factor: q.Dimensionless | None = None
    loss_reference: q.Frequency | None = None

    @model_validator(mode="after")
    def _structural_damping(self):
        if self.loss_factor is None and self.loss_reference is None:
            return self
        if self.loss_factor is None or self.loss_reference is None:
            raise ValueError("loss_factor and loss_reference go together (C = eta K / w_ref)")
        if not (np.isfinite(self.loss_factor) and self.loss_factor >= 0):
            raise ValueError("loss_factor must be a finite, non-negative number")
        if not (np.isfinite(self.loss_reference) and self.loss_reference > 0):
            raise ValueError("loss_reference must be a positive frequency")
        k = np.asarray(self.stiffness, float)
        c = self.loss_factor * 0.5 * (k + k.T) / self.loss_reference
        given = np.asarray(self.damping, float)
        # (a re-validated dump carries the derived C: accept exactly that one)
        if np.any(given != 0) and not np.allclose(given, c, rtol=1e-12, atol=0):
            raise ValueError("give damping or loss_factor/loss_reference, not both")
        object.__setattr__(self, "damping", c.tolist())  # frozen model: set once, here
        return self

    @field_validator("stiffness")
    @classmethod
    def _k_psd(cls, v):
        check_psd(np.array(v), "stiffness")
        return v

    @field_validator("damping")
    @classmethod
    def _c_psd(cls, v):
        check_psd(np.array(v), "damping")
        return v


class LorentzActuator(Strict):
    """A MIM Lorentz actuator (coil on the stator, magnets on the flotor), eq. 14 of the MIM seed.

    Force on the flotor per unit current: ``-coil_length * current_direction x flux_density``,
    applied at the flotor-fixed point ``location`` (B_i).
    """

    name: str
    location: q.Point
    current_direction: q.Direction
    coil_length: q.Length
    flux_density: q.FluxVector

    @field_validator("current_direction")
    @classmethod
    def _unit(cls, v):
        n = float(np.linalg.norm(v))
        if abs(n - 1.0) > 1e-6:
            raise ValueError(f"current_direction must be a unit vector (norm {n:.6g})")
        return v

    @field_validator("coil_length")
    @classmethod
    def _positive(cls, v):
        if not v > 0:
            raise ValueError("coil_length must be positive")
        return v

    def force_per_amp(self) -> np.ndarray:
        direction = np.asarray(self.current_direction)
        return -self.coil_length * np.cross(direction, np.asarray(self.flux_density))


class CrossFlexure(Strict):
    """Cross-flexure center F_i and its flotor-fixed frame f^i (rows f1, f2, f3)."""

    point: q.Point
    frame: Rotation | None = None


class Arm(Strict):
    """ARIS actuator arm A_i: mass, central inertia (arm frame), mass-center offsets (eq. 20)."""

    mass: q.Mass
    inertia: q.InertiaMatrix | None = None
    principal: q.PrincipalInertia | None = None
    a1: q.Length = 0.0
    a2: q.Length = 0.0

    @field_validator("mass")
    @classmethod
    def _nonneg(cls, v):
        if v < 0:
            raise ValueError("mass must not be negative")
        return v

    # zero is allowed (a massless assembly body), so semi-definite, unlike the flotor's
    @field_validator("inertia")
    @classmethod
    def _psd_inertia(cls, v):
        if v is not None:
            m = np.array(v, dtype=float)
            if not np.allclose(m, m.T) or np.linalg.eigvalsh(m).min() < 0:
                raise ValueError("inertia must be symmetric positive semi-definite")
            check_triangle(np.linalg.eigvalsh(m), "inertia")
        return v

    @field_validator("principal")
    @classmethod
    def _nonneg_principal(cls, v):
        if v is not None:
            if min(v) < 0:
                raise ValueError("principal moments of inertia must not be negative")
            check_triangle(v, "principal")
        return v

    @model_validator(mode="after")
    def _inertia(self):
        if self.inertia is not None and self.principal is not None:
            raise ValueError("give at most one of 'inertia' or 'principal'")
        return self

    def inertia_matrix(self) -> np.ndarray:
        if self.inertia is not None:
            return np.array(self.inertia, dtype=float)
        return np.diag(self.principal) if self.principal is not None else np.zeros((3, 3))


class Pushrod(Arm):
    """ARIS pushrod P_i: mass, central inertia, mass-center distance p2 from S_i (eq. 19)."""

    a1: float = Field(default=0.0, exclude=True)
    a2: float = Field(default=0.0, exclude=True)
    p2: q.Length = 0.0


class ArisActuator(Strict):
    """One ARIS actuator assembly (sections 2-4, eqs. 13-21 of the ARIS seed)."""

    name: str
    cross_flexure: CrossFlexure
    l1: q.Length
    l2: q.Length
    l3: q.Length
    l4: q.Length
    arm: Arm
    pushrod: Pushrod
    flexure_stiffness: q.RotStiffness
    force_constant: q.ForcePerCurrent
    # Where the reaction of the coil force acts (ARIS seed eqs. 13-15): "arm" (the coil sits at
    # A3 on the arm, so its reaction F^C a1 acts on the arm; the pair is internal to the
    # assembly and drives the flotor through the lever and pushrod), or "none" (only the
    # eq. 15 flotor term -F^C a1 at A3, as if the coil were fixed to the stator).
    coil_reaction: Literal["arm", "none"] = "arm"
    # ARIS seed section 2: the arm frame at the upper stinger (a^i, and with it the pushrod and
    # lower-stinger frames p^i, s^i at the reference) is the flexure frame f^i turned by a fixed
    # rotation: rows = a1, a2, a3 in f^i components (or Euler angles). p2 = a2 is the pushrod
    # direction (from S_i to A2). Default: none (a = f, the pushrod along f2).
    stinger_rotation: Rotation | None = None
    # Joint springs of the stingers [k2, k3, k4, k5, k6] on the angles q2..q6 of section 3
    # (upper: about p1, about t3; lower: about s3, r2, q1), scaled like flexure_stiffness by
    # model.actuator_stiffness_scale. Default: none (frictionless ideal joints).
    stinger_stiffness: q.StingerStiffness | None = None

    @field_validator("stinger_stiffness")
    @classmethod
    def _stinger_nonneg(cls, v):
        if v is not None and min(v) < 0:
            raise ValueError("stinger stiffnesses must not be negative")
        return v

    @field_validator("l3")
    @classmethod
    def _pushrod_length(cls, v):
        if not v > 0:
            raise ValueError("pushrod length l3 must be positive")
        return v

    @field_validator("l2")
    @classmethod
    def _lever_arm(cls, v):
        if not abs(v) > 0:
            raise ValueError("arm offset l2 must be nonzero: with l2 = 0 the pushrod passes "
                             "through the cross-flexure and the loop closure is singular")
        return v

    @field_validator("flexure_stiffness")
    @classmethod
    def _k_nonneg(cls, v):
        if v < 0:
            raise ValueError("flexure_stiffness must not be negative")
        return v

    @field_validator("force_constant")
    @classmethod
    def _force_constant(cls, v):
        # as the MIM coil_length: a zero constant is a dead coil (no authority, and a zero
        # column of the wrench matrix); the direction of the force is the geometry's
        if not v > 0:
            raise ValueError("force_constant must be positive")
        return v

    @model_validator(mode="after")
    def _reaction_needs_bare_assembly(self):
        # Without the coil's reaction on the arm, the bell crank is out of static equilibrium:
        # the model is only meaningful when the assembly has no mass, inertia or stiffness
        # (the like-for-like reference of aris_ctl.models.symbolic_model.bare_assemblies).
        if self.coil_reaction == "none":
            heavy = [f"{b}.mass" for b in ("arm", "pushrod") if getattr(self, b).mass > 0]
            heavy += [f"{b}.inertia" for b in ("arm", "pushrod")
                      if np.any(getattr(self, b).inertia_matrix() != 0)]
            if self.flexure_stiffness > 0:
                heavy.append("flexure_stiffness")
            if self.stinger_stiffness is not None and max(self.stinger_stiffness) > 0:
                heavy.append("stinger_stiffness")
            if heavy:
                raise ValueError("coil_reaction: none is only for massless, stiffness-free "
                                 "assemblies (it breaks the bell crank's equilibrium); "
                                 f"this one has nonzero {', '.join(heavy)}; use 'arm'")
        return self


class Sensors(Strict):
    """Sensing: acceleration point E, filter corner omega_h (eq. 92), position sensing point."""

    acceleration_point: q.Point | None = None
    filter_corner: q.Frequency = 2 * np.pi * 100.0
    position_point: q.Point | None = None
    points: dict[str, q.Point] = Field(default_factory=dict)

    @field_validator("filter_corner")
    @classmethod
    def _positive(cls, v):
        if not v > 0:
            raise ValueError("filter_corner must be positive")
        return v


class ModelOptions(Strict):
    """How the linear model is built."""

    bias: Literal["shift", "input"] = "shift"
    # a negative scale is a negative flexure stiffness: no passive flexure has one
    actuator_stiffness_scale: q.Dimensionless = Field(default=1.0, ge=0)


class ConfigBase(Strict):
    """Keys common to every configuration (top level of the YAML file)."""

    name: str
    system: Literal["mim", "aris"]
    units: Literal["si", "us"] = "si"
    description: str = ""
    flotor: Flotor
    umbilicals: list[Umbilical] = Field(default_factory=list)
    sensors: Sensors = Field(default_factory=Sensors)
    model: ModelOptions = Field(default_factory=ModelOptions)
    disturbances: dict[str, Any] = Field(default_factory=dict)
    design: dict[str, Any] | None = None
    requirements: dict[str, Any] | None = None
    simulation: dict[str, Any] | None = None
    controller: dict[str, Any] | None = None
    uncertainty: dict[str, Any] | None = None
    sources: dict[str, str] = Field(default_factory=dict)
    # A layout without full 6-DOF authority is an error at model build unless this is set
    # (aris_ctl.models.actuation); a config without any actuator is one at load.
    actuators_underactuated: bool = False

    @model_validator(mode="after")
    def _names_and_members(self):
        # names of list entries and mapping keys (actuators[2].name, sensors.points.E): this
        # is the root model, so aris_ctl.config.members raises with the full key path
        members.check_names(self)
        members.require_actuators(self)
        members.warn_asymmetric(self)
        return self

    def acceleration_points(self) -> list[str]:
        """The names of the model's acceleration outputs ``a.<name>.*``: E, cm and the
        ``sensors.points`` names (what a requirement's or the design's ``point`` may name)."""
        return [*members.RESERVED_POINTS, *self.sensors.points]


class Stops(Strict):
    """MIM stops: the clearance from home along each stator axis at every flotor point the
    model knows (:func:`aris_ctl.simulation.stops.stop_points`)."""

    gap: q.Length

    @field_validator("gap")
    @classmethod
    def _positive_gap(cls, v: float) -> float:
        if not 0.0 < v < np.inf:
            raise ValueError("gap must be a positive length")
        return v


class MimConfig(ConfigBase):
    """A MIM / MIM-2 configuration: flotor, umbilical(s), 8 Lorentz actuators, stops."""

    system: Literal["mim"]
    actuators: list[LorentzActuator] = Field(default_factory=list)
    stops: Stops | None = None


class ArisConfig(ConfigBase):
    """An ARIS configuration: rack, umbilicals, 8 actuator assemblies."""

    system: Literal["aris"]
    actuators: list[ArisActuator] = Field(default_factory=list)


Config = MimConfig | ArisConfig
