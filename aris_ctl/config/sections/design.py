"""The ``design:`` section of a configuration: the generalized plant and the synthesis options.

Validates ``design:`` with the keys ``axes``, ``rotations``, ``performance`` (``acceleration``,
``rattlespace``, ``current``), ``disturbances`` (``a_in``, ``alpha_in``, ``a_d``, ``alpha_d``,
``input``), ``measurements``, ``noise``, ``mixed``, ``mixsyn``, ``hinf``, ``lqg``, ``mu``,
``implementation_delay`` and ``rolloff``; every weight in them is a
:class:`~aris_ctl.config.sections.weights.WeightSpec`.

Signal groups and the generalized-plant names they produce (dotted file spelling):

* performance outputs z: ``z.acc.<axis>`` (flotor inertial acceleration at E or at a named
  point, model output ``a.<point>.<axis>``), ``z.rel_pos.<axis>`` / ``z.rel_rot.<axis>``
  (rattlespace, from the model's relative position/rotation), ``z.u.<coil>`` (currents);
* exogenous inputs w: ``w.a_in.<axis>`` (stator acceleration through a spectral-shaping
  weight), ``w.alpha_in.<axis>``, ``w.a_d.<axis>``, ``w.alpha_d.<axis>`` (direct
  disturbances) and one sensor noise per measurement ``w.n.<group>.<axis>``;
* control inputs u: every ``u.coil<i>`` of the model;
* measurements y: ``y.rel_pos.*``, ``y.rel_rot.*``, ``y.acc.*`` (model output plus noise).

Read :mod:`aris_ctl.design.weights` on how weights interact (implicit frequency weighting).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Discriminator, Field, Tag, ValidationError, field_validator

from ...core.errors import validation_to_config_error
from .. import quantities as q
from ..base import Strict
from ..members import unique_axes
from .weights import WeightSpec

Axis = Literal["x", "y", "z"]
TOL_MIN, TOL_MAX = 1e-12, 1.0  # relative gamma tolerance of the H-infinity search


class Acceleration(Strict):
    """Flotor inertial acceleration penalty (``point``: E, cm or a sensors.points name)."""

    point: str = "E"
    weight: WeightSpec = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))


class PointPenalty(Strict):
    """Relative displacement of a named flotor point (E, cm, a ``sensors.points`` name),
    d + theta x (r_P - r_pos), on ``axes``: a rack's top or mass centre kept in its gap."""

    point: str
    axes: list[Axis] = Field(default_factory=lambda: ["x", "y", "z"])
    weight: WeightSpec = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))

    @field_validator("axes")
    @classmethod
    def _axes(cls, v):
        return unique_axes(v)


def one_penalty_per_output(penalties: list) -> list:
    """Each (point, axis) once: two entries would be two design outputs of one name (sum
    their weights into one instead). Raises ValueError naming the repeated pair."""
    seen: dict[tuple[str, str], int] = {}
    for i, pen in enumerate(penalties):
        for ax in pen.axes:
            if (pen.point, ax) in seen:
                raise ValueError(f"entries [{seen[pen.point, ax]}] and [{i}] both penalize "
                                 f"{pen.point} on axis {ax}; expected each point and axis "
                                 "once (one weight per design output)")
            seen[pen.point, ax] = i
    return penalties


class Rattlespace(Strict):
    """Relative position (and optionally rotation) penalty: keeps the flotor in its gap.

    ``points``: penalties on the relative displacement of named flotor points too
    (z.point_pos.<point>.<axis>)."""

    weight: WeightSpec = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))
    rotation_weight: WeightSpec | None = None
    points: list[PointPenalty] = Field(default_factory=list)

    @field_validator("points")
    @classmethod
    def _once(cls, v):
        return one_penalty_per_output(v)


class Current(Strict):
    """Coil current penalty (one channel per coil)."""

    weight: WeightSpec = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))


class Performance(Strict):
    """The performance outputs z (omit a key to drop the group)."""

    acceleration: Acceleration | None = Field(default_factory=Acceleration)
    rattlespace: Rattlespace | None = Field(default_factory=Rattlespace)
    current: Current | None = Field(default_factory=Current)


class Shaped(Strict):
    """An exogenous input group with its (spectral-shaping) weight."""

    weight: WeightSpec = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))


