"""The ARIS seed's section 7 verification: the linear model against single-DOF truth models.

Each config in ``configs/verify/`` is one case (flotor 55.6 slug, central principal inertia
166.8 slug ft^2, one umbilical at the mass center, diagonal K of 30 lbf/ft and lbf ft/rad,
damping from the case's zeta, near-massless and nearly stiffless assemblies) with its test
input in ``simulation:`` (:mod:`aris_ctl.config.sections.scenarios`). For every case and system
variant

* ``flotor_only``: the config without its actuator assemblies (flotor + umbilical);
* ``with_assemblies``: the config as written (8 near-massless assemblies, k1 scaled down);
* ``with_assembly_masses``: the config with the arm and pushrod mass properties (mass,
  inertia, a1, a2, p2; eqs. 19-20) of the same-named assemblies of a full config
  (``configs/aris.yaml`` by default) instead of the 1e-9 slug placeholders. The seed's section 6
  keeps "full actuator dynamics (masses and inertias)" and section 7 only reduces stiffness;


the response of the linear model
(:func:`aris_ctl.analysis.scenario_response.run_linear_scenario`, exact closed form) is
compared with the closed-form solution of the truth model

    x'' + 2 zeta w_n x' + w_n^2 x = f(t) / m      (figs. 4, 13; f a force or a moment / J)
    z'' + 2 zeta w_n z' + w_n^2 z = -y''(t)       (base motion y, relative coordinate z)

with w_n^2 = k / m (or kappa / J) from the config's umbilical along the excited axis and zeta
from the scenario. For ``with_assembly_masses`` the truth model's inertia is m + dm (or
J + dJ), dm = e^T M_assemblies e the generalized inertia the 16 assembly bodies add along the
excited axis e (a Rayleigh estimate: exact only if the assemblies did not couple the axes), and
the expected natural frequencies are the shifted bands of :data:`MASSIVE_BANDS` (issue 14:
0.7320-0.7330 and 0.4224-0.4234 rad/s instead of 0.7346 and 0.4241; measured 0.733032 and
0.422376, 0.422513 for 7.7b; dm is checked against the exact chain kinematics in the tests).
The error is max|x - x_truth| / max|x_truth|; the natural frequency found is the model's
undamped modal frequency (the imaginary part of its poles at C = 0) of the mode
that moves the excited coordinate most, against the seed's 0.7346 and 0.4241 rad/s.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), section 7 (eqs. 60-64, figs. 4-19).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
from scipy.linalg import eigh

from ..analysis.scenario_response import plant_for, run_linear_scenario
from ..config import frame_matrix, load_config
from ..config.sections.scenarios import Scenario, scenario_of
from ..core.errors import ConfigError

# with_assembly_masses: the truth model's Rayleigh inertia ignores the cross-axis coupling of
# the assemblies (frequency 3e-4 off the mode); measured <= 3.8e-3 (base motion), limit 1e-2.
THRESHOLDS = {"flotor_only": 1e-9, "with_assemblies": 1e-3, "with_assembly_masses": 1e-2}
# Reference values, not inputs: every amplitude, frequency ratio, decay and damping ratio of a
# case comes from its config's Scenario (scenario_of, configs/verify/*.yaml) and every m, k from
# its flotor and umbilical. These are the results the TM quotes (its natural frequencies, 7.1 and
# 7.3), kept independent of the configs on purpose so that the model is judged against them.
SEED_FREQUENCIES = {False: 0.7346, True: 0.4241}  # rad/s, translation / rotation (7.1, 7.3)
SEED_ROUNDING = 5e-5  # the seed prints four decimals
# The section 7 modes with configs/aris.yaml's assembly masses (issue 14): translation, rotation
# (measured references, likewise not inputs)
MASSIVE_BANDS = {False: (0.7320, 0.7330), True: (0.4224, 0.4234)}
# with_assembly_masses: the modal frequency within this of the Rayleigh estimate (relative)
RAYLEIGH_TOLERANCE = 1e-3


@dataclass
class CaseResult:
    """One verification case run on one system variant."""

    case: str
    section: str
    variant: str
    kind: str
    frequency_ratio: float | None
    zeta: float | None
    max_relative_error: float
    threshold: float
    natural_frequency: float  # found in the model [rad/s]
    truth_frequency: float  # sqrt(k/m) of the truth model [rad/s]
    seed_frequency: float  # the seed's 0.7346 or 0.4241 rad/s (section 7.1 / 7.3)
    passed: bool
    note: str = ""
    # what natural_frequency is judged against: the seed's value, or for with_assembly_masses
    # the middle of the measured MASSIVE_BANDS band (not a seed number: the seed has no
    # assembly masses), and which of the two it is
    reference_frequency: float = float("nan")
    reference: str = "seed"

    def to_dict(self) -> dict:
        return asdict(self)


def single_dof_response(wn: float, zeta: float, coef: complex, s: complex, t) -> np.ndarray:
    """Closed-form x(t) of x'' + 2 zeta wn x' + wn^2 x = Re(coef e^{st}), x(0) = x'(0) = 0."""
    t = np.asarray(t, float)
    denominator = s * s + 2.0 * zeta * wn * s + wn * wn
    if abs(denominator) < 1e-14 * max(wn * wn, abs(s) ** 2):
        raise ValueError("forcing at the undamped natural frequency: no bounded solution")
    amp = coef / denominator
    particular = np.real(amp * np.exp(s * t))
    h0, hd0 = -np.real(amp), -np.real(amp * s)  # the homogeneous part cancels x_p(0), x_p'(0)
    if abs(zeta - 1.0) < 1e-12:
        homogeneous = np.exp(-wn * t) * (h0 + (hd0 + wn * h0) * t)
    elif zeta < 1.0:
        sigma, wd = zeta * wn, wn * np.sqrt(1.0 - zeta * zeta)
        homogeneous = np.exp(-sigma * t) * (h0 * np.cos(wd * t)
                                            + (hd0 + sigma * h0) / wd * np.sin(wd * t))
    else:
        root = wn * np.sqrt(zeta * zeta - 1.0)
        r1, r2 = -zeta * wn + root, -zeta * wn - root
        a1 = (hd0 - r2 * h0) / (r1 - r2)
        homogeneous = a1 * np.exp(r1 * t) + (h0 - a1) * np.exp(r2 * t)
    return particular + homogeneous


@dataclass(frozen=True)
class TruthModel:
    """The single-DOF model of one case (SI)."""

    inertia: float  # m or J about the axis
    stiffness: float  # k or kappa along the axis
    damping: float  # c along the axis, from the config
    zeta: float  # from the scenario

    @property
    def natural_frequency(self) -> float:
        return float(np.sqrt(self.stiffness / self.inertia))


def truth_model(config, scenario: Scenario) -> TruthModel:
    """m, k, c along the excited axis, read directly from the flotor and its one umbilical."""
    if len(config.umbilicals) != 1:
        raise ConfigError("umbilicals", "a verification case has exactly one umbilical")
    umb = config.umbilicals[0]
    if not np.allclose(umb.flotor_point, config.flotor.mass_center, atol=1e-12):
        raise ConfigError("umbilicals[0].flotor_point", "must be at the flotor mass center "
                          "(section 7)")
    rot = frame_matrix(umb.frame)
    block = slice(3, 6) if scenario.is_rotational else slice(0, 3)
    k_stator = rot.T @ np.asarray(umb.stiffness)[block, block] @ rot  # eqs. 63-64 undone
    c_stator = rot.T @ np.asarray(umb.damping)[block, block] @ rot
    n = np.asarray(scenario.axis)
    inertia = n @ config.flotor.inertia_matrix() @ n if scenario.is_rotational \
        else config.flotor.mass
    zeta = scenario.zeta if scenario.zeta is not None else 0.0
    return TruthModel(float(inertia), float(n @ k_stator @ n), float(n @ c_stator @ n), zeta)


def truth_response(truth: TruthModel, scenario: Scenario) -> np.ndarray:
    """x_truth(t) on the scenario grid (scenario with an absolute frequency)."""
    coef, s = scenario.exponent()
    gain = -1.0 if scenario.is_base_motion else 1.0 / truth.inertia
    return single_dof_response(truth.natural_frequency, truth.zeta, gain * coef, s,
                               scenario.time())


def modal_frequency(mass: np.ndarray, stiffness: np.ndarray, axis, rotational: bool) -> float:
    """Undamped modal frequency of the mode with the largest share of the excited coordinate."""
    eigenvalues, modes = eigh(0.5 * (stiffness + stiffness.T), 0.5 * (mass + mass.T))
    e = np.zeros(6)
    e[(3 if rotational else 0):(6 if rotational else 3)] = axis
    share = np.abs(e @ mass @ modes)  # modes are M-orthonormal
    return float(np.sqrt(max(eigenvalues[np.argmax(share)], 0.0)))


def with_assembly_masses(config, source):
    """``config`` with the arm and pushrod mass properties of ``source``'s same-named assemblies.

    Mass, inertia and the mass-centre offsets a1, a2 (eq. 20), p2 (eq. 19) are copied; the
    geometry, stiffness and the umbilicals stay those of ``config``.

    Raises
    ------
    ConfigError
        ``actuators[i].name`` when ``source`` has no assembly of that name.
    """
    from ..config import parse_config

    bodies = {a.name: a for a in source.actuators}
    raw = config.model_dump()
    raw["units"] = "si"  # model_dump holds SI numbers
    for i, act in enumerate(raw["actuators"]):
        if act["name"] not in bodies:
            raise ConfigError(f"actuators[{i}].name", f"{act['name']!r} not in the assembly-"
                              f"mass config (names {sorted(bodies)})")
        for body in ("arm", "pushrod"):
            act[body] = getattr(bodies[act["name"]], body).model_dump()
    return parse_config(raw)


def variant_config(config, variant: str, masses=None):
    """The config for a system variant (``flotor_only`` drops the actuator assemblies;
    ``with_assembly_masses`` takes the arm and pushrod masses of ``masses``)."""
    if variant == "flotor_only":
        return config.model_copy(update={"actuators": []})
    if variant == "with_assemblies":
        return config
    if variant == "with_assembly_masses":
        if masses is None:
            raise ValueError("with_assembly_masses needs the config of the assembly masses")
        return with_assembly_masses(config, masses)
    raise ValueError(f"unknown system variant {variant!r}; expected one of {sorted(THRESHOLDS)}")


def added_inertia(config, scenario: Scenario) -> float:
    """dm = e^T (M - M_flotor) e: the assembly bodies' generalized inertia along the axis e."""
    full = plant_for(config).mass
    bare = plant_for(config.model_copy(update={"actuators": []})).mass
    e = np.zeros(6)
    e[(3 if scenario.is_rotational else 0):(6 if scenario.is_rotational else 3)] = scenario.axis
    return float(e @ (full - bare) @ e)


