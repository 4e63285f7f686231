"""ARIS seed section 7: every verification case against its single-DOF truth model."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aris_ctl.analysis.scenario_response import plant_for, run_linear_scenario
from aris_ctl.config import load_config
from aris_ctl.config.sections.scenarios import scenario_of
from aris_ctl.simulation.verify import format_table, run_verification, single_dof_response

from .conftest import ROOT

VERIFY = ROOT / "configs" / "verify"


@pytest.fixture(scope="module")
def results():
    return run_verification(VERIFY)


def test_every_section_7_case_passes(results):
    sections = {r.section for r in results}
    assert sections == {"7.1", "7.2", "7.3", "7.4", "7.5", "7.6", "7.7"}
    assert len(results) == 2 * len(list(VERIFY.glob("*.yaml"))) >= 32
    failed = [r for r in results if not r.passed]
    assert not failed, format_table(failed)
    for r in results:
        limit = 1e-9 if r.variant == "flotor_only" else 1e-3
        assert r.max_relative_error <= limit
        assert abs(r.natural_frequency - r.seed_frequency) <= 5e-5
        assert r.reference == "seed" and r.reference_frequency == r.seed_frequency
        assert r.natural_frequency == pytest.approx(r.truth_frequency, rel=limit)


def test_seed_natural_frequencies(results):
    by_case = {(r.case, r.variant): r for r in results}
    impulse = by_case[("7_1_impulse_force", "flotor_only")]
    moment = by_case[("7_3_impulse_moment", "flotor_only")]
    assert round(impulse.natural_frequency, 4) == 0.7346
    assert round(moment.natural_frequency, 4) == 0.4241
    assert impulse.natural_frequency == pytest.approx(np.sqrt(30.0 / 55.6), rel=1e-12)


@pytest.mark.parametrize("zeta", [0.0, 0.25, 1.0, 1.7])
def test_truth_closed_form_against_integration(zeta):
    wn, t = 0.7346, np.linspace(0.0, 30.0, 301)
    for coef, s in ((100.0, -100.0), (-3j, 0.8j)):
        x = single_dof_response(wn, zeta, coef, s, t)

        def rhs(time, y, coef=coef, s=s):
            force = np.real(coef * np.exp(s * time))
            return [y[1], force - 2 * zeta * wn * y[1] - wn * wn * y[0]]

        ref = solve_ivp(rhs, (0, 30), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-13,
                        method="DOP853", max_step=0.05).y[0]
        assert np.max(np.abs(x - ref)) <= 1e-7 * np.max(np.abs(ref))


def test_rotated_frame_response_unchanged_section_7_7():
    # Eqs. 62-64: the same input gives the same motion after re-expressing K and C in R'.
    for rotated, plain in (("7_7a_rotated_frame", "7_2c_sine_force"),
                           ("7_7b_rotated_anisotropic", "7_4c_sine_moment")):
        responses = []
        for name in (rotated, plain):
            cfg = load_config(VERIFY / f"{name}.yaml")
            scenario = scenario_of(cfg).absolute(
                np.sqrt(30.0 / (55.6 if "force" in plain else 166.8)))
            responses.append(run_linear_scenario(plant_for(cfg), scenario))
        a, b = responses
        scale = np.max(np.abs(b.response))
        assert np.max(np.abs(a.displacement - b.displacement)) <= 1e-9 * max(
            scale, np.max(np.abs(b.displacement)))
        assert np.max(np.abs(a.rotation - b.rotation)) <= 1e-9 * max(
            scale, np.max(np.abs(b.rotation)))


def test_wrong_damping_is_reported(tmp_path):
    src = VERIFY / "7_2c_sine_force.yaml"
    text = src.read_text().replace("zeta: 0.25", "zeta: 0.3")
    (tmp_path / "case.yaml").write_text(text)
    shutil.copy(VERIFY / "7_1_impulse_force.yaml", tmp_path / "other.yaml")
    results = run_verification(tmp_path, system_variants=("flotor_only",))
    bad = next(r for r in results if r.case == "7_2c_sine_force")
    assert not bad.passed and "zeta" in bad.note
    assert next(r for r in results if r.case == "7_1_impulse_force").passed


@pytest.fixture(scope="module")
def massive():
    return run_verification(VERIFY, system_variants=("with_assembly_masses",))


def test_section_7_with_real_assembly_masses_shifts_the_modes(massive):
    # Issue 14: with configs/aris.yaml's arm and pushrod masses the section 7 modes drop from
    # 0.7346 / 0.4241 rad/s (seed) into 0.7320-0.7330 / 0.4224-0.4234 rad/s.
    failed = [r for r in massive if not r.passed]
    assert not failed, format_table(failed)
    assert len(massive) == len(list(VERIFY.glob("*.yaml")))
    for r in massive:
        rotational = "moment" in r.kind or "rotation" in r.kind
        low, high, massless = (0.4224, 0.4234, 0.4241) if rotational else (0.7320, 0.7330,
                                                                            0.7346)
        assert low - 5e-5 <= r.natural_frequency <= high + 5e-5, r
        assert r.natural_frequency < massless - 1e-3  # a shift the seed's rounding can't hide
        assert r.max_relative_error <= 1e-2
        assert abs(r.natural_frequency - r.truth_frequency) <= 1e-3 * r.truth_frequency
        # the seed's number stays the seed's; the band the mode is judged by is labelled
        assert r.seed_frequency == massless
        assert r.reference == f"measured band {low}-{high}"
        assert r.reference_frequency == pytest.approx(0.5 * (low + high), abs=1e-12)


def _exact_added_inertia(config, twist, h=1e-6):
    """Kinetic energy of the 16 assembly bodies for a unit flotor twist, from the exact loop
    closure (fsolve on the chain of eqs. 17-20) by central differences: no closure_map."""
    from scipy.spatial.transform import Rotation as R

    from aris_ctl.models.aris import assembly_geometry, chain_points, solve_closure

    total = 0.0
    for act in config.actuators:
        geom = assembly_geometry(act, config.flotor.mass_center)
        ends = [chain_points(geom, solve_closure(geom, s * h * twist)) for s in (1, -1)]
        for body, point, key in (("arm", "arm_center", "arm"),
                                 ("pushrod", "pushrod_center", "pushrod")):
            props = getattr(act, body)
            v = (ends[0][point] - ends[1][point]) / (2 * h)
            w = R.from_matrix(ends[0][key] @ ends[1][key].T).as_rotvec() / (2 * h)
            inertia = geom.frame.T @ props.inertia_matrix() @ geom.frame
            total += props.mass * v @ v + w @ inertia @ w
    return total


@pytest.mark.parametrize("case, rotational", [("7_1_impulse_force", False),
                                              ("7_3_impulse_moment", True)])
def test_added_inertia_against_exact_chain(case, rotational):
    from aris_ctl.simulation.verify import added_inertia, with_assembly_masses

    config = with_assembly_masses(load_config(VERIFY / f"{case}.yaml"),
                                  load_config(ROOT / "configs" / "aris.yaml"))
    scenario = scenario_of(config)
    twist = np.zeros(6)
    twist[(3 if rotational else 0):(6 if rotational else 3)] = scenario.axis
    exact = _exact_added_inertia(config, twist)
    assert added_inertia(config, scenario) == pytest.approx(exact, rel=1e-6)
    assert exact > 1.0  # kg (kg m^2): a real shift, 0.2 % (0.7 %) of the flotor's


def test_assembly_masses_from_a_mim_config_is_refused():
    """--assembly-masses configs/mim.yaml: a MIM config has no arms or pushrods. It was an
    'internal error' (AttributeError, exit 1); now one line naming the option, exit 2."""
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    mim = str(ROOT / "configs" / "mim.yaml")
    r = CliRunner().invoke(app, ["verify", "--dir", str(VERIFY), "--assembly-masses", mim])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--assembly-masses" in lines[0] and "ARIS" in lines[0]
    assert "internal error" not in lines[0]