class Disturbances(Strict):
    """Exogenous disturbance inputs (omit a key or set it to null to drop the group)."""

    a_in: Shaped | None = Field(default_factory=Shaped)
    alpha_in: Shaped | None = None
    a_d: Shaped | None = None
    alpha_d: Shaped | None = None
    # A disturbance added to every coil command at the design plant's input (u + W d): the
    # robustness channel of loop-transfer recovery at the plant input (Doyle & Stein 1979);
    # with roll-off or lag blocks in the design plant it enters before them.
    input: Shaped | None = None


class Noise(Strict):
    """One weight per measurement group (white noise through the weight)."""

    rel_pos: WeightSpec = Field(default_factory=lambda: WeightSpec(gain=1e-6))
    rel_rot: WeightSpec = Field(default_factory=lambda: WeightSpec(gain=1e-6))
    acc: WeightSpec = Field(default_factory=lambda: WeightSpec(gain=1e-5))


class Channel(Strict):
    """A w -> z channel given by name prefixes (``w.a_in``, ``z.acc``; empty = all)."""

    inputs: list[str] = Field(default_factory=list)
    outputs: list[str] = Field(default_factory=list)


class Mixed(Strict):
    """Mixed H2/H-infinity channel split and bound."""

    h2: Channel | None = Field(default_factory=Channel)
    hinf: Channel = Field(default_factory=Channel)
    gamma: float | None = None
    # pole region (MATLAB h2hinfsyn's REGION): closed-loop damping >= min_damping and natural
    # frequency <= max_natural_frequency; imposed by Chilali-Gahinet LMIs on the LMI path,
    # kept by the Laguerre pole on the Youla path (refused there when the nominal H2 loop is
    # outside), checked on every result (exit 3 naming the pole)
    min_damping: float | None = None
    max_natural_frequency: q.Frequency | None = None

    @field_validator("gamma", "max_natural_frequency")
    @classmethod
    def _pos(cls, v):
        if v is not None and not (np.isfinite(v) and v > 0):
            raise ValueError("must be positive and finite")
        return v

    @field_validator("min_damping")
    @classmethod
    def _damping(cls, v):
        if v is not None and not 0.0 <= v <= 1.0:
            raise ValueError("min_damping must be in [0, 1]")
        return v


class Mixsyn(Strict):
    """Mixed-sensitivity H-infinity design (MATLAB ``mixsyn``): W1 on S, W2 on KS, W3 on T.

    ``inputs``/``outputs`` pick the plant channels of the physical model by dotted prefix
    (``u`` or ``u.coil3`` -> ``y.rel_pos``, ``y.rel_rot`` or ``y.acc``); ``at`` places S and
    T at the plant output (e = r - y loop, as ``mixsyn``) or input. ``noise`` adds
    ``noise * v`` to the measurement e (needed at the input of a strictly proper plant). A
    weight may be null.
    """

    inputs: list[str] = Field(default_factory=lambda: ["u"])
    outputs: list[str] = Field(default_factory=lambda: ["y.rel_pos", "y.rel_rot"])
    at: Literal["input", "output"] = "output"
    w1: WeightSpec | None = None
    w2: WeightSpec | None = Field(default_factory=lambda: WeightSpec(shape="constant", gain=1.0))
    w3: WeightSpec | None = None
    noise: float = Field(default=0.0, ge=0)

    @field_validator("inputs", "outputs")
    @classmethod
    def _some(cls, v):
        if not v:
            raise ValueError("give at least one signal prefix")
        return v


class HinfOptions(Strict):
    """Options of the H-infinity gamma iteration."""

    tolerance: float = 1e-4

    @field_validator("tolerance")
    @classmethod
    def _tolerance(cls, v):
        # the search stops at hi <= lo (1 + tol): tol <= 0 (or below float resolution)
        # never stops
        if not (np.isfinite(v) and TOL_MIN <= v <= TOL_MAX):
            raise ValueError(f"tolerance must be a number in [{TOL_MIN:g}, {TOL_MAX:g}]")
        return v


class MuWeights(Strict):
    """Weights of the mu problem that replace the design's (omitted: the design's own).

    The design weights are tuned for H2 (an average); robust performance is a worst case,
    so the isolation channel may be given the requirement's own shape, e.g.
    ``acceleration: {shape: shelf, corner: "100 Hz", dc_gain: 1, hf_gain: 1e4}`` with
    ``a_in: {shape: constant, gain: 1}``: |W| = f / 0.01 Hz = 1 / limit up to 100 Hz.
    ``noise`` replaces the sensor noise weights (all three groups) in the mu problem.
    """

    acceleration: WeightSpec | None = None
    a_in: WeightSpec | None = None
    noise: Noise | None = None