def _frequency_check(variant, found, truth, threshold, rotational):
    """(ok, note, reference frequency, its source) of the natural frequency found against
    truth and the seed (or, with the assembly masses, the measured band)."""
    if variant == "with_assembly_masses":
        low, high = MASSIVE_BANDS[rotational]
        ok = (abs(found - truth.natural_frequency) <= RAYLEIGH_TOLERANCE * found
              and low - SEED_ROUNDING <= found <= high + SEED_ROUNDING)
        return (ok, f"natural frequency {found:.6g} rad/s outside {low}-{high}",
                0.5 * (low + high), f"measured band {low}-{high}")
    seed = SEED_FREQUENCIES[rotational]
    ok = (abs(found - truth.natural_frequency) <= threshold * truth.natural_frequency
          and abs(found - seed) <= SEED_ROUNDING)
    return ok, f"natural frequency {found:.6g} rad/s off (seed {seed})", seed, "seed"


def run_case(config, variant: str, masses=None) -> CaseResult:
    """Run one verification config on one variant (``masses``: see :func:`variant_config`)."""
    scenario = scenario_of(config)
    ratio = scenario.frequency_ratio  # as written, before absolute() resolves it
    system = variant_config(config, variant, masses)
    truth = truth_model(config, scenario)
    zeta_config = truth.damping / (2.0 * np.sqrt(truth.stiffness * truth.inertia))
    if variant == "with_assembly_masses":  # same c and k, inertia m + dm: zeta scales
        inertia = truth.inertia + added_inertia(system, scenario)
        truth = replace(truth, inertia=inertia, zeta=truth.zeta * np.sqrt(truth.inertia
                                                                          / inertia))
    scenario = scenario.absolute(truth.natural_frequency)
    plant = plant_for(system)
    response = run_linear_scenario(plant, scenario).response
    expected = truth_response(truth, scenario)
    error = float(np.max(np.abs(response - expected)) / np.max(np.abs(expected)))
    found = modal_frequency(plant.mass, plant.stiffness, scenario.axis, scenario.is_rotational)
    threshold = THRESHOLDS[variant]
    notes = []
    zeta_scenario = scenario.zeta if scenario.zeta is not None else 0.0
    zeta_ok = abs(zeta_config - zeta_scenario) <= 1e-9
    if not zeta_ok:
        notes.append(f"config damping gives zeta = {zeta_config:.6g}, scenario says "
                     f"{zeta_scenario:.6g}")
    freq_ok, freq_note, reference, source = _frequency_check(variant, found, truth, threshold,
                                                             scenario.is_rotational)
    if not freq_ok:
        notes.append(freq_note)
    return CaseResult(config.name.removeprefix("verify-"), _section(config), variant,
                      scenario.kind, ratio, truth.zeta, error, threshold, found,
                      truth.natural_frequency, SEED_FREQUENCIES[scenario.is_rotational],
                      bool(error <= threshold and freq_ok and zeta_ok), "; ".join(notes),
                      reference, source)


