"""Uncertain models: parameters of the ``uncertainty:`` section, rebuilt models and the LFT.

Each uncertain parameter is a scale factor s in [low, high] on config values (umbilical K or
C, coil force constants, sensor groups); it is written s = c + h delta with c, h the centre
and half-width of the range and delta in [-1, 1]. The model matrices are affine in each s
(K_j, C_j and the force constants enter the equations of motion linearly, eqs. 30-36 and
13-15 of the ARIS seed), so with M(s) = [[A, B], [C, D]]

    M(c + h delta) = M(c) + sum_k delta_k h dM_k,    h dM_k = L_k R_k   (rank r_k)

and the uncertain model is the upper LFT F_u(N, Delta) of the centre model N with extra
inputs ``w:delta:<k>:<i>`` (x' += L_A w, y += L_C w) and outputs ``z:delta:<k>:<i>``
(= R [x; u]), Delta = diag(delta_k I_{r_k}) real repeated scalars [1]. dM_k is taken from
models rebuilt with the scaled config values (exact for an affine map; a third rebuild checks
the affinity), so the LFT is of the very model `build-model` produces, whatever its states.

The ``unmodelled`` weight adds a full complex block at the plant input: inputs
``w:delta_c:<coil>`` entering like the coil currents and outputs ``z:delta_c:<coil>`` = W u.

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, 1996, secs. 10.2
   (LFTs), 11.1 (structured uncertainty: real repeated scalars, full complex blocks).
.. [2] R. S. Smith, "Model validation and parameter identification for systems in H-infinity
   and l1", and Packard & Doyle, "The complex structured singular value", Automatica 29(1),
   1993 (low-rank parameter LFTs).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from ..config.sections.uncertainty import SCALE_MAPS, UncertaintySpec, members
from ..core.errors import ConfigError

AFFINE_TOL = 1e-9


# Hz: where robust isolation is judged (``aris-ctl robustness``) and designed for (``synthesize
# mu`` with the dgq solver): one point per decade of the isolation requirement's band
ROBUST_ISOLATION_HZ = (0.01, 0.1, 1.0, 10.0)
# Hz: the grid of robust-stability mu (``aris-ctl robustness`` and the mu a synthesis reports),
# ten points per decade; the peak is refined between grid points on top of it
ROBUST_STABILITY_HZ = tuple(np.logspace(-3, 3, 61))


@dataclass(frozen=True)
class Parameter:
    """One uncertain scale factor: ``kind`` (section map), the members it scales, its range."""

    name: str
    kind: str
    members: tuple[str, ...]
    low: float
    high: float

    @property
    def centre(self) -> float:
        return 0.5 * (self.low + self.high)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.high - self.low)


def parameters(config, spec: UncertaintySpec) -> list[Parameter]:
    """The uncertain parameters of ``spec`` (explicit names first, then ``each``/``all``)."""
    out = []
    for kind in SCALE_MAPS:
        ranges = getattr(spec, kind)
        names = members(config, kind)
        named = [m for m in names if m in ranges]
        rest = [m for m in names if m not in ranges]
        for m in named:
            out.append(Parameter(f"{kind}.{m}", kind, (m,), *ranges[m]))
        if "each" in ranges:
            out += [Parameter(f"{kind}.{m}", kind, (m,), *ranges["each"]) for m in rest]
        if "all" in ranges and rest:
            out.append(Parameter(f"{kind}.all", kind, tuple(rest), *ranges["all"]))
    return out


def _scale_actuator(act, s: float):
    if hasattr(act, "force_constant"):
        return act.model_copy(update={"force_constant": act.force_constant * s})
    return act.model_copy(update={"coil_length": act.coil_length * s})  # MIM: F = -L l x B


def scaled_config(config, params: list[Parameter], scales: dict[str, float]):
    """A copy of ``config`` with each parameter's members scaled by ``scales[name]``.

    Sensor scales are not config values; :func:`perturbed_model` applies them.
    """
    k, c, f = {}, {}, {}
    for p in params:
        s = float(scales.get(p.name, 1.0))
        target = {"umbilical_stiffness": k, "umbilical_damping": c, "force_constant": f}.get(p.kind)
        if target is not None:
            for m in p.members:
                target[m] = target.get(m, 1.0) * s
    umbs = [u.model_copy(update={
        "stiffness": (np.asarray(u.stiffness) * k.get(u.name, 1.0)).tolist(),
        "damping": (np.asarray(u.damping) * c.get(u.name, 1.0)).tolist()})
        for u in config.umbilicals]
    acts = [_scale_actuator(a, f[a.name]) if a.name in f else a for a in config.actuators]
    new = config.model_copy(update={"umbilicals": umbs, "actuators": acts})
    object.__setattr__(new, "_meta", getattr(config, "_meta", {}))
    return new


def perturbed_model(config, params: list[Parameter], scales: dict[str, float],
                    states: str | None = None) -> control.StateSpace:
    """The physical model rebuilt with the parameters at ``scales`` (a missing name: 1)."""
    from ..models import build_model

    unknown = set(scales) - {p.name for p in params}
    if unknown:
        raise ConfigError("scales", "not an uncertain parameter of the config", sorted(unknown))
    sys = build_model(scaled_config(config, params, scales), states)
    row = np.ones(sys.noutputs)
    outs = list(sys.output_labels)
    for p in params:
        if p.kind == "sensor_scale":
            for i, n in enumerate(outs):
                if n.startswith(f"y:{p.members[0]}:"):
                    row[i] *= float(scales.get(p.name, 1.0))
    return control.ss(sys.A, sys.B, row[:, None] * sys.C, row[:, None] * sys.D,
                      inputs=list(sys.input_labels), outputs=outs,
                      states=list(sys.state_labels))


def _matrix(sys) -> np.ndarray:
    return np.block([[sys.A, sys.B], [sys.C, sys.D]])


@dataclass
class UncertainModel:
    """The centre model with the Delta channels: ``F_u(system, Delta)`` is the model.

    ``blocks`` lists (name, size, kind) in the order of the ``w:delta`` / ``z:delta`` channels:
    kind ``real`` is a real repeated scalar delta I_size (the parameter ``name`` at
    c + h delta), ``complex`` a full complex block (the unmodelled dynamics).
    """

    system: control.StateSpace
    blocks: list[tuple[str, int, str]]
    params: list[Parameter] = field(default_factory=list)

    @property
    def n_delta(self) -> int:
        return sum(size for _, size, _ in self.blocks)

    def evaluate(self, deltas: dict[str, float]) -> control.StateSpace:
        """F_u(system, Delta) for real parameter values ``deltas`` (complex blocks at 0)."""
        return close_delta(self.system, np.diag(self.delta_vector(deltas)))

    def nominal_deltas(self) -> dict[str, float]:
        """The deltas of the config's own values (every scale 1; the box centre may differ)."""
        return {p.name: (1.0 - p.centre) / p.half_width for p in self.params}

    def delta_vector(self, deltas: dict[str, float]) -> np.ndarray:
        """The diagonal of Delta (one entry per delta channel) for real parameter values."""
        d = np.zeros(self.n_delta)
        i = 0
        for name, size, kind in self.blocks:
            if kind == "real":
                d[i:i + size] = deltas.get(name, 0.0)
            i += size
        return d

    def physical_limit(self) -> float:
        """Largest box scaling k that keeps every scale factor positive (c - k h > 0)."""
        ks = [p.centre / p.half_width for p in self.params]
        return 0.999 * min(ks) if ks else 1.0

    def box_directions(self, n_random: int = 8, seed: int = 0) -> list[dict[str, float]]:
        """Trial directions through the box: each real parameter alone at +-1, all at +1,
        all at -1 and ``n_random`` random vertices (seeded) -- where destabilizing real
        perturbations are searched (the lower bound of robust stability)."""
        names = [name for name, _, kind in self.blocks if kind == "real"]
        out = [{n: s} for n in names for s in (1.0, -1.0)]
        out += [{n: 1.0 for n in names}, {n: -1.0 for n in names}]
        rng = np.random.default_rng(seed)
        out += [{n: float(v) for n, v in zip(names, rng.choice([-1.0, 1.0], len(names)),
                                             strict=True)} for _ in range(n_random)]
        return out

    def scales(self, deltas: dict[str, float]) -> dict[str, float]:
        """Parameter scale factors c + h delta of normalized ``deltas``."""
        return {p.name: p.centre + p.half_width * deltas.get(p.name, 0.0) for p in self.params}