class MuOptions(Strict):
    """Options of mu synthesis by D-K iteration (``aris-ctl synthesize mu``).

    The problem: the design plant of this section (with ``weights`` replacing some of its
    weights) with the ``uncertainty:`` channels of the config, the performance channels
    ``performance`` (name prefixes; empty = every w and z of the design plant) as one full
    complex block, their outputs scaled by ``performance_scale`` (>1 asks for more
    performance relative to robustness).
    """

    iterations: int = Field(default=5, ge=1, le=30)       # K steps, the first plain H-inf
    order: int = Field(default=2, ge=0, le=8)             # states of each D-scale fit
    frequencies: int = Field(default=40, ge=8, le=400)    # D-step grid points
    f_min: q.Frequency = 2 * np.pi * 1e-3                 # D-step grid (rad/s inside)
    f_max: q.Frequency = 2 * np.pi * 1e3
    improvement: float = Field(default=0.01, gt=0, lt=1)  # stop below this relative gain
    performance: Channel = Field(default_factory=Channel)
    performance_scale: float = Field(default=1.0, gt=0)
    weights: MuWeights = Field(default_factory=MuWeights)
    reduce_order: int | None = Field(default=None, ge=1)  # balanced truncation of the result
    # first D-scales: from the H2 design of the design weights (h2) or from D = I (identity)
    start: Literal["h2", "identity"] = "h2"
    # dk: D-K iteration (complex mu, D-scales; the options above); dgq: D,G-Q iteration on
    # the Youla parameter of the mixed design (real parameters kept real), with dQ on a
    # Laguerre basis of this pole and order, at most dgq_iterations steps
    solver: Literal["dk", "dgq"] = "dk"
    pole: q.Frequency = 2 * np.pi * 1.0
    basis_order: int = Field(default=8, ge=1, le=32)
    dgq_iterations: int = Field(default=8, ge=1, le=30)

    @field_validator("f_min", "f_max", "pole")
    @classmethod
    def _positive(cls, v):
        if not (np.isfinite(v) and v > 0):
            raise ValueError("must be a positive finite frequency")
        return v

    @field_validator("f_max")
    @classmethod
    def _above(cls, v, info):
        low = info.data.get("f_min")
        if low is not None and not v > low:
            raise ValueError("f_max must be above f_min")
        return v


# An LQG weight: a number is an intensity (q_i, r, W_j, V_k: the cost q x'x, the noise
# covariance W), a weight spec is an amplitude filter (z = W(s) x, w = W(s) white): the
# frequency-shaped cost and coloured noise of Gupta (1980), which Hampton et al. (1996) use for
# the ARIS/MIM isolation problem. A constant weight of gain g equals the intensity g**2.
#
# The member is chosen by the value's form (a mapping is a weight spec), so that an error in a
# weight spec is reported at its own key: an untagged union also reported "not a number" at
# ``a_in.float`` and that path could win. The tags hold "[", so the loader leaves them out of
# the key path (aris_ctl.core.errors.format_loc drops union member names).
LqgWeight = Annotated[
    Annotated[float, Tag("[number]")] | Annotated[WeightSpec, Tag("[weight spec]")],
    Discriminator(lambda v: "[weight spec]" if isinstance(v, (dict, WeightSpec))
                  else "[number]")]
LQG_GROUPS = {"state_weights": {"x_a", "x_b", "x_c", "x_d", "x_e"},
              "process_noise": {"a_in", "alpha_in", "a_d", "alpha_d", "input"},
              "sensor_noise": {"rel_pos", "rel_rot", "acc"}}


class LqgPointWeight(PointPenalty):
    """LQG cost q d_P'd_P on the relative displacement d_P of a named flotor point (E, cm,
    a ``sensors.points`` name) on ``axes`` (``weight``: an intensity or a weight spec)."""

    weight: LqgWeight = 1.0