def _section(config) -> str:
    text = config.description.split("section", 1)
    return text[1].split(":", 1)[0].strip() if len(text) > 1 else ""


def run_verification(config_dir="configs/verify",
                     system_variants=("flotor_only", "with_assemblies"),
                     assembly_masses=None) -> list[CaseResult]:
    """Every case of ``config_dir`` (sorted by file name) on every variant.

    Parameters
    ----------
    config_dir : path
    system_variants : sequence of str
        ``flotor_only``, ``with_assemblies``, ``with_assembly_masses``.
    assembly_masses : path, optional
        The config whose arm and pushrod masses ``with_assembly_masses`` uses (default
        ``configs/aris.yaml`` beside ``config_dir``'s parent).

    Returns
    -------
    list of CaseResult
        One per (case, variant); ``passed`` is False when the error exceeds the variant's
        threshold (1e-9 flotor only, 1e-3 with assemblies, 1e-2 with assembly masses), the
        natural frequency differs from the truth model's or from the seed's 0.7346 / 0.4241
        rad/s (beyond their printed rounding; with assembly masses: from the Rayleigh estimate
        by more than 1e-3 or outside :data:`MASSIVE_BANDS`), or the config's damping does not
        give the scenario's zeta.

    Raises
    ------
    ConfigError
        No case found, or a case config is invalid.
    """
    if not Path(config_dir).is_dir():
        raise ConfigError("--dir", "expected a folder of verification configs (*.yaml)",
                          str(config_dir))
    paths = sorted(Path(config_dir).glob("*.yaml"))
    if not paths:
        raise ConfigError("--dir", f"no verification configs (*.yaml) in {config_dir}")
    masses = None
    if "with_assembly_masses" in system_variants:
        source = assembly_masses or Path(config_dir).resolve().parent / "aris.yaml"
        masses = load_config(source)
        if masses.system != "aris":   # a MIM config has no arms or pushrods to copy
            raise ConfigError("--assembly-masses", f"expected an ARIS config (the arm and "
                              f"pushrod masses of its assemblies), not a {masses.system} one",
                              str(source))
    results = []
    for path in paths:
        config = load_config(path)
        results.extend(run_case(config, variant, masses) for variant in system_variants)
    return results


def format_table(results: list[CaseResult]) -> str:
    """Plain-text table, one row per case and variant."""
    head = (f"{'case':28s} {'variant':20s} {'max rel err':>11s} {'limit':>7s} "
            f"{'w_n model':>10s} {'w_n ref':>8s}  result")
    rows = [head, "-" * len(head)]
    for r in results:
        rows.append(f"{r.case:28s} {r.variant:20s} {r.max_relative_error:11.3e} "
                    f"{r.threshold:7.0e} {r.natural_frequency:10.6f} "
                    f"{r.reference_frequency:8.4f}{' ' if r.reference == 'seed' else '*'} "
                    f"{'pass' if r.passed else 'FAIL'}{'  ' + r.note if r.note else ''}")
    if any(r.reference != "seed" for r in results):
        rows.append("* not a seed value: the middle of the band measured with the assembly "
                    "masses (the seed's modes are 0.7346 / 0.4241 rad/s without them)")
    return "\n".join(rows)