def smallest_destabilizing(poles_at, k_max: float, tol: float = 1e-3):
    """(k, f_hz): the smallest scaling k <= k_max of a real perturbation direction at which
    the closed loop is unstable, and the frequency of its pole of largest real part there.

    ``poles_at(k)`` gives the closed-loop eigenvalues with the perturbation scaled by k (the
    loop is stable at k = 0); k is bisected to the relative ``tol``. (None, None) when the
    loop is still stable at ``k_max``. The frequency is where a grid must look: real mu is
    discontinuous in frequency, so a crossing between two grid points is missed.

    Examples
    --------
    >>> poles = lambda k: np.array([k - 2.0 + 3j, k - 2.0 - 3j])   # crosses at k = 2
    >>> k, f = smallest_destabilizing(poles, 5.0, tol=1e-9)
    >>> round(k, 6), round(f * 2 * np.pi, 6)
    (2.0, 3.0)
    """
    if poles_at(k_max).real.max() < 0:
        return None, None
    lo, hi = 0.0, k_max
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if poles_at(mid).real.max() >= 0 else (mid, hi)
    poles = poles_at(hi)
    return hi, float(abs(poles[np.argmax(poles.real)].imag) / (2 * np.pi))


def close_delta(system: control.StateSpace, delta: np.ndarray) -> control.StateSpace:
    """Upper LFT: close w:delta = Delta z:delta of an uncertain model's system."""
    ins, outs = list(system.input_labels), list(system.output_labels)
    wi = [i for i, n in enumerate(ins) if n.startswith("w:delta")]
    zi = [i for i, n in enumerate(outs) if n.startswith("z:delta")]
    ki = [i for i in range(len(ins)) if i not in wi]
    ko = [i for i in range(len(outs)) if i not in zi]
    A, B, C, D = (np.asarray(m) for m in (system.A, system.B, system.C, system.D))
    if np.abs(D[np.ix_(zi, wi)]).max(initial=0.0) > 0:
        inner = np.linalg.solve(np.eye(len(zi)) - D[np.ix_(zi, wi)] @ delta, np.eye(len(zi)))
    else:
        inner = np.eye(len(zi))
    E = delta @ inner                                   # w = E (Cz x + Dzu u)
    Cz, Dz = C[zi], D[np.ix_(zi, ki)]
    Bw, Dw = B[:, wi], D[np.ix_(ko, wi)]
    return control.ss(A + Bw @ E @ Cz, B[:, ki] + Bw @ E @ Dz, C[ko] + Dw @ E @ Cz,
                      D[np.ix_(ko, ki)] + Dw @ E @ Dz, inputs=[ins[i] for i in ki],
                      outputs=[outs[i] for i in ko], states=list(system.state_labels))