class Lqg(Strict):
    """Hampton's LQG: cost sum q_i x_i'x_i + r u'u, noise intensities, optionally shaped.

    Each value is an intensity (a number) or a frequency-shaping weight (a weight spec); with
    weight specs the problem is posed on the model augmented by the weight states and solved
    by the same two Riccati equations (still an LQG problem: white noise, quadratic cost).

    References
    ----------
    .. [1] N. K. Gupta, "Frequency-shaped cost functionals: extension of linear-quadratic-
       Gaussian design methods", J. Guidance and Control 3(6), 1980.
    .. [2] R. D. Hampton, C. R. Knospe, P. E. Allaire, C. M. Grodsinsky, "Microgravity
       isolation system design: a modern control synthesis framework", J. Guidance, Control,
       and Dynamics 19(1), 1996.
    """

    state_weights: dict[str, LqgWeight] = Field(
        default_factory=lambda: {"x_a": 1.0, "x_b": 0.0, "x_c": 1.0, "x_d": 1.0, "x_e": 0.0})
    current_weight: LqgWeight = 1.0
    # cost on the relative displacement of named flotor points (an intensity or a shaping
    # weight per entry, as state_weights): [{point: cm, axes: [x, y], weight: 1600}]
    point_weights: list[LqgPointWeight] = Field(default_factory=list)
    process_noise: dict[str, LqgWeight] = Field(default_factory=lambda: {"a_in": 1.0})
    sensor_noise: dict[str, LqgWeight] = Field(
        default_factory=lambda: {"rel_pos": 1e-12, "rel_rot": 1e-12, "acc": 1e-10})

    @field_validator("state_weights", "process_noise", "sensor_noise")
    @classmethod
    def _known(cls, v, info):
        unknown = sorted(set(v) - LQG_GROUPS[info.field_name])
        if unknown:
            raise ValueError(f"unknown signal group {unknown}; expected some of "
                             f"{sorted(LQG_GROUPS[info.field_name])}")
        return v

    @field_validator("state_weights", "process_noise", "sensor_noise")
    @classmethod
    def _nonneg(cls, v):
        bad = [k for k, x in v.items() if isinstance(x, float) and not x >= 0]
        if bad:
            raise ValueError(f"weights and intensities must not be negative ({bad})")
        return v

    @field_validator("point_weights")
    @classmethod
    def _once(cls, v):
        return one_penalty_per_output(v)

    @field_validator("current_weight")
    @classmethod
    def _pos(cls, v):
        if isinstance(v, float) and not v > 0:
            raise ValueError("current_weight must be positive (R > 0)")
        return v


class DesignSpec(Strict):
    """The ``design:`` section (every key optional; defaults give a well-posed plant)."""

    axes: list[Axis] = Field(default_factory=lambda: ["x", "y", "z"])
    rotations: list[Axis] = Field(default_factory=lambda: ["x", "y", "z"])
    performance: Performance = Field(default_factory=Performance)
    disturbances: Disturbances = Field(default_factory=Disturbances)
    measurements: list[Literal["rel_pos", "rel_rot", "acc"]] = Field(
        default_factory=lambda: ["rel_pos", "rel_rot", "acc"])
    noise: Noise = Field(default_factory=Noise)
    mixed: Mixed = Field(default_factory=Mixed)
    mixsyn: Mixsyn | None = None
    hinf: HinfOptions = Field(default_factory=HinfOptions)
    lqg: Lqg = Field(default_factory=Lqg)
    mu: MuOptions = Field(default_factory=MuOptions)
    # Design against the flight loop's lag: a Pade block of the controller's delay + T/2 on
    # every coil (aris_ctl.design.implementation; the values come from controller:).
    implementation_delay: bool = False
    # Controller roll-off by design: a SISO low-pass put on every coil of the design plant and
    # appended to the synthesized controller (K = rolloff * K_design), unit DC gain expected.
    rolloff: WeightSpec | None = None

    @field_validator("axes", "rotations")
    @classmethod
    def _axes(cls, v):
        # a repeated axis silently drops another from the design plant
        return unique_axes(v)

    @field_validator("measurements")
    @classmethod
    def _some(cls, v):
        if not v:
            raise ValueError("at least one measurement group is needed")
        if len(set(v)) != len(v):
            raise ValueError("measurement groups must be unique")
        return v


def mu_design(spec: DesignSpec) -> DesignSpec:
    """``spec`` with the weights of ``spec.mu.weights`` in place of its own."""
    w = spec.mu.weights
    perf, dist = spec.performance, spec.disturbances
    if w.acceleration is not None:
        acc = (perf.acceleration or Acceleration()).model_copy(update={"weight": w.acceleration})
        perf = perf.model_copy(update={"acceleration": acc})
    if w.a_in is not None:
        dist = dist.model_copy(update={"a_in": Shaped(weight=w.a_in)})
    noise = spec.noise if w.noise is None else w.noise
    return spec.model_copy(update={"performance": perf, "disturbances": dist, "noise": noise})


def parse_design(section: dict | None) -> DesignSpec:
    """Validate a ``design:`` mapping (raises ConfigError with the key path)."""
    try:
        return DesignSpec.model_validate(section or {})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="design", model=DesignSpec) from None