def _low_rank(dm: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """dm = L R with rank r from the SVD (singular values above 1e-12 of the largest/scale)."""
    u, s, vt = np.linalg.svd(dm)
    r = int(np.sum(s > 1e-12 * max(scale, s.max(initial=0.0))))
    root = np.sqrt(s[:r])
    return u[:, :r] * root, root[:, None] * vt[:r]


def _parameter_blocks(config, params, states, nominal):
    """Low-rank factors of each parameter from rebuilds at c, c + h and c - h (affinity)."""
    centre = {p.name: p.centre for p in params if p.kind != "sensor_scale"}
    m0 = _matrix(nominal)
    factors = []
    for p in params:
        if p.kind == "sensor_scale":
            continue  # multiplies the outputs: an outer LFT (_with_sensor_blocks)
        up = _matrix(perturbed_model(config, params, {**centre, p.name: p.high}, states))
        down = _matrix(perturbed_model(config, params, {**centre, p.name: p.low}, states))
        dm = up - m0
        if np.abs(dm + down - m0).max() > AFFINE_TOL * max(1.0, np.abs(m0).max()):
            raise ConfigError(f"uncertainty ({p.name})", "the model is not affine in this "
                              "scale factor; its LFT would be approximate")
        factors.append((p.name, *_low_rank(dm, np.abs(m0).max())))
    return factors


def uncertain_model(config, spec: UncertaintySpec, states: str | None = None) -> UncertainModel:
    """The LFT of the config's model over the ranges of ``spec`` (centred, delta in [-1, 1])."""
    params = parameters(config, spec)
    inner = [p for p in params if p.kind != "sensor_scale"]
    nominal = perturbed_model(config, params, {p.name: p.centre for p in inner}, states)
    n = nominal.nstates
    ins, outs = list(nominal.input_labels), list(nominal.output_labels)
    A, B, C, D = (np.asarray(m) for m in (nominal.A, nominal.B, nominal.C, nominal.D))
    Ls, Rs, names, blocks = [], [], [], []
    for name, L, R in _parameter_blocks(config, params, states, nominal):
        Ls.append(L)
        Rs.append(R)
        names += [f"{name.replace('.', '_')}:{i}" for i in range(L.shape[1])]
        blocks.append((name, L.shape[1], "real"))
    L = np.hstack(Ls) if Ls else np.zeros((n + len(outs), 0))
    R = np.vstack(Rs) if Rs else np.zeros((0, n + len(ins)))
    big = control.ss(A, np.hstack([B, L[:n]]), np.vstack([C, R[:, :n]]),
                     np.block([[D, L[n:]], [R[:, n:], np.zeros((R.shape[0], L.shape[1]))]]),
                     inputs=ins + [f"w:delta:{m}" for m in names],
                     outputs=outs + [f"z:delta:{m}" for m in names],
                     states=list(nominal.state_labels))
    for p in params:
        if p.kind == "sensor_scale":
            big = _with_sensor_block(big, p)
            blocks.append((p.name, _group_size(big, p), "real"))
    if spec.unmodelled is not None:
        big, size = _with_input_block(big, spec.unmodelled)
        blocks.append(("unmodelled", size, "complex"))
    return UncertainModel(big, blocks, params)


def _group_size(sys, p: Parameter) -> int:
    return sum(1 for n in sys.output_labels if n.startswith(f"y:{p.members[0]}:"))


def _with_sensor_block(sys: control.StateSpace, p: Parameter) -> control.StateSpace:
    """y_g -> (c + h delta) y_g as an outer LFT: z = y_g (inner, every input), y_g += h w.

    The sensor scale multiplies outputs that already depend on the other parameters (the
    accelerometer reads K and the force constants), so it cannot be a term of the affine
    sum; as an outer loop it is exact: y_g = c y_g0 + h delta y_g0.
    """
    ins, outs = list(sys.input_labels), list(sys.output_labels)
    rows = [i for i, n in enumerate(outs) if n.startswith(f"y:{p.members[0]}:")]
    C, D = np.array(sys.C), np.array(sys.D)
    zc, zd = C[rows].copy(), D[rows].copy()
    C[rows] *= p.centre
    D[rows] *= p.centre
    k = len(rows)
    inject = np.zeros((len(outs), k))
    inject[rows, np.arange(k)] = p.half_width
    tag = p.name.replace(".", "_")
    return control.ss(sys.A, np.hstack([sys.B, np.zeros((sys.nstates, k))]), np.vstack([C, zc]),
                      np.block([[D, inject], [zd, np.zeros((k, k))]]),
                      inputs=ins + [f"w:delta:{tag}:{i}" for i in range(k)],
                      outputs=outs + [f"z:delta:{tag}:{i}" for i in range(k)],
                      states=list(sys.state_labels))


def _with_input_block(sys: control.StateSpace, weight_spec) -> tuple[control.StateSpace, int]:
    """Add u_actual = u + w:delta_c (entering like u) and z:delta_c = W u (full complex)."""
    from ..design.weights import diag_weight

    ins, outs = list(sys.input_labels), list(sys.output_labels)
    coils = [i for i, nm in enumerate(ins) if nm.startswith("u:")]
    cnames = [ins[i].split(":", 1)[1] for i in coils]
    w = diag_weight(weight_spec, len(coils), [f"wu{i}" for i in coils], [f"wz{i}" for i in coils])
    n, nw = sys.nstates, w.nstates
    A = np.block([[sys.A, np.zeros((n, nw))], [np.zeros((nw, n)), w.A]])
    Bw = np.zeros((nw, len(ins)))
    Bw[:, coils] = w.B
    B = np.vstack([np.hstack([sys.B, sys.B[:, coils]]),
                   np.hstack([Bw, np.zeros((nw, len(coils)))])])
    Dz = np.zeros((len(coils), len(ins)))
    Dz[:, coils] = w.D
    C = np.block([[sys.C, np.zeros((len(outs), nw))], [np.zeros((len(coils), n)), w.C]])
    D = np.block([[sys.D, sys.D[:, coils]], [Dz, np.zeros((len(coils), len(coils)))]])
    states = list(sys.state_labels) + [f"x:delta_c:{i}" for i in range(nw)]
    return control.ss(A, B, C, D, inputs=ins + [f"w:delta_c:{c}" for c in cnames],
                      outputs=outs + [f"z:delta_c:{c}" for c in cnames],
                      states=states), len(coils)
